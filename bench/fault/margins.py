#!/usr/bin/env python3
"""The fault detector's mean-test margins (`mimu fuse --fault-margins W,W2,W4`) measured on the
real 5-IMU robot logs in tests/data/multi-imu-5-robot, as the robot tests use them
(crates/mimu-cli/tests/fuse_fault_robot.rs): calibrated on the first 2 s of talbot_ugv_run1
with the Kalibr chain's rotations and noise densities. For each margin set it prints

- healthy exclusions: any exclusion on the two healthy runs and on the ten 4-IMU arrays made by
  leaving one IMU out (each calibrated alike), and any healthy IMU excluded in a step case;
- steps: a 0.05 rad/s bias step on imu3, each of its axes, onsets every 5 s (talbot 5-65 s, csl
  5-35 s: 60 cases): how many are excluded within 0.3 s, the median and worst latency, how many
  are classified `step`, and the cases over 0.3 s; then the same at held-out onsets, 2.5 s
  after the others' (talbot 2.5-67.5 s, csl 2.5-37.5 s: 66 cases), which were not looked at
  when the built-in settings were chosen;
- drifts: a drift on imu3's x axis of 0.005 and 0.01 rad/s per second (talbot from 20 s, csl from
  10 s): the offset it has reached when imu3 is excluded (rad/s).

Usage: bench/fault/run.sh [W,W2,W4 ...]   (no argument: the built-in margins)
"""
import concurrent.futures as cf
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGET = os.environ.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
MIMU = os.path.join(TARGET, "release", "mimu")
DATA = os.path.join(ROOT, "tests", "data", "multi-imu-5-robot")
CHAIN = os.path.join(DATA, "kalibr_imu_chain_000-imu.yaml")
RUNS = {"talbot_ugv_run1": range(5, 66, 5), "csl_wlk_run1": range(5, 36, 5)}
# step onsets between the tuning ones, for a check on data the settings were not chosen on
HELD_OUT = {run: [o - 2.5 for o in onsets] + [onsets[-1] + 2.5] for run, onsets in RUNS.items()}
DRIFT_ONSET_S = {"talbot_ugv_run1": 20.0, "csl_wlk_run1": 10.0}
FAULTY = 2  # imu3
STEP = 0.05  # rad/s
DRIFTS = (0.005, 0.01)  # rad/s per s


def imus(run, skip=None):
    return [os.path.join(DATA, f"{run}_imu{i}.csv") for i in range(1, 6) if i - 1 != skip]


def imu_args(files):
    return [a for f in files for a in ("--imu", f)]


def calibrate(files, out):
    subprocess.run([MIMU, "calibrate", *imu_args(files), "--to-s", "2.0", "--kalibr-chain", CHAIN,
                    "-o", out, "--kalibr-noise"], check=True, capture_output=True)


def fuse(files, calib, margins, out):
    """The exclusions (imu index, axis, t_s, kind) and the first fused stamp."""
    events = out + ".events.csv"
    cmd = [MIMU, "fuse", *imu_args(files), "--calib", calib, "--method", "mmse", "-o", out,
           "--fault-tolerant", "--events", events]
    if margins:
        cmd += ["--fault-margins", margins]
    subprocess.run(cmd, check=True, capture_output=True)
    excl = []
    for line in open(events).read().splitlines()[2:]:
        c = line.split(",")
        if c[4] == "excluded":
            excl.append((int(c[2]), c[3], float(c[1]), c[5]))
    t0 = next(float(l.split(",")[0]) for l in open(out) if l[0] not in "#t")
    return excl, t0


def inject(src, out, t0_s, onset_s, change):
    """imu3's file with `change(reading, seconds since the onset)` from the onset on."""
    lines = open(src).read().splitlines()
    for n in range(1, len(lines)):
        c = lines[n].split(",")
        dt = int(c[0]) * 1e-9 - (t0_s + onset_s)
        if dt >= 0:
            g = [float(x) for x in c[1:4]]
            c[1:4] = [repr(v) for v in change(g, dt)]
            lines[n] = ",".join(c)
    open(out, "w").write("\n".join(lines) + "\n")
    return out


