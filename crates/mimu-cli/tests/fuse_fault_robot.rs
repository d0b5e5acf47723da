//! `mimu fuse --method mmse --fault-tolerant` on the real 5-IMU robot logs
//! (`tests/data/multi-imu-5-robot`), calibrated by `mimu calibrate` with the Kalibr chain's
//! rotations and noise densities (`--kalibr-noise`, the ARW the issue names):
//! - both healthy runs, `talbot_ugv_run1` (driving, strong vibration) and `csl_wlk_run1`
//!   (walking), log no exclusion;
//! - faults injected into imu3's file (modified copies in a temp dir) at a chosen onset
//!   (talbot 45 s, csl 20 s after the first fused stamp): a stuck output (the last reading
//!   repeated), a bias step of 0.05 rad/s on its z axis, a noise burst of 0.3 rad/s on every
//!   axis, a dead sensor that stops reporting (its file ends), and a dead sensor that reads 0;
//!   each is excluded within 0.3 s of the onset, no other IMU is excluded, and the
//!   fused error from the onset on against the fault-tolerant fusion of the healthy run is at
//!   most a quarter of plain MMSE's on the faulty log. A sensor whose file ends is masked by
//!   plain MMSE too (the grid goes on without it), so there the two errors are alike and the
//!   test asks that the fault-tolerant one is not larger (by 10 %) and that the output runs to
//!   the end of the log;
//! - the step, the hardest of them (0.05 rad/s against healthy disagreements of window means up
//!   to 0.03 rad/s in the driving run's vibration), on each axis at 42 onsets (talbot every 2.5 s
//!   from 2.5 to 67.5 s, csl every 2.5 s from 2.5 to 37.5 s; 126 cases): never a healthy IMU
//!   excluded; at the 60 onsets every 5 s, on which the built-in settings were chosen, each
//!   within 0.3 s; at the 66 held-out onsets between them, all within 0.4 s and at least 95 %
//!   within 0.3 s; 90 % classified `step` (measured: all 60 within 0.3 s, the worst after
//!   0.291 s; 65 of 66 held-out, the worst after 0.321 s; see the test's output);
//! - a slow drift (0.01 rad/s per second) is excluded before it reaches 0.02 rad/s, on both
//!   runs (the learnt own disagreement must not follow it);
//! - every 4-IMU subset of both healthy runs (10 more arrays) logs no exclusion either.
//!
//! Run with `--nocapture` to see the measured latencies, errors and ratios.
mod common;
use common::{
    calibrate_robot_imus, calibrate_robot_with, imu_args, mimu, ok, robot_data, robot_imus, stderr,
    tmp,
};

use std::path::{Path, PathBuf};

const FAULTY: usize = 2; // imu3
const STEP_AXIS: usize = 2; // z
const RUNS: [&str; 2] = ["talbot_ugv_run1", "csl_wlk_run1"];

/// An exclusion from the event file: imu, axis, t_s, kind.
type Exclusion = (usize, String, f64, String);

