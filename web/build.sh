#!/usr/bin/env bash
# Builds the browser viewer into web/dist/ (index.html, the wasm and its JS glue, the example
# scenes), which any static server can serve: `python3 -m http.server -d web/dist`.
set -euo pipefail
cd "$(dirname "$0")"

rustup target add wasm32-unknown-unknown >/dev/null
# wasm-bindgen-cli must be the version of the wasm-bindgen crate in the lock.
version=$(awk '$0 == "name = \"wasm-bindgen\"" { getline; gsub(/"/, "", $3); print $3 }' Cargo.lock)
if ! command -v wasm-bindgen >/dev/null || [ "$(wasm-bindgen --version | cut -d' ' -f2)" != "$version" ]; then
  # A debug build of the one binary used: 3 min to install here against 7 for the release
  # build of all three, and the same output (written in 3 s rather than 0.5).
  echo "installing wasm-bindgen-cli $version" >&2
  cargo install wasm-bindgen-cli --version "$version" --debug --bin wasm-bindgen
fi
cargo build --release --locked --target wasm32-unknown-unknown

rm -rf dist.tmp
mkdir -p dist.tmp/scenes
wasm-bindgen --target web --no-typescript --out-dir dist.tmp \
  target/wasm32-unknown-unknown/release/sdf_vao_web.wasm
cp static/* dist.tmp/
cp ../scenes/*.toml dist.tmp/scenes/
# The files the example scenes name, fetched relative to the scene.
mkdir -p dist.tmp/scenes/assets
cp ../scenes/assets/*.png dist.tmp/scenes/assets/
(cd ../scenes && ls *.toml | sed 's/\.toml$//' | awk 'BEGIN { printf "[" } { printf "%s\"%s\"", (NR > 1 ? ", " : ""), $0 } END { print "]" }') \
  > dist.tmp/examples.json
rm -rf dist
mv dist.tmp dist
echo "web/dist: $(du -b dist/sdf_vao_web_bg.wasm | cut -f1) bytes of wasm" >&2
