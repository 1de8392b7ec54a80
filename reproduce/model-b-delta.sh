#!/usr/bin/env bash
# Model B: convergence in the pseudodynamic step delta. The same small bed
# (200 disks, W = 13.4 d, hard walls) tapped at epsilon 0.5, 1 and 2 with
# delta = 0.01 d (the paper's, the default) and delta = 0.005 d; phi should
# agree within the errors (the step is a numerical parameter, not physics).
# 50 equilibration taps, 1000 averaging taps measured every 5th. About 5
# minutes on two cores.
#
# Usage: reproduce/model-b-delta.sh [more 'tapsim run' options]
# Writes reproduce/out/model-b-delta-{0.01,0.005}.csv and prints the comparison.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

for delta in 0.01 0.005; do
  "$tapsim" run --preset paper-B --particles 200 --eps 0.5,1,2 \
    --equilibrate 50 --average 1000 --every 5 --seed 2008 --param "delta=$delta" \
    --db "$out/reproduce.db" --format csv --out "$out/model-b-delta-$delta.csv" -q "$@"
done

# Joins the two CSVs by epsilon; agreement: |difference| within two combined
# standard errors.
awk -F, '
  FNR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; file++; next }
  file == 1 { phi[$col["epsilon"]] = $col["phi"]; err[$col["epsilon"]] = $col["phi_err"]; next }
  {
    e = $col["epsilon"]; d = $col["phi"] - phi[e]; s = sqrt($col["phi_err"]^2 + err[e]^2)
    ok = (d < 0 ? -d : d) <= 2 * s
    bad += !ok
    printf "epsilon %s: phi(0.01) = %.4f +- %.4f, phi(0.005) = %.4f +- %.4f, difference %.1f sigma: %s\n",
           e, phi[e], err[e], $col["phi"], $col["phi_err"], (s > 0 ? d / s : 0), ok ? "agree" : "DIFFER"
  }
  END { if (bad) { print "delta convergence: NOT within the errors"; exit 1 } print "delta convergence: OK" }
' "$out/model-b-delta-0.01.csv" "$out/model-b-delta-0.005.csv"
