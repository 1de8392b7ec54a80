#!/usr/bin/env bash
# Model A's open choices decided by measurement (issue 18; MODELS.md,
# "Model A"): every combination of the drop-and-roll order and the
# Metropolis length is run with one protocol, scored against criteria fixed
# in advance from the paper's text (reproduce/model-a-score.awk lists them),
# and the packings are read again without high mutual links (the wedge
# diagnostic, tapsim arches --link-cut).
#
#   orders:  o0 one step of a random unstable sphere at a time (order=0)
#            o1 the lowest unstable sphere to rest, then the next (order=1)
#            o2 a random unstable sphere to rest, then the next draw (order=2)
#   sweeps:  s200, s1000, s2000 Metropolis sweeps after each expansion
#
# The protocol: PARTICLES spheres (default 400) in WIDTH x WIDTH (default 5),
# epsilon 0.5 to 4 in steps of 0.5, 20 + 40 taps measured every 2nd, seed
# 2008; model C3 with the same bed and protocol gives the minimum criterion
# c3. The paper's size is PARTICLES=1000 WIDTH=7, for the finalists:
# VARIANTS="o0-s200 o0-s1000 o1-s2000" (measured: 77 min of wall time on two
# workers beside other runs, 58 of them C3's). Scored so (issue 18),
# criteria passed out of 9:
#   400 spheres:  o0-s200 3, o0-s1000 5, o0-s2000 3, o1-s200 2, o1-s1000 1,
#                 o1-s2000 4, o2-s200 4, o2-s1000 3, o2-s2000 3
#   1000 spheres: o0-s200 4, o0-s1000 4, o1-s2000 5 (model A version 2's
#                 default: order 1, 2000 sweeps; the README says why)
#
# Output: reproduce/out/model-a-variants-N/ holds each variant's summary CSV
# and packings; the script prints the score table (markdown) and the wedge
# table: for each variant, at the lowest epsilon and at its phi minimum, the
# number of arches and mean size of the point's final packing with all
# mutual links and without those above h = 0.05, 0.1, 0.2, 0.3 d.
# Runs are kept in reproduce/out/reproduce.db: a second call reuses them.
#
# Usage: [TAPSIM_BUILD_DIR=build] [PARTICLES=N] [WIDTH=W] [VARIANTS="o0-s200 ..."]
#        [EQUILIBRATE=20] [AVERAGE=40] [EVERY=2] [SKIP_C3=1: no C3 run, c3 not scored]
#        reproduce/model-a-variants.sh [more 'tapsim run' options]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${TAPSIM_BUILD_DIR:-$root/build}
[[ -n ${TAPSIM_BUILD_DIR:-} ]] || "$root/scripts/build" >/dev/null
tapsim=$build/client/tapsim
particles=${PARTICLES:-400}
width=${WIDTH:-5}
out=$root/reproduce/out/model-a-variants-$particles
mkdir -p "$out"
eps=0.5,1,1.5,2,2.5,3,3.5,4
protocol=(--particles "$particles" --width "$width" --depth "$width" --eps "$eps"
          --equilibrate "${EQUILIBRATE:-20}" --average "${AVERAGE:-40}" --every "${EVERY:-2}" --seed 2008 --db "$root/reproduce/out/reproduce.db")
variants=${VARIANTS:-"o0-s200 o0-s1000 o0-s2000 o1-s200 o1-s1000 o1-s2000 o2-s200 o2-s1000 o2-s2000"}

c3min=""
if [[ ${SKIP_C3:-0} != 1 ]]; then
  echo "model-a-variants: model C3, the same bed and protocol" >&2
  "$tapsim" run --preset paper-C3 "${protocol[@]}" --format csv --out "$out/c3.csv" "$@" >/dev/null
  c3min=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
                   m == "" || $c["phi"] < m { m = $c["phi"]; e = $c["epsilon"] } END { print e }' "$out/c3.csv")
fi

for v in $variants; do
  order=${v%%-*}; order=${order#o}
  sweeps=${v#*-s}
  echo "model-a-variants: $v (order=$order, mc_sweeps=$sweeps)" >&2
  mkdir -p "$out/$v"
  "$tapsim" run --preset paper-A "${protocol[@]}" --param "order=$order" --param "mc_sweeps=$sweeps" \
    --packings "$out/$v" --format csv --out "$out/$v.csv" "$@" >/dev/null
done

echo "## Model A variants: $particles spheres in $width x $width, epsilon $eps (C3's minimum at ${c3min:-(not run)})"
echo
echo "| variant | c1 phi(>=3.5) in [0.57,0.59] | c2 max phi in [0.59,0.62] | c3 min within 0.5 of C3 | c4 size(lowest) in [3.5,7] | c5 size(min) in [9,15] | c6 size grows | c7 number not rising | c8 fraction flat 15% | c9 both fall beyond | passed |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for v in $variants; do
  awk -F, -v name="$v" -v c3min="$c3min" -f "$root/reproduce/model-a-score.awk" "$out/$v.csv"
done

echo
echo "## Wedge diagnostic: arches (number / mean size) of each point's final packing"
echo
echo "| variant | eps | all links | h <= 0.3 | h <= 0.2 | h <= 0.1 | h <= 0.05 |"
echo "|---|---|---|---|---|---|---|"
for v in $variants; do
  # The lowest epsilon's point and the point of min phi.
  points=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
                    { if (lo == "" || $c["epsilon"] < le) { lo = $c["point"]; le = $c["epsilon"] }
                      if (m == "" || $c["phi"] < mp) { m = $c["point"]; mp = $c["phi"]; me = $c["epsilon"] } }
                    END { print lo ":" le; if (m != lo) print m ":" me }' "$out/$v.csv")
  for pe in $points; do
    p=${pe%%:*} e=${pe#*:}
    "$tapsim" arches "$out/$v/point-$p.xyz" --link-cut 0.3,0.2,0.1,0.05 --format csv |
      awk -F, -v name="$v" -v e="$e" 'NR > 1 { cell[NR - 1] = sprintf("%d / %s", $3, $4 == "" ? "-" : sprintf("%.1f", $4)) }
        END { printf "| %s | %s | %s | %s | %s | %s | %s |\n", name, e, cell[1], cell[2], cell[3], cell[4], cell[5] }'
  done
done
