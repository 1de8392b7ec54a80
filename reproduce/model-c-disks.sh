#!/usr/bin/env bash
# Model C, hard disks, at reduced size: the paper's Fig. 2 shape. phi(epsilon)
# should fall from the gentlest taps, reach a minimum near epsilon ~ 1-2 and
# rise again towards the sequential-deposition limit at the strongest taps.
#
# 300 disks in the paper-C2 box (W = 12.39 d, hard walls), 11 intensities
# from 0.1 to 3, 20 equilibration and 100 averaging taps each (the paper:
# 1210 disks, 100 + 900 taps). About 10 minutes on two cores.
#
# Usage: reproduce/model-c-disks.sh [more 'tapsim run' options]
# Writes reproduce/out/model-c-disks.csv and .png, and checks the shape.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-C2 --particles 300 \
  --eps 0.1,0.2,0.3,0.5,0.75,1,1.25,1.5,2,2.5,3 --equilibrate 20 --average 100 --seed 2008 \
  --format csv --out "$out/model-c-disks.csv" --plot "$out/model-c-disks.png" "$@"

# The shape: the minimum lies strictly inside the range, and both ends stand
# above it by more than three combined standard errors.
awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
  { n++; eps[n] = $col["epsilon"]; phi[n] = $col["phi"]; err[n] = $col["phi_err"] }
  END {
    m = 1; for (i = 2; i <= n; ++i) if (phi[i] < phi[m]) m = i
    printf "minimum phi = %.4f +- %.4f at epsilon = %s; phi(%s) = %.4f, phi(%s) = %.4f\n",
           phi[m], err[m], eps[m], eps[1], phi[1], eps[n], phi[n]
    fall = phi[1] - phi[m] > 3 * sqrt(err[1]^2 + err[m]^2)
    rise = phi[n] - phi[m] > 3 * sqrt(err[n]^2 + err[m]^2)
    if (m > 1 && m < n && fall && rise) { print "shape: falls, has a minimum, rises again: OK"; exit 0 }
    print "shape: NOT the paper'"'"'s (see the CSV)"; exit 1
  }' "$out/model-c-disks.csv"
