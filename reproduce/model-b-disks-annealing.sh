#!/usr/bin/env bash
# Model B at reduced size on the annealing protocol: one bed walks epsilon
# down from 3 to 0.1, each point starting from the last one's final state
# (the paper's reversible branch, which it found to agree with fresh
# deposits). The same bed as model-b-disks.sh (500 disks, W = 13.4 d, hard
# walls), 50 + 200 taps per point measured every 2nd. One task, so one
# core: about 15 minutes.
#
# Runs are kept in reproduce/out/reproduce.db: a second call shows the stored
# sweep at once (add --force to compute it again).
# Usage: reproduce/model-b-disks-annealing.sh [more 'tapsim run' options]
# Writes reproduce/out/model-b-disks-annealing.csv and .png, prints the
# table, checks the shape.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-B --particles 500 --protocol annealing \
  --eps 3,2.5,2,1.5,1,0.75,0.5,0.25,0.1 --equilibrate 50 --average 200 --every 2 --seed 2008 \
  --db "$out/reproduce.db" --format csv --out "$out/model-b-disks-annealing.csv" \
  --plot "$out/model-b-disks-annealing.png" "$@"

awk -F, -f "$root/reproduce/arch-table.awk" "$out/model-b-disks-annealing.csv"
awk -F, -f "$root/reproduce/check-shape.awk" "$out/model-b-disks-annealing.csv"
