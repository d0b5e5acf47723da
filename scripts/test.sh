#!/usr/bin/env bash
# The whole test suite, from a fresh machine: installs what it needs, then runs
# fmt, clippy, the docs (rustdoc warnings are errors), the host tests, the no_std
# build of the core for a Cortex-M3, the firmware self-test under QEMU and the
# peer-comparison tests.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

say() { printf '\n==> %s\n' "$*"; }

say "installing what the tests need"
rustup target add thumbv7m-none-eabi >/dev/null
rustup component add clippy rustfmt >/dev/null 2>&1 || true
if ! command -v qemu-system-arm >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends qemu-system-arm >/dev/null
fi
python3 -m pip install --quiet --disable-pip-version-check -r bench/requirements.txt

say "cargo fmt --check"
cargo fmt --all -- --check

say "cargo clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets -- -D warnings

say "cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

say "cargo test (workspace)"
cargo test --workspace --release

say "core builds for thumbv7m-none-eabi with no default features"
cargo build -p mimu-core --no-default-features --target thumbv7m-none-eabi --release

for extra in scripts/test.d/*.sh; do
  [ -e "$extra" ] || continue
  say "$extra"
  bash "$extra"
done

say "all tests passed"