/// Runs `mimu fuse` on `imus`; returns the rows (t, gx, gy, gz) and, with `ft`, the exclusions
/// from the event file.
fn fuse(imus: &[String], calib: &Path, ft: bool, out: &Path) -> (Vec<[f64; 4]>, Vec<Exclusion>) {
    let events = out.with_extension("events.csv");
    let mut a = fuse_args(imus, calib, out);
    if ft {
        a.extend(["--fault-tolerant", "--events", events.to_str().unwrap()].map(String::from));
    }
    let o = mimu(&a.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = std::fs::read_to_string(out)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    let mut excl = Vec::new();
    if ft {
        for l in std::fs::read_to_string(&events).unwrap().lines().skip(2) {
            let c: Vec<&str> = l.split(',').collect();
            if c[4] == "excluded" {
                excl.push((
                    c[2].parse().unwrap(),
                    c[3].to_string(),
                    c[1].parse().unwrap(),
                    c[5].to_string(),
                ));
            }
        }
    }
    (rows, excl)
}

/// `mimu fuse` of `imus` with plain MMSE into `out`.
fn fuse_args(imus: &[String], calib: &Path, out: &Path) -> Vec<String> {
    let mut a: Vec<String> = vec!["fuse".into()];
    a.extend(imu_args(imus));
    let (calib, out) = (calib.to_str().unwrap(), out.to_str().unwrap());
    a.extend(["--calib", calib, "--method", "mmse", "-o", out].map(String::from));
    a
}

/// What is done to the faulty IMU's rows from the onset on.
#[derive(Clone, Copy, Debug)]
enum Fault {
    Stuck,
    /// 0.05 rad/s on this axis of the IMU's own frame.
    Step(usize),
    Burst,
    /// The file ends at the onset.
    Stops,
    /// Every gyro reading is 0.
    ReadsZero,
    /// A drift on this axis of the IMU's own frame growing by this many rad/s per second.
    Drift(usize, f64),
}

/// imu3's file with `fault` applied from `onset_s` after `t0_s` (the first fused stamp).
fn inject(src: &str, dir: &Path, fault: Fault, t0_s: f64, onset_s: f64) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let mut noise = normals(11);
    let mut out = String::new();
    let mut held: Option<[f64; 3]> = None;
    for (n, line) in text.lines().enumerate() {
        let mut c: Vec<String> = line.split(',').map(String::from).collect();
        let t_s = if n > 0 {
            c[0].parse::<i64>().unwrap() as f64 * 1e-9
        } else {
            f64::NEG_INFINITY // the header
        };
        if t_s >= t0_s + onset_s {
            let g = [1, 2, 3].map(|i| c[i].parse::<f64>().unwrap());
            let y = match fault {
                Fault::Stops => break,
                Fault::Stuck => held.unwrap_or(g),
                Fault::Step(axis) => {
                    let mut y = g;
                    y[axis] += 0.05;
                    y
                }
                Fault::Burst => g.map(|v| v + 0.3 * noise()),
                Fault::ReadsZero => [0.0; 3],
                Fault::Drift(axis, slope) => {
                    let mut y = g;
                    y[axis] += slope * (t_s - t0_s - onset_s);
                    y
                }
            };
            held = Some(y);
            for i in 0..3 {
                c[i + 1] = format!("{}", y[i]);
            }
        }
        out.push_str(&c.join(","));
        out.push('\n');
    }
    let name: String = format!("{fault:?}")
        .chars()
        .filter(char::is_ascii_alphanumeric)
        .collect();
    let path = dir.join(format!("imu3_{name}.csv"));
    std::fs::write(&path, out).unwrap();
    path
}

/// The run's IMU files with imu3's replaced by a copy with `fault` from `onset_s` on.
fn with_fault(imus: &[String], dir: &Path, fault: Fault, t0_s: f64, onset_s: f64) -> Vec<String> {
    let mut faulty = imus.to_vec();
    faulty[FAULTY] = inject(&imus[FAULTY], dir, fault, t0_s, onset_s)
        .display()
        .to_string();
    faulty
}

/// Fails naming `what` if any IMU but the faulty one was excluded.
fn assert_only_faulty(excl: &[Exclusion], what: &str) {
    assert!(
        excl.iter().all(|e| e.0 == FAULTY),
        "{what}: a healthy IMU excluded: {excl:?}"
    );
}

/// RMS over the three axes of `a - b` from `from_s` on (same stamps, row for row).
fn rms_from(a: &[[f64; 4]], b: &[[f64; 4]], from_s: f64) -> f64 {
    assert_eq!(a.len(), b.len(), "the outputs have different lengths");
    let (mut se, mut n) = (0.0, 0usize);
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x[0] - y[0]).abs() < 1e-6,
            "stamps differ: {} {}",
            x[0],
            y[0]
        );
        if x[0] >= from_s {
            se += (1..4).map(|i| (x[i] - y[i]).powi(2)).sum::<f64>();
            n += 3;
        }
    }
    (se / n as f64).sqrt()
}

