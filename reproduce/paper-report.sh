#!/usr/bin/env bash
# The whole paper at once: every figure (Figs. 1-7 as PNG, SVG and PDF) and
# every number it quotes beside ours, in one report, by `tapsim reproduce`.
# SCALE=quick (about two minutes on two cores), reduced (the default: the
# beds and taps of the other scripts here) or paper (Table I's set-ups; for a
# lab server: add --server HOST:PORT and its --token-file).
#
# Runs are kept in reproduce/out/reproduce.db, shared with the other scripts:
# the same command again reuses the finished sweeps and continues the
# unfinished ones from their checkpoints (Ctrl-C stops it; exit 130).
# Usage: [SCALE=quick] reproduce/paper-report.sh [more 'tapsim reproduce' options]
# Writes reproduce/out/paper-SCALE/index.html (open it in a browser),
# report.md, report.json and fig1..fig7; prints the quoted-numbers table.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$root/reproduce/out
mkdir -p "$out"
"$root/scripts/build" >/dev/null
tapsim=${TAPSIM_BUILD_DIR:-$root/build}/client/tapsim
scale=${SCALE:-reduced}

"$tapsim" reproduce --scale "$scale" --db "$out/reproduce.db" --out "$out/paper-$scale" "$@"
echo "report: $out/paper-$scale/index.html"
