#!/usr/bin/env bash
# The whole test suite, from a fresh machine: installs what it needs, then runs
# fmt, clippy, the docs (rustdoc warnings are errors), the host tests, the no_std
# build of the core for a Cortex-M3, the firmware self-test under QEMU and the
# peer-comparison tests.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

say() { printf '\n==> %s\n' "$*"; }
target=${CARGO_TARGET_DIR:-$root/target}
# Free disk where the builds go, printed at the start and the end (a run needs about 2.5 GB:
# the workspace's builds, the firmware's and the Python package's, and the virtual environment).
free_mb() { df -Pm "$root" | awk 'NR == 2 { print $4 }'; }
free_disk() { echo "$(free_mb) MB free"; }
# The debug profile only serves clippy here: no incremental caches (a few hundred MB).
export CARGO_INCREMENTAL=0

say "installing what the tests need ($(free_disk))"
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

# Nothing after this point reads the debug profile's output: where disk is short, drop it.
if [ "$(free_mb)" -lt 4000 ] && [ -d "$target/debug" ]; then
  say "less than 4 GB free: removing the debug profile's build ($target/debug)"
  rm -rf "$target/debug"
fi

say "cargo test (workspace)"
cargo test --workspace --release

say "core builds for thumbv7m-none-eabi with no default features"
cargo build -p mimu-core --no-default-features --target thumbv7m-none-eabi --release

for extra in scripts/test.d/*.sh; do
  [ -e "$extra" ] || continue
  say "$extra"
  bash "$extra"
done

say "all tests passed ($(free_disk))"
