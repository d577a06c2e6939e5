#!/usr/bin/env bash
# The browser test: builds the page (web/build.sh), renders the showcase natively on the GPU
# for comparison, and drives the page in headless Chromium (browser.mjs). Installs Debian's
# chromium and puppeteer-core when missing. Artefacts (screenshots, browser.json) in
# web/test/out/. Usage: web/test/run.sh [SDF_VAO_BINARY]
set -euo pipefail
cd "$(dirname "$0")"
repo=$(cd ../.. && pwd)
binary=${1:-$repo/target/debug/sdf-vao}

if ! command -v chromium >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq chromium >/dev/null
fi
[ -d node_modules/puppeteer-core ] || npm ci --no-audit --no-fund --silent
../build.sh
rm -rf out
mkdir -p out
# The native GPU renders the page is held to: the showcase, its compare-mode reference (exact,
# 16 chords a side, as contract::gpu_reference_scene sets it), both AO terms in 16 bits for the heat
# map, the showcase under its environment map, and 16 frames of the showcase accumulated.
native() { "$binary" render "$1" --size 160x120 --backend gpu -q "${@:3}" -o "out/$2"; }
native "$repo/scenes/showcase.toml" native-gpu.png
native "$repo/scenes/showcase.toml" native-ao.png --ao-only --bit-depth 16
exact=(--method exact --chords 16)
native "$repo/scenes/showcase.toml" native-exact.png "${exact[@]}"
native "$repo/scenes/showcase.toml" native-exact-ao.png "${exact[@]}" --ao-only --bit-depth 16
native "$repo/scenes/showcase_env.toml" native-env.png
native "$repo/scenes/showcase.toml" native-acc16.png --accumulate 16
node browser.mjs "$repo" "$repo/web/test/out" "$repo/web/test/out"
