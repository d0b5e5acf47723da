#!/usr/bin/env bash
# The Python package: builds and installs ./python into a virtual environment (pip, maturin from
# PyPI, the Rust toolchain), runs its pytest suite (allantools, mimu allan --json, the repository's
# logs, Dask), then fmt and clippy on the python crate (its own cargo workspace).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
venv="$root/target/pyvenv"
# The package's own workspace builds into the repository's target dir too: the dependencies it
# shares with the workspace are built once (about 400 MB less disk than python/target).
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$root/target}"

cargo build --release -p mimu-cli >/dev/null   # test_allan.py compares with `mimu allan --json`
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --upgrade pip
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
  pytest allantools numpy "dask[distributed]"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
# from outside the source tree, so that the installed package is the one tested
(cd "$root/target" && "$venv/bin/python" -m pytest -q "$root/python/tests")

cargo fmt --manifest-path python/Cargo.toml -- --check
cargo clippy --manifest-path python/Cargo.toml --release --all-targets -- -D warnings
