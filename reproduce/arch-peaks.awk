# Where a tapsim summary CSV has its phi minimum and its largest number and
# mean size of arches, each with the values beside it and whether the peak
# stands out of its neighbours by more than two combined standard errors.
#   awk -F, -f reproduce/arch-peaks.awk summary.csv
NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
{
  n++; eps[n] = $col["epsilon"]; phi[n] = $col["phi"]
  v["arches", n] = $col["arches"]; e["arches", n] = $col["arches_err"]
  v["mean_arch_size", n] = $col["mean_arch_size"]; e["mean_arch_size", n] = $col["mean_arch_size_err"]
}
function peak(name,   i, k, best, lo, hi, sep) {
  best = 0
  for (k = 1; k <= n; ++k) { i = ord[k]; if (best == 0 || v[name, i] > v[name, ord[best]]) best = k }
  i = ord[best]; sep = 1
  if (best > 1) { lo = ord[best - 1]; if (v[name, i] - v[name, lo] <= 2 * sqrt(e[name, i]^2 + e[name, lo]^2)) sep = 0 }
  if (best < n) { hi = ord[best + 1]; if (v[name, i] - v[name, hi] <= 2 * sqrt(e[name, i]^2 + e[name, hi]^2)) sep = 0 }
  printf "largest %-15s %.3f +- %.3f at epsilon %.3g%s\n", name, v[name, i], e[name, i], eps[i],
         best == 1 || best == n ? " (at the end of the range)" : sep ? " (a maximum: above both neighbours by > 2 sigma)" : " (within 2 sigma of a neighbour)"
}
END {
  for (i = 1; i <= n; ++i) ord[i] = i
  for (i = 2; i <= n; ++i) for (j = i; j > 1 && eps[ord[j]] < eps[ord[j-1]]; --j) { t = ord[j]; ord[j] = ord[j-1]; ord[j-1] = t }
  m = 1; for (i = 2; i <= n; ++i) if (phi[i] < phi[m]) m = i
  printf "phi minimum %.4f at epsilon %.3g\n", phi[m], eps[m]
  peak("arches"); peak("mean_arch_size")
}
