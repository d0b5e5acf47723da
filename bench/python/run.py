#!/usr/bin/env python3
"""mimu.oadev against allantools.oadev in one process, on the same numpy array: 24 h of 100 Hz
rate samples (8.64 M, freq data), the same ~100 log-spaced taus as bench/allan/bench.py, both
from the rate samples in memory (integration to phase included on both sides). Best of several
runs each (other work on a shared machine can only slow a run down); prints both times, the
ratios of mimu on one thread (threads=1) and on every core (threads=None), the largest
difference, and the load average before and after (a figure taken at a load above 1 is not
a quiet machine's). allantools is numpy on one thread (no parallel code of its own; BLAS
threads are pinned to 1 here and oadev does not use BLAS). Called by bench/python/run.sh.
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


def load():
    return "load %.2f %.2f %.2f" % os.getloadavg()


def main():
    print(f"before: {load()}; {os.cpu_count()} cores")
    rng = np.random.default_rng(2024)
    y = 0.5 + 0.1 * rng.standard_normal(N) + np.cumsum(rng.standard_normal(N)) * 3e-5
    ms = np.unique(np.round(np.logspace(0, np.log10(N // 4), 108)))
    taus = ms / RATE
    print(f"input: {N} samples at {RATE:g} Hz (24 h), {len(ms)} log-spaced taus "
          f"{taus[0]:g} s .. {taus[-1]:g} s; mimu {mimu.__version__}, allantools {allantools.__version__}, numpy {np.__version__}")
    at, t_at, c_at = best(lambda: allantools.oadev(y, rate=RATE, data_type="freq", taus=taus), AT_RUNS)
    print(f"allantools.oadev, 1 thread (numpy)     (best of {AT_RUNS}): wall {t_at:7.3f} s   "
          f"CPU {c_at:7.3f} s")
    me, t_me, c_me = best(lambda: mimu.oadev(y, rate=RATE, data_type="freq", taus=taus,
                                             threads=1), MIMU_RUNS)
    print(f"mimu.oadev, threads=1                  (best of {MIMU_RUNS}): wall {t_me:7.3f} s   "
          f"CPU {c_me:7.3f} s   ratio wall {t_at / t_me:5.1f}x, CPU {c_at / c_me:5.1f}x")
    threads = f"MIMU_THREADS={os.environ['MIMU_THREADS']}" if "MIMU_THREADS" in os.environ \
        else "all cores"
    par, t_par, c_par = best(lambda: mimu.oadev(y, rate=RATE, data_type="freq", taus=taus),
                             MIMU_RUNS)
    print(f"mimu.oadev, threads=None ({threads}, {os.cpu_count()} here) (best of {MIMU_RUNS}): "
          f"wall {t_par:7.3f} s   CPU {c_par:7.3f} s   ratio wall {t_at / t_par:5.1f}x "
          f"(allantools on 1 thread)")
    for r in (me, par):
        assert np.array_equal(at[0], r[0]) and np.array_equal(at[3], r[3]), "taus/ns differ"
    assert all(np.array_equal(a, b) for a, b in zip(me, par)), "threads changed a number"
    worst = float(np.max(np.abs(me[1] - at[1]) / at[1]))
    print(f"same taus and ns as allantools, largest difference {worst:.1e} relative; "
          f"1 thread and all cores equal to the bit")
    print(f"after: {load()}")


if __name__ == "__main__":
    sys.exit(main())
