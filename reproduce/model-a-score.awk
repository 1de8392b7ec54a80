# Scores a model A summary CSV (tapsim run --format csv) against issue 18's
# criteria, fixed from the paper's text before any variant was measured:
#   c1 phi at the largest epsilon >= 3.5 in [0.57, 0.59]      (paper: ~0.58)
#   c2 the largest phi in [0.59, 0.62]                        (about 0.6 at most)
#   c3 the epsilon of min phi within 0.5 of model C3's        ("roughly the same")
#   c4 mean arch size at the lowest epsilon in [3.5, 7]       (~5)
#   c5 mean arch size at the minimum in [9, 15]               (~12)
#   c6 the size grows from the lowest epsilon to the minimum: larger at the
#      minimum, and no step between falls by more than 2 combined errors
#   c7 the number of arches does not rise over that range: no step rises by
#      more than 2 combined errors
#   c8 the fraction of spheres in arches is flat there: max / min <= 1.15
#   c9 beyond the minimum both size and number fall: at the largest epsilon
#      each is below its value at the minimum
# With the minimum at the lowest epsilon, c5-c8 fail (no range to grow in).
#
#   awk -F, -v name=LABEL -v c3min=EPS -f reproduce/model-a-score.awk summary.csv
# prints one line: name, the nine verdicts (pass/FAIL with the value), and
# the number passed. c3min is model C3's epsilon of min phi (the same
# protocol); empty: c3 is not scored.
function abs(x) { return x < 0 ? -x : x }
function verdict(ok, text) { passed += ok; return sprintf("%s %s", ok ? "pass" : "FAIL", text) }
NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
{
  n++; eps[n] = $col["epsilon"]; phi[n] = $col["phi"]
  size[n] = $col["mean_arch_size"]; serr[n] = $col["mean_arch_size_err"]
  num[n] = $col["arches"]; nerr[n] = $col["arches_err"]; frac[n] = $col["in_arches"]
}
END {
  # Points in increasing epsilon.
  for (i = 1; i <= n; ++i) order[i] = i
  for (i = 2; i <= n; ++i) for (j = i; j > 1 && eps[order[j]] < eps[order[j-1]]; --j) {
    t = order[j]; order[j] = order[j-1]; order[j-1] = t
  }
  lo = order[1]; hi = order[n]; m = lo; top = lo; km = 1
  for (k = 1; k <= n; ++k) {
    i = order[k]
    if (phi[i] < phi[m]) { m = i; km = k }
    if (phi[i] > phi[top]) top = i
  }
  passed = 0
  v[1] = verdict(eps[hi] >= 3.5 && phi[hi] >= 0.57 && phi[hi] <= 0.59, sprintf("phi(%g)=%.4f", eps[hi], phi[hi]))
  v[2] = verdict(phi[top] >= 0.59 && phi[top] <= 0.62, sprintf("max=%.4f@%g", phi[top], eps[top]))
  if (c3min == "") v[3] = "n/a"
  else v[3] = verdict(abs(eps[m] - c3min) <= 0.5 + 1e-9, sprintf("min@%g(C3 %g)", eps[m], c3min))
  v[4] = verdict(size[lo] >= 3.5 && size[lo] <= 7, sprintf("size(%g)=%.1f", eps[lo], size[lo]))
  v[5] = verdict(km > 1 && size[m] >= 9 && size[m] <= 15, sprintf("size(min)=%.1f", size[m]))
  grow = km > 1 && size[m] > size[lo]; rise = 0; fmax = frac[lo]; fmin = frac[lo]
  for (k = 2; k <= km; ++k) {
    a = order[k-1]; b = order[k]
    if (size[b] < size[a] - 2 * sqrt(serr[a]^2 + serr[b]^2)) grow = 0
    if (num[b] > num[a] + 2 * sqrt(nerr[a]^2 + nerr[b]^2)) rise = 1
    if (frac[b] > fmax) fmax = frac[b]
    if (frac[b] < fmin) fmin = frac[b]
  }
  v[6] = verdict(grow, sprintf("%.1f->%.1f", size[lo], size[m]))
  v[7] = verdict(km > 1 && !rise, sprintf("%.1f->%.1f", num[lo], num[m]))
  ratio = fmin > 0 ? fmax / fmin : 99
  v[8] = verdict(km > 1 && ratio <= 1.15, sprintf("ratio=%.2f", ratio))
  v[9] = verdict(hi != m && size[hi] < size[m] && num[hi] < num[m],
                 sprintf("size %.1f->%.1f num %.1f->%.1f", size[m], size[hi], num[m], num[hi]))
  printf "| %s |", name
  for (c = 1; c <= 9; ++c) printf " %s |", v[c]
  printf " %d/%d |\n", passed, c3min == "" ? 8 : 9
}
