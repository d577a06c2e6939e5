#!/usr/bin/env bash
# The per-scene table of docs/pictures.md: every shipped and held-out scene, AO only, on the GPU,
# before (the former default: one sample set, no filter, pipes to depth 2, which give the same
# bytes as a build of 43863f2) and after (the defaults, one frame and 16 accumulated), each
# scored by score.py against the CPU's exact reference (64x64 chords), rendered once into REFS.
#   docs/measure/table.sh SIZE REFS [SCENE ...]     e.g. docs/measure/table.sh 320x240 /tmp/refs
# SCENEs are names under scenes/ without .toml; all shipped and held-out ones when none is given.
# Needs python3 with numpy, pillow and flip-evaluator (pip install flip-evaluator).
set -euo pipefail
size=$1 refs=$2
repo=$(cd "$(dirname "$0")/../.." && pwd)
after=$repo/target/release/sdf-vao
out=$(mktemp -d)
mkdir -p "$refs"
echo "| scene | before (MAE / FLIP / structure) | after, 1 frame | after, 16 frames |"
echo "| --- | --- | --- | --- |"
scenes=("${@:3}")
[ ${#scenes[@]} -gt 0 ] || scenes=(cavity cornell csg floating hall pillars plane shelves showcase \
  showcase_env sphere_on_plane stones table terrain thin_wall \
  held_out/corner_bench held_out/ball_in_corner held_out/shelf_stack)
for s in "${scenes[@]}"; do
  n=$(basename "$s")
  ref=$refs/$n-$size.png
  [ -f "$ref" ] || "$after" render "$repo/scenes/$s.toml" --method exact --backend cpu \
    --ao-only --bit-depth 16 --size "$size" --quiet -o "$ref"
  render() { "$1" render "$repo/scenes/$s.toml" --ao-only --bit-depth 16 --size "$size" \
    --backend gpu --quiet -o "$out/$2.png" "${@:3}"; }
  render "$after" before --decorrelation none --denoise none --pipe-steps 2
  render "$after" after
  render "$after" after16 --accumulate 16
  line="| $n"
  for v in before after after16; do
    line="$line | $(python3 "$repo/docs/measure/score.py" "$ref" "$out/$v.png" | awk '{print $3 " / " $5 " / " $7}')"
  done
  echo "$line |"
done
rm -rf "$out"
