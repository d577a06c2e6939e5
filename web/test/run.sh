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
"$binary" render "$repo/scenes/showcase.toml" --size 160x120 --backend gpu -q -o out/native-gpu.png
node browser.mjs "$repo" "$repo/web/test/out" "$repo/web/test/out/native-gpu.png"
