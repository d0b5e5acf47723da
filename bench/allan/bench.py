#!/usr/bin/env python3
"""mimu allan against allantools.oadev on a 24 h, 100 Hz rate log (8.64 M samples), same run,
same ~100 log-spaced taus: first both from the rate samples in memory (integration to phase
included on both sides), then whole process: `mimu allan` on the text file and on a .npy
against pandas.read_csv / numpy.load + allantools.oadev, then the text parsing alone in MB/s.
Prints both times (wall and CPU), the ratios and mimu's peak memory against the input as f64;
then 12 channels (4 IMUs x 3 axes) on all cores. Called by bench/allan/run.sh.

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
PARSE = os.path.join(ROOT, "target", "release", "examples", "parse_speed")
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
    txt = os.path.join(work, "rate.txt")
    np.savetxt(txt, y, fmt="%.10g")
    # every side works on the text's samples (10 digits), read correctly rounded
    y = np.array([float(v) for v in open(txt).read().split()])
    raw = os.path.join(work, "rate.f64")
    y.astype("<f8").tofile(raw)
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
    # the .npy holds the text's samples exactly, so both inputs are one
    import pandas as pd
    npy = os.path.join(work, "rate.npy")
    np.save(npy, y)

    def cli(path):
        """mimu allan whole process on `path`: best wall time of MIMU_RUNS, its CPU, peak RSS."""
        best = (float("inf"), 0.0, 0)
        for _ in range(MIMU_RUNS):
            cmd = ["/usr/bin/time", "-f", "%e %U %S %M", MIMU, "allan", path, "--rate", "100",
                   "--taus", taus_arg, "--json", out_json]
            t = time.perf_counter()
            run = subprocess.run(cmd, check=True, capture_output=True, text=True)
            wall = time.perf_counter() - t
            _, user, sys_s, rss = run.stderr.strip().splitlines()[-1].split()
            if wall < best[0]:
                best = (wall, float(user) + float(sys_s), int(rss))
        return best

    # the peer's reading, in this process (python and pandas already imported: in its favour)
    t_pd = t_np = c_pd = c_np = float("inf")
    for _ in range(AT_RUNS):
        t, c = time.perf_counter(), time.process_time()
        y_pd = pd.read_csv(txt, header=None).to_numpy()[:, 0]
        t_pd = min(t_pd, time.perf_counter() - t)
        c_pd = min(c_pd, time.process_time() - c)
        t, c = time.perf_counter(), time.process_time()
        y_np = np.load(npy)
        t_np = min(t_np, time.perf_counter() - t)
        c_np = min(c_np, time.process_time() - c)
    assert np.allclose(y_pd, y_np, rtol=1e-15, atol=0), "pandas and numpy read different samples"
    del y_pd, y_np
    txt_mb = os.path.getsize(txt) / 1e6
    t_text, cpu_text, rss_text = cli(txt)
    mine = json.load(open(out_json))["channels"][0]["deviations"]["oadev"]
    at = dict(zip(np.round(at_taus * RATE).astype(int), at_dev))
    worst = max(abs(p["dev"] - at[p["m"]]) / at[p["m"]] for p in mine)
    t_npy, cpu_npy, rss_npy = cli(npy)
    mine_npy = json.load(open(out_json))["channels"][0]["deviations"]["oadev"]
    assert [p["dev"] for p in mine_npy] == [p["dev"] for p in mine], "text and .npy differ"
    peer_text = t_pd + t_at
    peer_npy = t_np + t_at
    print(f"pandas {pd.__version__} read_csv of the {txt_mb:.0f} MB text (best of {AT_RUNS}): {t_pd:6.3f} s;"
          f" numpy.load of the .npy: {t_np:6.3f} s")
    print(f"mimu allan CLI whole process from text (parse, integrate, OADEV, noise ID, edf, bounds, fit, JSON;"
          f" best of {MIMU_RUNS}): {t_text:6.3f} s wall, {cpu_text:.3f} s CPU")
    print(f"  against pandas.read_csv + allantools.oadev ({peer_text:.3f} s wall, {c_pd + c_at:.3f} s CPU):"
          f" ratio {peer_text / t_text:6.1f}x wall, {(c_pd + c_at) / cpu_text:5.1f}x CPU (mimu's CPU on all its threads)")
    print(f"mimu allan CLI whole process from .npy (best of {MIMU_RUNS}): {t_npy:6.3f} s wall, {cpu_npy:.3f} s CPU")
    print(f"  against numpy.load + allantools.oadev ({peer_npy:.3f} s wall, {c_np + c_at:.3f} s CPU):"
          f" ratio {peer_npy / t_npy:6.1f}x wall, {(c_np + c_at) / cpu_npy:5.1f}x CPU")
    print(f"mimu allan CLI peak memory: from text {rss_text / 1e3:.1f} MB = {rss_text * 1e3 / (N * 8):.2f} x the"
          f" input as f64, from .npy {rss_npy / 1e3:.1f} MB = {rss_npy * 1e3 / (N * 8):.2f} x;"
          f" largest difference from allantools {worst:.1e} relative")
    parse = json.loads(subprocess.run([PARSE, txt, "--repeat", str(MIMU_RUNS)], check=True,
                                      capture_output=True, text=True).stdout)
    print(f"text parsing alone (the one table reader, {parse['rows']} rows, best of {MIMU_RUNS}):"
          f" 1 thread {parse['whole_1_mb_s']:.0f} MB/s; all {parse['cores']} cores"
          f" {parse['whole_all_mb_s']:.0f} MB/s whole columns (mimu allan),"
          f" {parse['rows_all_mb_s']:.0f} MB/s row by row (fuse, convert, info)")
    per_ch = lib["channels_s"] / lib["channels"]
    print(f"12 channels (4 IMUs x 3 axes), full analysis on {lib['threads']} cores: {lib['channels_s']:.3f} s"
          f" ({per_ch:.3f} s per channel; allantools oadev alone would take {12 * t_at:.1f} s)")
    peak_py = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e3
    print(f"(python side peak memory {peak_py:.0f} MB)")
    print(f"after: {load()}")
    for f in (raw, txt, npy, taus_file, out_json):
        os.unlink(f)
    os.rmdir(work)


if __name__ == "__main__":
    sys.exit(main())
