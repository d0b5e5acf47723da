#!/usr/bin/env bash
# mimu.oadev (threads=1 and all cores) against allantools.oadev (numpy, 1 thread) in one Python
# process (bench/python/run.py): installs
# ./python (release build) and allantools into target/pyvenv first.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv="$(pwd)/target/pyvenv"
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check allantools numpy
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps ./python
root="$(pwd)"
# run from target/ (as before), the script by absolute path
cd target && "$venv/bin/python" "$root/bench/python/run.py"
