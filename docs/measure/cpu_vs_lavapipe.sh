#!/bin/sh
# The CPU backend against lavapipe on the same cores (issue 32): the showcase at 800x600,
# `render --timings --frames 3` (the median frame), for each binary given and the GPU backend
# of the first, in turns, ROUNDS times, so that the machine's drift falls on all alike.
# Usage: docs/measure/cpu_vs_lavapipe.sh BIN [BIN ...]   (ROUNDS=3 by default)
set -eu
scene="$(dirname "$0")/../../scenes/showcase.toml"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
rounds="${ROUNDS:-3}"
time_of() { # BIN BACKEND METHOD
    "$1" render "$scene" --size 800x600 --backend "$2" --method "$3" --timings --frames 3 \
        -o "$out/frame.png" 2>&1 | awk '/total/ {print $2}'
}
for round in $(seq "$rounds"); do
    for method in none volumetric; do
        printf 'round %s %-10s gpu(%s) %s ms\n' "$round" "$method" "$(basename "$(dirname "$(dirname "$1")")")" \
            "$(time_of "$1" gpu "$method")"
        for bin in "$@"; do
            printf 'round %s %-10s cpu %s %s ms\n' "$round" "$method" "$bin" "$(time_of "$bin" cpu "$method")"
        done
    done
done
