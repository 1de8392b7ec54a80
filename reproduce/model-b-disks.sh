#!/usr/bin/env bash
# Model B (pseudodynamics of hard disks) at reduced size: the paper's Fig. 2
# shape and its Figs. 4-5 arches. phi(epsilon) should fall from the gentlest
# taps to a minimum and rise again towards the sequential-deposition plateau
# (the paper, at 2000 disks: phi ~ 0.785 in the full-width window and ~ 0.815
# in the half-width one at the largest epsilon), with a mean arch size
# between 2 and 3.
#
# 500 disks in the paper-B box (W = 13.4 d, hard walls), 9 intensities from
# 0.1 to 3, 100 equilibration taps and 300 averaging taps measured every 2nd
# (the paper: 2000 disks, 100 + 1000 taps every 10th). About 15 minutes on
# two cores; the strongest taps cost most (the bed falls from ten times its
# height by steps of delta = 0.01 d).
#
# Runs are kept in reproduce/out/reproduce.db: a second call shows the stored
# sweep at once (add --force to compute it again).
# Usage: reproduce/model-b-disks.sh [more 'tapsim run' options]
# Writes reproduce/out/model-b-disks.csv and .png, prints the table, checks the shape.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim

"$tapsim" run --preset paper-B --particles 500 \
  --eps 0.1,0.25,0.5,0.75,1,1.5,2,2.5,3 --equilibrate 100 --average 300 --every 2 --seed 2008 \
  --db "$out/reproduce.db" --format csv --out "$out/model-b-disks.csv" --plot "$out/model-b-disks.png" "$@"

awk -F, -f "$root/reproduce/arch-table.awk" "$out/model-b-disks.csv"
awk -F, -f "$root/reproduce/check-shape.awk" "$out/model-b-disks.csv"
