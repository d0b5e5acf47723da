#!/usr/bin/env python3
"""Benchmark: `mimu fuse` against a pandas + numpy script doing the same, in the same run.

Generates (once) a 2 h, 4-IMU, 200 Hz array CSV with `mimu simulate` (1.44 M rows) and a static
calibration log, calibrates, then times both fusers end to end (read, bias, rotation,
inverse-variance weights, 30-sample moving average, write), checks that their outputs agree and
prints the speed ratio. Run from the repository root: python3 bench/fuse/run.py [--hours H]
"""
import argparse
import os
import subprocess
import sys
import time

import numpy as np
import pandas as pd

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))


def timed(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--hours", type=float, default=2.0)
    ap.add_argument("--work", default=os.path.join(ROOT, "target", "bench-fuse"))
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--no-build", action="store_true", help="use target/release/mimu as it is")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    if not args.no_build:
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "mimu-cli"], check=True, cwd=ROOT)
    mimu = os.path.join(ROOT, "target", "release", "mimu")
    seconds = int(args.hours * 3600)
    log = os.path.join(args.work, f"array-{seconds}s.csv")
    static = os.path.join(args.work, "static-600s.csv")
    calib = os.path.join(args.work, "calib.toml")
    if not os.path.exists(log):
        subprocess.run([mimu, "simulate", "--preset", "paper", "--profile", "sine:0.5:45:z",
                        "--duration", str(seconds), "--seed", "1", "-o", log], check=True)
    if not os.path.exists(static):
        subprocess.run([mimu, "simulate", "--preset", "paper", "--duration", "600", "--seed", "2",
                        "-o", static], check=True)
    subprocess.run([mimu, "calibrate", static, "-o", calib], check=True, stderr=subprocess.DEVNULL)
    rows = sum(1 for line in open(log) if line[0] != "#") - 1
    size_mb = os.path.getsize(log) / 1e6
    out_mimu = os.path.join(args.work, "fused-mimu.csv")
    out_peer = os.path.join(args.work, "fused-peer.csv")
    t_mimu = min(timed([mimu, "fuse", log, "--calib", calib, "-o", out_mimu]) for _ in range(args.repeat))
    t_peer = min(timed([sys.executable, os.path.join(HERE, "peer_fuse.py"), log, calib, out_peer])
                 for _ in range(args.repeat))
    a = pd.read_csv(out_mimu, comment="#").to_numpy()
    b = pd.read_csv(out_peer, comment="#").to_numpy()
    assert a.shape == b.shape, (a.shape, b.shape)
    diff = np.abs(a[29:, 1:] - b[29:, 1:]).max()
    print(f"input: {rows} rows x 4 IMUs at 200 Hz ({rows / 200 / 3600:.2f} h), {size_mb:.0f} MB")
    print(f"mimu fuse (mmse-ufir, K = 1, N = 30): {t_mimu:.2f} s ({rows / t_mimu / 1e6:.2f} M rows/s)")
    print(f"pandas + numpy peer:                  {t_peer:.2f} s ({rows / t_peer / 1e6:.2f} M rows/s)")
    print(f"speed-up: {t_peer / t_mimu:.1f}x (target >= 3x)")
    print(f"outputs agree: max |mimu - peer| = {diff:.2e} deg/s after the first 29 samples")
    if diff > 1e-6:
        sys.exit("outputs differ")


if __name__ == "__main__":
    main()
