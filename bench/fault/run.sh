#!/usr/bin/env bash
# The fault detector's mean-test margins on the real 5-IMU robot logs: for each set given
# (default: the built-in one), the exclusions of healthy IMUs (both runs, their ten 4-IMU
# subsets, every step case), the latency of a 0.05 rad/s step at 60 onsets, and the offset a
# slow drift reaches before it is excluded. How MEAN_MARGINS (mimu_core::fault) was chosen.
# Usage: bench/fault/run.sh [W,W2,W4 ...]     (needs python3 with numpy)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -p mimu-cli >/dev/null
python3 bench/fault/margins.py "$@"
