#!/usr/bin/env bash
# Model B's arches at the paper's size (issue 18; the paper's Figs. 4 and 5):
# 2000 disks, W = 13.4 d, hard walls (the paper-B preset). The paper has a
# maximum in the number and in the mean size of arches away from the minimum
# of phi, and for 0.4 < epsilon < 0.7 phi falling while the number stays
# constant and the mean size falls; the 500-disk sweep (model-b-disks.sh)
# has the number falling monotonically from epsilon 0.1.
#
# Epsilon 3, 2, then 1.2 down to 0.2 in steps of 0.1, on the annealing
# protocol (one bed walks down, each point starting from the last one's final
# state), 50 + 200 taps a point measured every 2nd (the paper: 100 + 1000).
# One task: one core, more than an hour even with issue 19's faster falls
# (measured: about 6.4 CPU s a tap at epsilon 3, so 27 CPU min for that
# point alone, and 0.29 taps a second at 1.2-1.1: the whole sweep is about
# 3-3.5 h of one core). PROTOCOL=
# independent runs every point from a fresh deposit instead (both cores).
#
# The run is kept in reproduce/out/reproduce.db: the same command again
# continues it from its checkpoints where it stopped, or shows it at once
# when it has finished (add --force to compute it again).
# Usage: [PROTOCOL=annealing|independent] reproduce/model-b-paper-arches.sh [more 'tapsim run' options]
# Writes reproduce/out/model-b-paper-arches-PROTOCOL.csv and .png, prints
# the arch table, and says where the number and the size peak.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
[[ -n ${TAPSIM_BUILD_DIR:-} ]] || "$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim
protocol=${PROTOCOL:-annealing}
name=model-b-paper-arches-$protocol

"$tapsim" run --preset paper-B --protocol "$protocol" \
  --eps 3,2,1.2,1.1,1,0.9,0.8,0.7,0.6,0.5,0.4,0.3,0.2 --equilibrate 50 --average 200 --every 2 \
  --seed 2008 --db "$out/reproduce.db" --format csv --out "$out/$name.csv" --plot "$out/$name.png" "$@"

awk -F, -f "$root/reproduce/arch-table.awk" "$out/$name.csv"
awk -F, -f "$root/reproduce/arch-peaks.awk" "$out/$name.csv"
