#!/usr/bin/env bash
# Firmware: builds both targets (QEMU self-test and LPC1768 board) for thumbv7m-none-eabi and
# runs the QEMU self-test twice: through `cargo run` (the runner in firmware/.cargo/config.toml)
# and under `-icount shift=0`, where its instruction count per frame is exact.
# Fails if a build fails, the self-test exits non-zero, or the whole per-frame path takes more
# than 1,500 instructions under -icount.
set -euo pipefail
cd "$(dirname "$0")/../../firmware"

echo "building the QEMU self-test and the LPC1768 firmware"
cargo build --release --workspace
bin=target/thumbv7m-none-eabi/release

echo "QEMU self-test (cargo run --release)"
timeout 300 cargo run --release --bin mimu-firmware

echo "QEMU self-test with -icount shift=0 (one instruction per virtual ns)"
out=$(timeout 300 qemu-system-arm -cpu cortex-m3 -machine lm3s6965evb -nographic \
  -semihosting-config enable=on,target=native -icount shift=0 \
  -kernel "$bin/mimu-firmware")
echo "$out"
# The whole per-frame path must stay within 1,500 instructions (exact under -icount).
per_frame=$(echo "$out" | sed -n 's/^\([0-9]*\) instructions per frame (bursts.*/\1/p')
[ -n "$per_frame" ] && [ "$per_frame" -le 1500 ] || {
  echo "instructions per frame: '${per_frame}', more than 1500"; exit 1; }

# The LPC1768 image as a flashable .bin (boot-ROM checksum; refuses code read protection).
python3 lpc1768/make-bin.py "$bin/mimu-lpc1768" "$bin/mimu-lpc1768.bin"