def measure(margins, work):
    calib = os.path.join(work, "robot.toml")
    calibrate(imus("talbot_ugv_run1"), calib)
    healthy, t0 = [], {}
    for run in RUNS:
        excl, t0[run] = fuse(imus(run), calib, margins, os.path.join(work, f"h-{run}.csv"))
        healthy += [(run, "healthy", e) for e in excl]

    def subset(skip):
        c = os.path.join(work, f"without{skip}.toml")
        calibrate(imus("talbot_ugv_run1", skip), c)
        found = []
        for run in RUNS:
            excl, _ = fuse(imus(run, skip), c, margins, os.path.join(work, f"s{skip}-{run}.csv"))
            found += [(run, f"without imu{skip + 1}", e) for e in excl]
        return found

    def step(case):
        run, onset, axis = case
        tag = os.path.join(work, f"step-{run}-{onset}-{axis}")

        def add(g, _dt):
            g[axis] += STEP
            return g
        files = imus(run)
        files[FAULTY] = inject(files[FAULTY], tag + ".in.csv", t0[run], onset, add)
        excl, _ = fuse(files, calib, margins, tag + ".csv")
        mine = [e for e in excl if e[0] == FAULTY]
        first = min(mine, key=lambda e: e[2]) if mine else None
        return case, first, [e for e in excl if e[0] != FAULTY]

    def drift(case):
        run, slope = case
        tag = os.path.join(work, f"drift-{run}-{slope}")
        onset = DRIFT_ONSET_S[run]

        def add(g, dt):
            g[0] += slope * dt
            return g
        files = imus(run)
        files[FAULTY] = inject(files[FAULTY], tag + ".in.csv", t0[run], onset, add)
        excl, _ = fuse(files, calib, margins, tag + ".csv")
        first = min((e[2] for e in excl if e[0] == FAULTY), default=None)
        return case, None if first is None else slope * (first - onset)

    cases = [(run, onset, axis) for table in (RUNS, HELD_OUT) for run, onsets in table.items()
             for onset in onsets for axis in range(3)]
    with cf.ThreadPoolExecutor(os.cpu_count() or 2) as pool:
        subsets = list(pool.map(subset, range(5)))
        steps = list(pool.map(step, cases))
        drifts = list(pool.map(drift, [(run, s) for run in RUNS for s in DRIFTS]))
    for s in subsets:
        healthy += s
    for (run, onset, axis), _, others in steps:
        healthy += [(run, f"step on axis {axis} at {onset} s", e) for e in others]
    return healthy, steps, drifts


def report_steps(steps, where):
    """The latency summary of the step cases `steps` and those over 0.3 s."""
    lat = sorted(f[2] - c[1] for c, f, _ in steps if f)
    missed = [c for c, f, _ in steps if not f]
    fast = sum(x <= 0.3 for x in lat)
    kinds = sum(1 for _, f, _ in steps if f and f[3] == "step")
    print(f"  steps of {STEP} rad/s{where}: {len(lat)} of {len(steps)} excluded, {fast} within 0.3 s, "
          f"median {lat[len(lat) // 2]:.3f} s, worst {lat[-1]:.3f} s, {kinds} classified step"
          + (f", never excluded: {missed}" if missed else ""))
    slow = sorted(((f[2] - c[1], c, f[3]) for c, f, _ in steps if f and f[2] - c[1] > 0.3),
                  reverse=True)
    for latency, (run, onset, axis), kind in slow:
        print(f"    {run} at {onset:g} s, imu3 axis {axis}: {latency:.3f} s ({kind})")


def main():
    sets = sys.argv[1:] or [""]
    for margins in sets:
        work = tempfile.mkdtemp(prefix="mimu-fault-margins-")
        try:
            healthy, steps, drifts = measure(margins, work)
        finally:
            shutil.rmtree(work)
        print(f"margins {margins or 'built-in'}:")
        print(f"  healthy IMUs excluded: {len(healthy)}")
        for run, where, (imu, axis, t_s, kind) in healthy[:10]:
            print(f"    {run} {where}: imu index {imu} {axis} at {t_s:.2f} s ({kind})")
        tuning = [s for s in steps if s[0][1] in RUNS[s[0][0]]]
        held_out = [s for s in steps if s[0][1] not in RUNS[s[0][0]]]
        report_steps(tuning, "")
        report_steps(held_out, " at held-out onsets")
        for (run, slope), offset in drifts:
            got = "never excluded" if offset is None else f"excluded at {offset:.4f} rad/s"
            print(f"  drift of {slope} rad/s per s on {run} from {DRIFT_ONSET_S[run]:g} s: {got}")


if __name__ == "__main__":
    main()
