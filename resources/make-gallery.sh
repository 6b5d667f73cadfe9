#!/usr/bin/env bash
# Rewrites the shipped figure scenes (resources/scenes/) from their builders
# and renders the README gallery (resources/docs/gallery/) headless, with
# the same commands the README shows. Usage: resources/make-gallery.sh [SURFEL]
set -euo pipefail
cd "$(dirname "$0")/.."
surfel=${1:-build/app/surfel}
out=resources/docs/gallery
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$out"

# name, extra options for run, options for render
figure() {
  local name=$1 run=$2 render=$3
  "$surfel" new "$name" -o "resources/scenes/$name.surfel" > /dev/null
  # shellcheck disable=SC2086
  "$surfel" run "resources/scenes/$name.surfel" $run -o "$work/$name.surfel"
  # shellcheck disable=SC2086
  "$surfel" render "$work/$name.surfel" -o "$out/$name.png" --size 480x360 $render
}

figure weld "" "--camera -60,55"
figure cut "" "--camera -60,55"
figure crease "" "--camera -45,35,0.8 --no-solids"
figure stretch "--steps 2500" "--camera -60,25"
figure handle "" "--camera -60,35 --mode flat --no-solids"
figure sphere-to-torus "" "--camera 0,55 --mode flat --no-solids"
figure drape "" "--camera 60,15"

# each figure as a sequence, as the paper shows its figures: four frames
# evenly spaced from the scene as shipped to the end of its run, one camera
sequence() {
  local name=$1 steps=$2 render=$3
  # shellcheck disable=SC2086
  "$surfel" render "resources/scenes/$name.surfel" -o "$out/$name-sequence.png" --size 240x180 --sequence 4 $steps $render
}

sequence weld "" "--camera -60,55"
sequence cut "" "--camera -60,55"
sequence crease "" "--camera -45,35,0.8 --no-solids"
sequence stretch "--steps 2500" "--camera -60,25"
sequence handle "" "--camera -60,35 --mode flat --no-solids"
sequence sphere-to-torus "" "--camera 0,55 --mode flat --no-solids"
sequence drape "" "--camera 60,15"
