#!/usr/bin/env bash
# Regenerates the README's figures (docs/figures/*.png) from built-in data: the simulated paper
# array (seeded) and the real 5-IMU robot run in tests/data/multi-imu-5-robot. Each figure is
# made by the command a user would run; the script prints every command.
#
#   scripts/figures.sh [OUT_DIR]     (default docs/figures)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
out=${1:-docs/figures}
mkdir -p "$out"
cargo build --release -p mimu-cli
target=${CARGO_TARGET_DIR:-$root/target}
mimu=$target/release/mimu
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
exec 3>&2 # the commands are printed here even where their own messages are silenced
run() {
    echo "+ mimu ${*}" >&3
    "$mimu" "$@"
}

# 1. Allan deviation of the paper's array at rest: 4 MPU9150s x 3 axes, 30 min at 200 Hz through
#    the 42 Hz DLPF; fitted term lines over the taus they were fitted on, 68 % bands.
run simulate --preset paper --profile static --duration 1800 --rate 200 --seed 1 -o "$work/static.csv" >/dev/null
run allan "$work/static.csv" --plot "$out/allan-paper-array.png" >/dev/null

# 2. The real robot run: each IMU (calibrated on the first 2 s at rest, rotated into the body
#    frame by the Kalibr chain) under the fused rate, with a zoom.
data=tests/data/multi-imu-5-robot
imus=()
for i in 1 2 3 4 5; do imus+=(--imu "$data/talbot_ugv_run1_imu$i.csv"); done
run calibrate "${imus[@]}" --to-s 2 --kalibr-chain "$data/kalibr_imu_chain_000-imu.yaml" \
    --kalibr-noise -o "$work/robot.toml" 2>/dev/null
run fuse "${imus[@]}" --calib "$work/robot.toml" --method mmse -o "$work/robot-fused.csv" 2>/dev/null
run plot "${imus[@]}" --calib "$work/robot.toml" --fused "$work/robot-fused.csv" --axis z \
    --zoom 30:2 -o "$out/plot-robot-z.png" 2>/dev/null

# 3. The UFIR horizon for the paper's array (the calibration of the static log above) against a
#    0.5 Hz, 45 deg/s input, in the style of the paper's Fig 5.
run calibrate "$work/static.csv" -o "$work/paper.toml" 2>/dev/null
run horizon --rate 200 --calib "$work/paper.toml" --freq 0.5 --amplitude 45 \
    --plot "$out/horizon-paper.png" >/dev/null

echo "figures in $out:"
ls -1 "$out"
