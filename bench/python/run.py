#!/usr/bin/env python3
"""mimu.oadev against allantools.oadev in one process, on the same numpy array: 24 h of 100 Hz
rate samples (8.64 M, freq data), the same ~100 log-spaced taus as bench/allan/bench.py, both
from the rate samples in memory (integration to phase included on both sides). Best of several
runs each (other work on a shared machine can only slow a run down); prints both times, the
ratio, and the largest difference. Called by bench/python/run.sh.
"""
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import allantools  # noqa: E402
import numpy as np  # noqa: E402

import mimu  # noqa: E402

RATE = 100.0
N = 86_400 * 100
AT_RUNS = 3
MIMU_RUNS = 5


def best(f, runs):
    wall = cpu = float("inf")
    for _ in range(runs):
        t, c = time.perf_counter(), time.process_time()
        out = f()
        wall = min(wall, time.perf_counter() - t)
        cpu = min(cpu, time.process_time() - c)
    return out, wall, cpu


def main():
    rng = np.random.default_rng(2024)
    y = 0.5 + 0.1 * rng.standard_normal(N) + np.cumsum(rng.standard_normal(N)) * 3e-5
    ms = np.unique(np.round(np.logspace(0, np.log10(N // 4), 108)))
    taus = ms / RATE
    print(f"input: {N} samples at {RATE:g} Hz (24 h), {len(ms)} log-spaced taus "
          f"{taus[0]:g} s .. {taus[-1]:g} s; mimu {mimu.__version__}, allantools {allantools.__version__}, numpy {np.__version__}")
    at, t_at, c_at = best(lambda: allantools.oadev(y, rate=RATE, data_type="freq", taus=taus), AT_RUNS)
    print(f"allantools.oadev (best of {AT_RUNS}): wall {t_at:7.3f} s   CPU {c_at:7.3f} s")
    me, t_me, c_me = best(lambda: mimu.oadev(y, rate=RATE, data_type="freq", taus=taus), MIMU_RUNS)
    print(f"mimu.oadev       (best of {MIMU_RUNS}): wall {t_me:7.3f} s   CPU {c_me:7.3f} s")
    assert np.array_equal(at[0], me[0]) and np.array_equal(at[3], me[3]), "taus/ns differ"
    worst = float(np.max(np.abs(me[1] - at[1]) / at[1]))
    print(f"ratio: wall {t_at / t_me:5.1f}x, CPU {c_at / c_me:5.1f}x; same taus and ns, "
          f"largest difference {worst:.1e} relative")


if __name__ == "__main__":
    sys.exit(main())