/// A small LCG normal stream (Box-Muller), seeded.
fn normals(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        let mut u = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// The robot data, a fresh temp dir `name` and a calibration in it (the first 2 s of the
/// driving run, with the Kalibr chain's rotations and noise densities).
fn calibrated(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let data = robot_data();
    let dir = tmp(name);
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot_with(&data, &calib, &["--kalibr-noise"]));
    (data, dir, calib)
}

/// The healthy run logs no exclusion; each injected fault is excluded within 0.3 s, alone,
/// and the fault-tolerant output stays near the healthy fusion.
fn run(run: &str, onset_s: f64) {
    let (data, dir, calib) = calibrated(run);
    let imus = robot_imus(&data, run);
    let (healthy, excl) = fuse(&imus, &calib, true, &dir.join("healthy-ft.csv"));
    println!("{run}: healthy run, {} exclusions", excl.len());
    assert!(excl.is_empty(), "{run}, healthy: {excl:?}");
    let t0 = healthy[0][0];
    let onset = t0 + onset_s;
    for fault in [
        Fault::Stuck,
        Fault::Step(STEP_AXIS),
        Fault::Burst,
        Fault::Stops,
        Fault::ReadsZero,
    ] {
        let faulty = with_fault(&imus, &dir, fault, t0, onset_s);
        let (ft, excl) = fuse(
            &faulty,
            &calib,
            true,
            &dir.join(format!("{fault:?}-ft.csv")),
        );
        let (plain, _) = fuse(
            &faulty,
            &calib,
            false,
            &dir.join(format!("{fault:?}-plain.csv")),
        );
        let (e_ft, e_plain) = (
            rms_from(&ft, &healthy, onset),
            rms_from(&plain, &healthy, onset),
        );
        let first = excl
            .iter()
            .filter(|e| e.0 == FAULTY)
            .map(|e| e.2)
            .fold(f64::INFINITY, f64::min);
        let kinds: Vec<String> = excl.iter().map(|e| format!("{} {}", e.1, e.3)).collect();
        println!(
            "{run} {fault:?} at {onset_s} s: imu3 excluded after {:.3} s ({}); fused error vs the healthy run {e_ft:.5} rad/s, plain MMSE {e_plain:.5} rad/s, ratio {:.3}",
            first - onset_s,
            kinds.join(", "),
            e_ft / e_plain
        );
        assert_only_faulty(&excl, &format!("{run} {fault:?}"));
        assert!(
            first >= onset_s - 1e-6 && first - onset_s <= 0.3,
            "{run} {fault:?}: first exclusion at {first} s, onset {onset_s} s"
        );
        match fault {
            Fault::Stops => assert!(
                e_ft <= 1.1 * e_plain,
                "{run} {fault:?}: {e_ft} vs {e_plain}"
            ),
            _ => assert!(
                e_ft <= 0.25 * e_plain,
                "{run} {fault:?}: {e_ft} vs plain {e_plain}"
            ),
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn talbot_ugv_run1_healthy_and_with_injected_faults() {
    run(RUNS[0], 45.0);
}

#[test]
fn csl_wlk_run1_healthy_and_with_injected_faults() {
    run(RUNS[1], 20.0);
}

/// The 0.05 rad/s step on each axis of imu3 at onsets every 2.5 s over both runs (126 cases):
/// no healthy IMU excluded in any. At the onsets every 5 s (60 cases, those `bench/fault/run.sh`
/// chose the built-in settings on) each is excluded within 0.3 s; at the 66 held-out onsets
/// between them, at least 95 % within 0.3 s and all within 0.4 s; at least 90 % of all are
/// classified `step`.
#[test]
fn step_at_many_onsets() {
    let (data, dir, calib) = calibrated("step-onsets");
    let (mut tuning, mut held_out, mut steps) = (Vec::new(), Vec::new(), 0usize);
    for (run, last_s) in [(RUNS[0], 67.5), (RUNS[1], 37.5)] {
        let imus = robot_imus(&data, run);
        let (healthy, _) = fuse(&imus, &calib, true, &dir.join("healthy.csv"));
        let t0 = healthy[0][0];
        let onsets = (1..)
            .map(|k| 2.5 * f64::from(k))
            .take_while(|&o| o <= last_s);
        for onset_s in onsets {
            for axis in 0..3 {
                let faulty = with_fault(&imus, &dir, Fault::Step(axis), t0, onset_s);
                let (_, excl) = fuse(&faulty, &calib, true, &dir.join("step.csv"));
                assert_only_faulty(&excl, &format!("{run} step on axis {axis} at {onset_s} s"));
                let first = excl
                    .iter()
                    .min_by(|a, b| a.2.total_cmp(&b.2))
                    .unwrap_or_else(|| panic!("{run} axis {axis} at {onset_s} s: not excluded"));
                let latency = first.2 - onset_s;
                println!(
                    "{run} step on imu3 axis {axis} at {onset_s} s: excluded after {latency:.3} s ({} {})",
                    first.1, first.3
                );
                steps += usize::from(first.3 == "step");
                let (bound, set) = match onset_s % 5.0 == 0.0 {
                    true => (0.3, &mut tuning),
                    false => (0.4, &mut held_out),
                };
                assert!(
                    (-1e-6..=bound).contains(&latency),
                    "{run} axis {axis} at {onset_s} s: excluded after {latency} s"
                );
                set.push(latency);
            }
        }
    }
    let worst = |l: &[f64]| l.iter().copied().fold(0.0, f64::max);
    let fast = held_out.iter().filter(|&&l| l <= 0.3).count();
    println!(
        "tuning onsets: {} steps, all within 0.3 s, the worst after {:.3} s; held-out onsets: {fast} of {} within 0.3 s, the worst after {:.3} s; {steps} classified step",
        tuning.len(),
        worst(&tuning),
        held_out.len(),
        worst(&held_out)
    );
    assert_eq!((tuning.len(), held_out.len()), (60, 66));
    assert!(
        fast * 100 >= 95 * held_out.len(),
        "{fast} of {}",
        held_out.len()
    );
    assert!(steps * 100 >= 90 * 126, "{steps} of 126 classified step");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A slow drift, 0.01 rad/s per second on imu3's x axis (talbot from 20 s, csl from 10 s), is
/// excluded before it reaches 0.02 rad/s, and no healthy IMU is: the sensor's learnt own
/// disagreement must not follow a fault that builds up below the threshold.
#[test]
fn slow_drift_is_not_learnt() {
    const SLOPE: f64 = 0.01;
    let (data, dir, calib) = calibrated("drift");
    for (run, onset_s) in [(RUNS[0], 20.0), (RUNS[1], 10.0)] {
        let imus = robot_imus(&data, run);
        let (healthy, _) = fuse(&imus, &calib, true, &dir.join("healthy.csv"));
        let faulty = with_fault(&imus, &dir, Fault::Drift(0, SLOPE), healthy[0][0], onset_s);
        let (_, excl) = fuse(&faulty, &calib, true, &dir.join("drift.csv"));
        assert_only_faulty(&excl, &format!("{run} drift"));
        let first = excl.iter().map(|e| e.2).fold(f64::INFINITY, f64::min);
        let offset = SLOPE * (first - onset_s);
        println!(
            "{run} drift of {SLOPE} rad/s per s from {onset_s} s: imu3 excluded after {:.2} s, at {offset:.4} rad/s",
            first - onset_s
        );
        assert!(
            first >= onset_s && offset <= 0.02,
            "{run} drift: excluded at {first} s ({offset} rad/s)"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every 4-IMU subset of both healthy runs, calibrated alike, logs no exclusion.
#[test]
fn healthy_four_imu_subsets() {
    let data = robot_data();
    let dir = tmp("subsets");
    // the run's IMU files without the one at `skip`
    let without = |run: &str, skip: usize| -> Vec<String> {
        robot_imus(&data, run)
            .into_iter()
            .enumerate()
            .filter(|&(i, _)| i != skip)
            .map(|(_, f)| f)
            .collect()
    };
    for skip in 0..5 {
        let calib = dir.join(format!("without{skip}.toml"));
        let four = without(RUNS[0], skip);
        ok(&calibrate_robot_imus(
            &data,
            &four,
            &calib,
            &["--kalibr-noise"],
        ));
        for run in RUNS {
            let imus = without(run, skip);
            let (_, excl) = fuse(&imus, &calib, true, &dir.join("fused.csv"));
            println!("{run} without imu{}: {} exclusions", skip + 1, excl.len());
            assert!(excl.is_empty(), "{run} without imu{}: {excl:?}", skip + 1);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--fault-trace` shows the detector's statistics: one row per frame and IMU axis, every
/// included IMU's statistics at or below their thresholds until the first exclusion (an alarm
/// always excludes someone), and the step's IMU above one at the sample of its exclusion,
/// where it leaves the fusion.
#[test]
fn the_trace_shows_why_an_imu_is_excluded() {
    let (data, dir, calib) = calibrated("trace");
    let imus = robot_imus(&data, RUNS[0]);
    let (healthy, _) = fuse(&imus, &calib, true, &dir.join("healthy.csv"));
    let faulty = with_fault(&imus, &dir, Fault::Step(STEP_AXIS), healthy[0][0], 45.0);
    let (out, events, trace) = (
        dir.join("step.csv"),
        dir.join("step.events.csv"),
        dir.join("step.trace.csv"),
    );
    let mut a = fuse_args(&faulty, &calib, &out);
    let (events_arg, trace_arg) = (events.to_str().unwrap(), trace.to_str().unwrap());
    a.extend(
        [
            "--fault-tolerant",
            "--events",
            events_arg,
            "--fault-trace",
            trace_arg,
        ]
        .map(String::from),
    );
    ok(&mimu(&a.iter().map(String::as_str).collect::<Vec<_>>()));
    // the first exclusion: sample, imu, axis
    let first = std::fs::read_to_string(&events).unwrap();
    let first: Vec<&str> = first.lines().nth(2).expect("no event").split(',').collect();
    let (sample, imu, axis): (u64, usize, &str) = (
        first[0].parse().unwrap(),
        first[2].parse().unwrap(),
        first[3],
    );
    assert_eq!(imu, FAULTY, "{first:?}");
    let text = std::fs::read_to_string(&trace).unwrap();
    let mut lines = text.lines();
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("# mimu fuse --fault-tolerant trace")
    );
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 22, "{header:?}");
    let col = |name: &str| header.iter().position(|&h| h == name).unwrap();
    let ratios: Vec<usize> = ["variance_ratio", "ratio_w", "ratio_w2", "ratio_w4"]
        .map(col)
        .to_vec();
    let (mut rows, mut at_exclusion) = (0u64, None);
    for (k, line) in lines.enumerate() {
        let c: Vec<&str> = line.split(',').collect();
        assert_eq!(c.len(), 22, "row {k}: {line}");
        let s: u64 = c[0].parse().unwrap();
        assert_eq!(
            s,
            k as u64 / 15,
            "row {k}: frames of 5 IMUs x 3 axes in order"
        );
        let worst = ratios
            .iter()
            .map(|&i| c[i].parse::<f64>().unwrap())
            .fold(0.0, f64::max);
        let included = c[col("included")] == "1";
        if (64..sample).contains(&s) && included {
            assert!(worst <= 1.0 + 1e-9, "before the exclusion, row {k}: {line}");
        }
        if s == sample && c[2] == imu.to_string() && c[3] == axis {
            at_exclusion = Some((included, worst));
        }
        rows += 1;
    }
    assert_eq!(rows, 15 * out_rows(&out), "one row per frame and IMU axis");
    let (included, worst) = at_exclusion.expect("the exclusion's row");
    println!(
        "trace: {rows} rows; imu3 {axis} at sample {sample}: statistic {worst:.2} x threshold"
    );
    assert!(
        !included && worst > 1.0,
        "at the exclusion: {included} {worst}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The data rows of a fused CSV (every frame gives one with plain MMSE on these logs).
fn out_rows(path: &Path) -> u64 {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .count() as u64
}
