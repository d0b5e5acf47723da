#!/usr/bin/env bash
# The demo, from a fresh machine: builds mimu and runs the main job on built-in data.
# It re-runs the paper's experiments on the simulated paper array (`mimu reproduce`)
# and prints where the report is.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -p mimu-cli
out=${1:-out/reproduce}
./target/release/mimu reproduce -o "$out"
echo
echo "report: $out/report.md (figures and results.json beside it)"
