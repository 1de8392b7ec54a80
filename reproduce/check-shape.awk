# Reads a tapsim summary CSV; passes (exit 0) when phi(epsilon) has the
# paper's shape: its minimum lies strictly inside the epsilon range, and both
# ends stand above it by more than three combined standard errors. Rows may
# come in any epsilon order (an annealing walk runs downwards).
#   awk -F, -f reproduce/check-shape.awk summary.csv
NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
{ n++; eps[n] = $col["epsilon"]; phi[n] = $col["phi"]; err[n] = $col["phi_err"] }
END {
  lo = 1; hi = 1; m = 1
  for (i = 2; i <= n; ++i) {
    if (eps[i] < eps[lo]) lo = i
    if (eps[i] > eps[hi]) hi = i
    if (phi[i] < phi[m]) m = i
  }
  printf "minimum phi = %.4f +- %.4f at epsilon = %.4g; phi(%.4g) = %.4f, phi(%.4g) = %.4f\n",
         phi[m], err[m], eps[m], eps[lo], phi[lo], eps[hi], phi[hi]
  fall = phi[lo] - phi[m] > 3 * sqrt(err[lo]^2 + err[m]^2)
  rise = phi[hi] - phi[m] > 3 * sqrt(err[hi]^2 + err[m]^2)
  if (m != lo && m != hi && fall && rise) { print "shape: falls, has a minimum, rises again: OK"; exit 0 }
  print "shape: NOT the paper's (see the CSV)"; exit 1
}
