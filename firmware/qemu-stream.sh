#!/usr/bin/env bash
# Boots the streaming image (src/bin/mimu-stream.rs) on QEMU's lm3s6965evb with UART0 on
# tcp:127.0.0.1:PORT, as a server: QEMU waits for one client (`mimu record tcp:127.0.0.1:PORT`)
# before it starts the board, which then streams the self-test scenario in a loop (mimu log
# format 1.1: header, raw frame and fused-output records, one frame per 5 ms of virtual time).
# Builds the image first. Runs until killed.
set -euo pipefail
port=${1:?usage: bash firmware/qemu-stream.sh PORT}
cd "$(dirname "$0")"
cargo build --release --bin mimu-stream
exec qemu-system-arm -cpu cortex-m3 -machine lm3s6965evb -display none -monitor none \
  -serial "tcp:127.0.0.1:${port},server=on,wait=on" \
  -kernel target/thumbv7m-none-eabi/release/mimu-stream
