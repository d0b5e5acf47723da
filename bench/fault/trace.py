#!/usr/bin/env python3
"""What limits the fault detector on the real 5-IMU robot logs, from its own statistics
(`mimu fuse --fault-tolerant --fault-trace`), calibrated as the robot tests and margins.py do:

- healthy runs: per IMU, the rms of its leave-one-out residual (after the detector's learnt
  relative model) and the largest angle that residual turns over any window of 4 to 128 samples
  (|sum r| dt, mrad): the healthy disagreement a step must outgrow. A 0.05 rad/s step turns
  that angle in angle / 0.05 s (twice that where the healthy angle runs the other way);
- the step cases (default: the one over 0.3 s at the built-in settings, a held-out onset, and
  the slowest before each sensor's own mean was left out of its E_w), 0.3 s after the onset:
  for the step's IMU axis and each mean window (W, W/2, W/4), the window mean, the mean at
  which the window would alarm (|m| / sqrt(ratio)) and the parts of its variance: the white
  standard error and the common and own disagreement under the margin k (sqrt(c E_w),
  sqrt(O_i); mimu_core::fault).

Usage: python3 bench/fault/trace.py [RUN:ONSET_S:AXIS ...]   (after `cargo build --release`)
"""
import csv
import math
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import margins as M  # noqa: E402

WINDOWS = ("w", "w2", "w4")
MARGINS = (6.0, 17.0, 18.0)  # mimu_core::fault::MEAN_MARGINS
SLOW = ["talbot_ugv_run1:52.5:2", "csl_wlk_run1:30:2"]


def traced(files, calib, work, tag):
    """The trace rows as dicts, and the first fused stamp."""
    out, trace = os.path.join(work, tag + ".csv"), os.path.join(work, tag + ".trace.csv")
    subprocess.run([M.MIMU, "fuse", *M.imu_args(files), "--calib", calib, "--method", "mmse",
                    "-o", out, "--fault-tolerant", "--fault-trace", trace],
                   check=True, capture_output=True)
    with open(trace) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    t0 = next(float(l.split(",")[0]) for l in open(out) if l[0] not in "#t")
    return rows, t0


def healthy_angles(rows, rate_hz):
    series = {}
    for r in rows:
        series.setdefault((int(r["imu"]), r["axis"]), []).append(float(r["residual"]))
    for imu in sorted({k[0] for k in series}):
        rms, worst = [], 0.0
        for axis in "xyz":
            x = [0.0 if math.isnan(v) else v for v in series[(imu, axis)]]
            rms.append(math.sqrt(sum(v * v for v in x) / len(x)))
            c = [0.0]
            for v in x:
                c.append(c[-1] + v)
            for L in range(4, 129):
                worst = max(worst, max(abs(c[i + L] - c[i]) for i in range(len(x) - L + 1)))
        angle = worst / rate_hz * 1e3
        print(f"  imu{imu + 1}: residual rms x/y/z {' / '.join(f'{v:.4f}' for v in rms)} rad/s;"
              f" largest window angle {angle:.1f} mrad (a 0.05 rad/s step turns it in"
              f" {angle / 50:.3f} s)")


def main():
    cases = sys.argv[1:] or SLOW
    work = tempfile.mkdtemp(prefix="mimu-fault-trace-")
    try:
        calib = os.path.join(work, "robot.toml")
        M.calibrate(M.imus("talbot_ugv_run1"), calib)
        t0 = {}
        for run in M.RUNS:
            rows, t0[run] = traced(M.imus(run), calib, work, "h-" + run)
            frames = int(rows[-1]["sample"]) + 1
            rate = (frames - 1) / float(rows[-1]["t_s"])
            print(f"{run}, healthy ({frames} frames at {rate:.1f} Hz):")
            healthy_angles(rows, rate)
        for case in cases:
            run, onset, axis = case.split(":")
            onset, axis = float(onset), int(axis)

            def add(g, _dt, axis=axis):
                g[axis] += M.STEP
                return g
            files = M.imus(run)
            files[M.FAULTY] = M.inject(files[M.FAULTY], os.path.join(work, "in.csv"), t0[run],
                                       onset, add)
            rows, _ = traced(files, calib, work, "step")
            rate = (int(rows[-1]["sample"])) / float(rows[-1]["t_s"])
            at = round((onset + 0.3) * rate)
            mine = [r for r in rows if int(r["imu"]) == M.FAULTY and int(r["sample"]) == at]
            # the body axis the step shows on: the largest W/4 mean
            r = max(mine, key=lambda r: abs(float(r["mean_w4"])))
            print(f"{run}, step of {M.STEP} rad/s on imu3's axis {axis} at {onset:g} s, "
                  f"body {r['axis']}, 0.3 s later (sample {at}), variance test "
                  f"{float(r['variance_ratio']):.2f} x its threshold:")
            for w, k in zip(WINDOWS, MARGINS):
                m, ratio = float(r["mean_" + w]), float(r["ratio_" + w])
                level = abs(m) / math.sqrt(ratio) if ratio > 0 else float("inf")
                se, com, own = (float(r[c + "_" + w]) for c in ("se", "common", "own"))
                print(f"  window {w.upper()}: mean {m:+.4f} rad/s, alarms at {level:.4f} rad/s"
                      f" = z sqrt({se:.4f}^2 + {k:g} max({com:.4f}, {own:.4f})^2)")
    finally:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
