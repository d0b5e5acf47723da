#!/usr/bin/env bash
# mimu allan vs allantools.oadev on a 24 h, 100 Hz log, same run, same ~100 taus; prints the
# ratios of mimu on 1 thread and on all cores (allantools: numpy, 1 thread), the whole process
# from text and from .npy against pandas / numpy + allantools, the text parsing speed in MB/s,
# mimu's peak memory against the input as f64, and 12 channels on all cores.
# Usage: bench/allan/run.sh   (needs python3 with bench/requirements.txt, /usr/bin/time)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -p mimu-cli -p mimu-allan --example oadev_speed >/dev/null
cargo build --release -p mimu-io --example parse_speed >/dev/null
python3 bench/allan/bench.py
