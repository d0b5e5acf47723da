#!/usr/bin/env python3
"""mimu allan against allantools on identical input, every deviation, to 1e-9 relative.

Inputs: PHASE.DAT as phase, the same data as rates, NBS14 (1000 points, fractional frequency)
and a seeded 200 000-sample gyro-like rate log (bias + white + random walk). For each, every
deviation mimu implements is computed by `mimu allan --json -` and by allantools at the same
averaging factors; the deviation must agree to 1e-9 relative and the term count n exactly.
"""
import json
import os
import subprocess
import sys
import tempfile

import allantools
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MIMU = os.path.join(ROOT, "target", "release", "mimu")
REF = os.path.join(ROOT, "tests", "data", "stable32")
FUNCS = {
    "adev": allantools.adev,
    "oadev": allantools.oadev,
    "mdev": allantools.mdev,
    "hdev": allantools.hdev,
    "ohdev": allantools.ohdev,
    "tdev": allantools.tdev,
    "totdev": allantools.totdev,
}


def run_mimu(path, kind, rate, taus):
    cmd = [MIMU, "allan", path, "--data", kind, "--rate", repr(rate), "--unit", "1/s",
           "--dev", ",".join(FUNCS), "--taus", ",".join(repr(t) for t in taus), "--json", "-"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out)["channels"][0]["deviations"]


def compare(label, data, kind, rate, ms):
    ms = sorted(set(int(m) for m in ms))
    taus = [m / rate for m in ms]
    with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
        np.savetxt(f, data, fmt="%.17g")
        path = f.name
    try:
        ours = run_mimu(path, kind, rate, taus)
    finally:
        os.unlink(path)
    worst = 0.0
    for name, fn in FUNCS.items():
        at_taus, at_dev, _, at_n = fn(data, rate=rate, data_type="phase" if kind == "phase" else "freq",
                                       taus=np.array(taus))
        mine = {p["m"]: p for p in ours[name]}
        assert len(at_taus) > 0, f"{label} {name}: allantools returned nothing"
        for t, d, n in zip(at_taus, at_dev, at_n):
            m = int(round(t * rate))
            assert m in mine, f"{label} {name}: mimu has no m={m}"
            p = mine[m]
            rel = abs(p["dev"] - d) / abs(d) if d != 0 else abs(p["dev"])
            worst = max(worst, rel)
            assert rel < 1e-9, f"{label} {name} m={m}: mimu {p['dev']!r} allantools {d!r} ({rel:.2e})"
            assert p["n"] == int(n), f"{label} {name} m={m}: n {p['n']} vs allantools {int(n)}"
    print(f"  {label}: 7 deviations x {len(ms)} taus agree with allantools, worst {worst:.1e} relative")


def main():
    if not os.path.exists(MIMU):
        sys.exit(f"{MIMU} missing: run cargo build --release -p mimu-cli first")
    phase = np.loadtxt(os.path.join(REF, "phasedat", "PHASE.DAT"))
    octave_all = [1, 2, 3, 4, 5, 7, 8, 10, 16, 20, 32, 50, 64, 100, 128, 150, 200]
    compare("PHASE.DAT (phase)", phase, "phase", 1.0, octave_all)
    compare("PHASE.DAT (as rate)", np.diff(phase), "rate", 1.0, octave_all)
    nbs = np.loadtxt(os.path.join(REF, "nbs14", "nbs14_1000_freq.txt"))
    compare("NBS14 1000 (freq)", nbs, "freq", 1.0, [1, 10, 100, 3, 30, 200])
    rng = np.random.default_rng(20240613)
    n, rate = 200_000, 100.0
    y = 0.4 + 0.1 * rng.standard_normal(n) + np.cumsum(rng.standard_normal(n)) * 3e-5
    ms = np.unique(np.round(np.logspace(0, np.log10(n // 5), 40)))
    compare("seeded gyro log, 200k samples at 100 Hz", y, "rate", rate, ms)
    print("allantools comparison passed")


if __name__ == "__main__":
    main()
