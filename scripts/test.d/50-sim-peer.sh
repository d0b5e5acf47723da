#!/usr/bin/env bash
# mimu simulate against a peer: allantools and numpy must find the noise the simulator injected
# (bench/sim/allantools_check.py). One hour of the paper's array at 200 Hz, sampled directly
# (--dlpf off): the check compares the per-sample std with the white noise, which the DLPF of
# the paper board's preset would lower.
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cargo run --release -q -p mimu-cli -- simulate --preset paper --dump-config > "$tmp/array.toml"
cargo run --release -q -p mimu-cli -- simulate --config "$tmp/array.toml" --dlpf off \
  --profile static --duration 3600 --seed 5 -o "$tmp/static.csv"
python3 bench/sim/allantools_check.py "$tmp/static.csv" "$tmp/array.toml"
