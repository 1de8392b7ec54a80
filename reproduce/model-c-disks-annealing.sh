#!/usr/bin/env bash
# Model C, hard disks, at reduced size, on the annealing protocol: one bed
# walks epsilon down from 3 to 0.1, each point starting from the last one's
# final state (the paper's reversible branch). Same bed and taps as
# model-c-disks.sh: 300 disks, W = 12.39 d, hard walls, 20 + 100 taps per
# point. One task, so one core: about 10 minutes.
#
# Runs are kept in reproduce/out/reproduce.db: a second call shows the stored
# sweep at once (add --force to compute it again).
# Usage: reproduce/model-c-disks-annealing.sh [more 'tapsim run' options]
# Writes reproduce/out/model-c-disks-annealing.csv and .png, and checks the shape.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-C2 --particles 300 --protocol annealing \
  --eps 3,2.5,2,1.5,1.25,1,0.75,0.5,0.3,0.2,0.1 --equilibrate 20 --average 100 --seed 2008 \
  --db "$out/reproduce.db" --format csv --out "$out/model-c-disks-annealing.csv" --plot "$out/model-c-disks-annealing.png" "$@"
awk -F, -f "$root/reproduce/check-shape.awk" "$out/model-c-disks-annealing.csv"
