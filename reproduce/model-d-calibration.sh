#!/usr/bin/env bash
# Model D: the calibration of omega (MODELS.md: the paper does not print it).
# Taps the paper-D bed (512 soft disks, W = 12.39 d) at Gamma 5, 10, 15 and
# 20, measures the expansion A of every tap (highest centre-of-mass height
# in flight over its height at rest before the tap), and fits the slope of
# A - 1 against Gamma^2 through the origin; the paper's Fig. 1 fit is
# A = 0.0159 Gamma^2 + 1. Passes when the slope is within 10% of 0.0159.
# 3 + 6 taps per point, all measured after the first 3. A few minutes on two
# cores. Try another omega with --param omega=W (default 1.65).
#
# Usage: reproduce/model-d-calibration.sh [more 'tapsim run' options]
# Writes reproduce/out/model-d-calibration.csv (one row per tap).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

gammas=5,10,15,20
"$tapsim" run --preset paper-D --gamma "$gammas" --equilibrate 3 --average 6 --every 1 --seed 2008 \
  --db "$out/reproduce.db" --samples --format csv --out "$out/model-d-calibration.csv" -q "$@" >/dev/null

# Point k of the sweep is the k-th Gamma of the list.
awk -F, -v gammas="$gammas" '
  BEGIN { n = split(gammas, g, ",") }
  NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  {
    G = g[$col["point"] + 1]; a = $col["expansion"] - 1
    sxy += a * G * G; sxx += G^4; taps++
    sum[G] += $col["expansion"]; sum2[G] += $col["expansion"]^2; cnt[G]++
  }
  END {
    for (k = 1; k <= n; ++k) {
      G = g[k]; m = sum[G] / cnt[G]; v = (sum2[G] / cnt[G] - m * m) * cnt[G] / (cnt[G] - 1)
      printf "Gamma %5s: A = %.4f +- %.4f over %d taps (fit: %.4f)\n", G, m, sqrt(v / cnt[G]), cnt[G], 1 + 0.0159 * G * G
    }
    slope = sxy / sxx
    printf "slope of A - 1 against Gamma^2: %.5f over %d taps (paper: 0.0159, ratio %.3f)\n", slope, taps, slope / 0.0159
    if (slope < 0.9 * 0.0159 || slope > 1.1 * 0.0159) { print "calibration: NOT within 10%"; exit 1 }
    print "calibration: within 10% of the paper'"'"'s slope: OK"
  }
' "$out/model-d-calibration.csv"
