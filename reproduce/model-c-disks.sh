#!/usr/bin/env bash
# Model C, hard disks, at reduced size: the paper's Fig. 2 shape. phi(epsilon)
# should fall from the gentlest taps, reach a minimum near epsilon ~ 1-2 and
# rise again towards the sequential-deposition limit at the strongest taps.
#
# 300 disks in the paper-C2 box (W = 12.39 d, hard walls), 11 intensities
# from 0.1 to 3, 20 equilibration and 100 averaging taps each (the paper:
# 1210 disks, 100 + 900 taps). About 10 minutes on two cores.
#
# Runs are kept in reproduce/out/reproduce.db: a second call shows the stored
# sweep at once (add --force to compute it again).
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
  --db "$out/reproduce.db" --format csv --out "$out/model-c-disks.csv" --plot "$out/model-c-disks.png" "$@"

awk -F, -f "$root/reproduce/check-shape.awk" "$out/model-c-disks.csv"
