# Prints the columns of a tapsim summary CSV that the paper plots, one row per
# point: epsilon, phi in both windows, arches per tap, mean arch size and the
# fraction of particles in arches, each with its standard error.
#   awk -F, -f reproduce/arch-table.awk summary.csv
NR == 1 {
  for (i = 1; i <= NF; ++i) col[$i] = i
  printf "%8s  %-17s  %-17s  %-15s  %-15s  %s\n", "epsilon", "phi", "phi_half", "arches", "mean_size", "in_arches"
  next
}
function pm(name, digits) {
  return sprintf("%." digits "f +- %." digits "f", $col[name], $col[name "_err"])
}
{
  printf "%8.4g  %-17s  %-17s  %-15s  %-15s  %.3f\n", $col["epsilon"], pm("phi", 4), pm("phi_half", 4),
         pm("arches", 1), pm("mean_arch_size", 3), $col["in_arches"]
}
