#!/usr/bin/env bash
# Prints the README's stability table: each generator, figure and fit, at
# scale 1 and at r0 = 0.001 (the scene units make the two alike), with the
# step the run used, its stability margin, and the topology of the
# triangulated surface before and after `surfel relax --steps N`.
# Usage: resources/stability-table.sh [SURFEL] [STEPS] [COUNTS] [SHAPES]
#   COUNTS: the generators' particle counts, "200 2000 20000" unless given;
#   with COUNTS given only the generators' rows are printed, at scale 1, for
#   SHAPES ("sheet sphere cylinder torus" unless given).
set -euo pipefail
cd "$(dirname "$0")/.."
surfel=${1:-build/app/surfel}
steps=${2:-10000}
counts=${3:-}
shapes=${4:-sheet sphere cylinder torus}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

topology() {
  "$surfel" info "$1" --json | python3 -c '
import json, sys
d = json.load(sys.stdin)
print(d["components"], "/", d["boundary_loops"], "/", d["genus"], "(spacing %.3f)" % (d["mean_nearest_spacing"] / d["r0"]))'
}

row() {
  local name=$1 scale=$2 scene=$3
  local before after line
  before=$(topology "$scene")
  line=$("$surfel" relax "$scene" --steps "$steps" -o "$work/relaxed.surfel" | grep '^dt ')
  after=$(topology "$work/relaxed.surfel")
  local dt margin
  dt=$(sed -E 's/^dt ([^ ]+) tau.*/\1/' <<< "$line")
  margin=$(sed -nE 's/.*stability margin ([^x]+)x.*/\1/p' <<< "$line")
  echo "| $name | $scale | $dt | ${margin}x | $before | $after |"
}

echo "| scene | r0 | dt (tau) | margin | before: components / loops / genus (mean nearest spacing, r0) | after $steps steps |"
echo "|---|---|---|---|---|---|"
for shape in $shapes; do
  for count in ${counts:-200 2000 20000}; do
    "$surfel" new "$shape" --count "$count" -o "$work/$shape.surfel" > /dev/null
    row "$shape $count" 1 "$work/$shape.surfel"
  done
  [[ -n $counts ]] && continue
  "$surfel" new "$shape" --count 2000 --r0 0.001 -o "$work/$shape.surfel" > /dev/null
  row "$shape 2000" 0.001 "$work/$shape.surfel"
done
[[ -n $counts ]] && exit 0
for figure in weld cut crease stretch handle sphere-to-torus drape; do
  "$surfel" run ":$figure" -o "$work/$figure.surfel" > /dev/null
  row "$figure (after its timeline)" 1 "$work/$figure.surfel"
done
"$surfel" fit resources/samples/torus-3k.xyz -o "$work/fit.surfel" > /dev/null
r0=$("$surfel" info "$work/fit.surfel" --json | python3 -c 'import json, sys; print("%.3g" % json.load(sys.stdin)["r0"])')
row "fit of torus-3k.xyz" "$r0" "$work/fit.surfel"
