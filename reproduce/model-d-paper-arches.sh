#!/usr/bin/env bash
# Model D's arches at the paper's size (issue 18; the paper's Figs. 4 and 5):
# 512 disks in the paper-D box (W = 12.39 d, soft walls). The paper has the
# number and the mean size of arches peaking at the minimum of phi; the
# 200-disk sweep (model-d-disks.sh) has them flat within about one sigma.
#
# Gamma 2 to 20 (10 points), 20 + 100 taps a point, every tap measured (the
# paper: 100 + 400). Independent points: measured (issue 18) about 4.6 CPU s
# a tap, some 90 CPU min in all, so about 45 min on two free cores.
#
# The run is kept in reproduce/out/reproduce.db: the same command again
# continues it from its checkpoints where it stopped, or shows it at once
# when it has finished (add --force to compute it again).
# Usage: reproduce/model-d-paper-arches.sh [more 'tapsim run' options]
# Writes reproduce/out/model-d-paper-arches.csv and .png, prints the arch
# table, and says where phi has its minimum and the number and size peak.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
[[ -n ${TAPSIM_BUILD_DIR:-} ]] || "$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-D --gamma 2,3,4,5,6,8,10,12,15,20 --equilibrate 20 --average 100 \
  --every 1 --seed 2008 --db "$out/reproduce.db" --format csv --out "$out/model-d-paper-arches.csv" \
  --plot "$out/model-d-paper-arches.png" "$@"

awk -F, -f "$root/reproduce/arch-table.awk" "$out/model-d-paper-arches.csv"
awk -F, -f "$root/reproduce/arch-peaks.awk" "$out/model-d-paper-arches.csv"
