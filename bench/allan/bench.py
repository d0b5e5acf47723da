#!/usr/bin/env python3
"""mimu allan against allantools.oadev on a 24 h, 100 Hz rate log (8.64 M samples), same run,
same ~100 log-spaced taus, both from the rate samples in memory (integration to phase
included on both sides). Prints both times (wall and CPU), the ratios and mimu's peak memory
against the input as f64; then 12 channels (4 IMUs x 3 axes) on all cores. Called by bench/allan/run.sh.

Single-thread times are the fastest of several runs on each side (allantools 3, mimu 5), as
timeit reports them: on a shared machine other work can only slow a run down. mimu is timed on
one thread and with the taus spread over every core (the same numbers to the bit); allantools
is numpy on one thread (it has no parallel code; BLAS threads pinned to 1). The load average is
printed before and after: a figure taken at a load above 1 is not a quiet machine's.
"""
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
import allantools  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MIMU = os.path.join(ROOT, "target", "release", "mimu")
SPEED = os.path.join(ROOT, "target", "release", "examples", "oadev_speed")
RATE = 100.0
N = 86_400 * 100
AT_RUNS = 3
MIMU_RUNS = 5


def load():
    return "load %.2f %.2f %.2f" % os.getloadavg()


def main():
    print(f"before: {load()}; {os.cpu_count()} cores")
    work = tempfile.mkdtemp(prefix="mimu-allan-bench-")
    rng = np.random.default_rng(2024)
    # gyro-like: bias + white (ARW 0.01 deg/sqrt(s)) + bias random walk (RRW 3e-4 deg/s/sqrt(s))
    y = 0.5 + 0.1 * rng.standard_normal(N) + np.cumsum(rng.standard_normal(N)) * 3e-5
    raw = os.path.join(work, "rate.f64")
    y.astype("<f8").tofile(raw)
    txt = os.path.join(work, "rate.txt")
    np.savetxt(txt, y, fmt="%.10g")
    ms = np.unique(np.round(np.logspace(0, np.log10(N // 4), 108)))
    taus = ms / RATE
    taus_file = os.path.join(work, "taus.txt")
    np.savetxt(taus_file, taus, fmt="%.2f")
    print(f"input: {N} samples at {RATE:g} Hz (24 h), {len(ms)} log-spaced taus "
          f"{taus[0]:g} s .. {taus[-1]:g} s, input as f64 = {N * 8 / 1e6:.1f} MB")

    # Both sides start from the rate samples in memory: allantools.oadev(data_type="freq")
    # integrates to phase inside, and so does mimu's figure (Phase::from_rate + the values).
    # Wall time is what a user waits; CPU time (this thread / process) is also printed
    # because on a shared machine the wall time counts the time other jobs had the core.
    t_at = c_at = float("inf")
    for _ in range(AT_RUNS):
        t = time.perf_counter()
        c = time.process_time()
        at_taus, at_dev, _, _ = allantools.oadev(y, rate=RATE, data_type="freq", taus=taus)
        t_at = min(t_at, time.perf_counter() - t)
        c_at = min(c_at, time.process_time() - c)
    print(f"allantools {allantools.__version__} oadev from rate (1 thread, best of {AT_RUNS}):  wall {t_at:7.3f} s   "
          f"CPU {c_at:7.3f} s")

    lib = json.loads(subprocess.run([SPEED, raw, repr(RATE), taus_file, "--channels", "12",
                                     "--repeat", str(MIMU_RUNS)],
                                    check=True, capture_output=True, text=True).stdout)
    print(f"mimu-allan OADEV from rate (1 thread, best of {MIMU_RUNS}):       wall {lib['oadev_s']:7.3f} s   "
          f"CPU {lib['oadev_cpu_s']:7.3f} s   ratio wall {t_at / lib['oadev_s']:5.1f}x, "
          f"CPU {c_at / lib['oadev_cpu_s']:5.1f}x   (integration alone {lib['phase_s']:.3f} s)")
    print(f"mimu-allan from rate + noise ID, edf, bounds, fit (1 thread, best of {MIMU_RUNS}): wall {lib['full_s']:7.3f} s   "
          f"ratio wall {t_at / lib['full_s']:5.1f}x")
    assert lib["par_equal"], "the threaded result differs from the serial one"
    print(f"mimu-allan OADEV from rate ({lib['par_threads']} threads, best of {MIMU_RUNS}):      wall {lib['oadev_par_s']:7.3f} s   "
          f"ratio wall {t_at / lib['oadev_par_s']:5.1f}x (allantools on 1 thread; same numbers to the bit)")
    print(f"mimu-allan from rate + noise ID, edf, bounds, fit ({lib['par_threads']} threads, best of {MIMU_RUNS}): wall {lib['full_par_s']:7.3f} s   "
          f"ratio wall {t_at / lib['full_par_s']:5.1f}x")

    taus_arg = ",".join(f"{v:.2f}" for v in taus)
    out_json = os.path.join(work, "out.json")
    cmd = ["/usr/bin/time", "-v", MIMU, "allan", txt, "--rate", "100", "--taus", taus_arg,
           "--json", out_json]
    t = time.perf_counter()
    run = subprocess.run(cmd, check=True, capture_output=True, text=True)
    t_cli = time.perf_counter() - t
    rss_kb = next(int(line.split()[-1]) for line in run.stderr.splitlines()
                  if "Maximum resident set size" in line)
    mine = json.load(open(out_json))["channels"][0]["deviations"]["oadev"]
    at = dict(zip(np.round(at_taus * RATE).astype(int), at_dev))
    worst = max(abs(p["dev"] - at[p["m"]]) / at[p["m"]] for p in mine)
    print(f"mimu allan CLI end to end, all cores (parse {os.path.getsize(txt) / 1e6:.0f} MB text, all of the above, JSON):"
          f" {t_cli:6.3f} s   ratio {t_at / t_cli:6.1f}x")
    print(f"mimu allan CLI peak memory: {rss_kb / 1e3:.1f} MB = {rss_kb * 1e3 / (N * 8):.2f} x the input as f64;"
          f" largest difference from allantools {worst:.1e} relative")
    per_ch = lib["channels_s"] / lib["channels"]
    print(f"12 channels (4 IMUs x 3 axes), full analysis on {lib['threads']} cores: {lib['channels_s']:.3f} s"
          f" ({per_ch:.3f} s per channel; allantools oadev alone would take {12 * t_at:.1f} s)")
    peak_py = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    print(f"(python side peak memory {peak_py:.0f} MB)")
    print(f"after: {load()}")
    for f in (raw, txt, taus_file, out_json):
        os.unlink(f)
    os.rmdir(work)


if __name__ == "__main__":
    sys.exit(main())
