#!/usr/bin/env bash
# The board's live stream under QEMU: boots the streaming image (firmware/qemu-stream.sh) with
# UART0 on a local TCP port, records 2,000 frames with `mimu record tcp:127.0.0.1:PORT`, and
# checks the summary (2000 frames, 0 CRC errors) and that every fused and filtered rate equals
# the host chain's on the recorded raw frames, bit for bit (check-stream, mimu-selftest).
# Fails if any step fails. qemu-system-arm and the thumb target are installed by
# scripts/test.sh.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
tmp=$(mktemp -d)
qemu_pid=""
cleanup() {
  if [ -n "$qemu_pid" ]; then kill "$qemu_pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT

cargo build --release -q -p mimu-cli -p mimu-selftest --bins
bin=${CARGO_TARGET_DIR:-$root/target}/release
# The firmware builds in its own workspace and target dir (see 30-firmware.sh).
(cd firmware && env -u CARGO_TARGET_DIR cargo build --release -q --bin mimu-stream)

# A free port: bind to port 0 and read what the system gave.
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
env -u CARGO_TARGET_DIR bash firmware/qemu-stream.sh "$port" > "$tmp/qemu.log" 2>&1 &
qemu_pid=$!
# QEMU accepts one client and waits for it: wait for its message, do not probe the port.
for _ in $(seq 1 300); do
  grep -q "waiting for connection" "$tmp/qemu.log" && break
  sleep 0.1
done
grep -q "waiting for connection" "$tmp/qemu.log" || { cat "$tmp/qemu.log"; exit 1; }

summary=$(timeout 120 "$bin/mimu" record "tcp:127.0.0.1:$port" --frames 2000 -o "$tmp/stream.mimulog")
echo "$summary"
[ "$summary" = "recorded 2000 frames, 0 CRC errors" ] || { echo "unexpected summary"; exit 1; }
"$bin/check-stream" "$tmp/stream.mimulog"
"$bin/mimu" info "$tmp/stream.mimulog" | head -8
