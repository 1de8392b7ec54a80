#!/usr/bin/env bash
# Model D (soft-disk granular dynamics) at reduced size: phi against the
# measured epsilon should fall, reach a minimum and rise again, with arches
# that never vanish and a mean arch size between 2 and 3 (the paper, Figs.
# 2, 4, 5).
#
# 200 disks in the paper-D box (W = 12.39 d, soft walls), Gamma 2 to 20,
# 10 equilibration and 30 averaging taps each (the paper: 512 disks,
# 100 + 400). About 6 minutes on two cores; omega is the calibrated default
# (reproduce/model-d-calibration.sh).
#
# Runs are kept in reproduce/out/reproduce.db: a second call shows the stored
# sweep at once (add --force to compute it again).
# Usage: reproduce/model-d-disks.sh [more 'tapsim run' options]
# Writes reproduce/out/model-d-disks.csv and .png, prints the table, checks the shape.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-D --particles 200 --gamma 2,4,6,8,10,15,20 \
  --equilibrate 10 --average 30 --seed 2008 \
  --db "$out/reproduce.db" --format csv --out "$out/model-d-disks.csv" --plot "$out/model-d-disks.png" "$@"

awk -F, -f "$root/reproduce/arch-table.awk" "$out/model-d-disks.csv"
awk -F, -f "$root/reproduce/check-shape.awk" "$out/model-d-disks.csv"
