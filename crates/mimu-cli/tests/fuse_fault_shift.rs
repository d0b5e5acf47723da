//! `mimu fuse --shift p` (p < 0, smoothing) with and without `--fault-tolerant`: the row of
//! frame n is layer 2's estimate `x_{n+p}`, so it is stamped `t_n + p / fs` in both paths, and
//! the accelerometer columns beside it are those of frame n + p. The fault events and the
//! `--fault-trace` rows describe layer 1, which runs before the filter: they keep frame n's
//! own sample and time, whatever p.
//!
//! The simulated logs have no sensor low-pass filter (`--dlpf off`), so the truth is the rate
//! the filter sees. On the 0.5 Hz, 45 deg/s sine, N = 31, p = -15 (the centred window) a row
//! stamped at its frame's own time is 15 samples (75 ms) off the truth: MSE about 55 (deg/s)^2
//! against 0.1 when stamped at the time it estimates.
//!
//! `cargo test -p mimu-cli --release --test fuse_fault_shift -- --nocapture` prints the figures.
mod common;
use common::sine::{RATE_HZ, by_sample, fused, rows, sine_and_calibration, stamp_ns, truth_mse};
use common::{calibrate_robot, fuse_imus, ok, robot_data, robot_imus, tmp};

use std::path::Path;

/// The centred smoother of the brief: N = 31, p = -15.
const SMOOTHER: [&str; 4] = ["--horizon", "31", "--shift", "-15"];

#[test]
fn a_shifted_output_is_stamped_at_the_time_it_estimates_with_and_without_fault_tolerance() {
    let dir = tmp("sine");
    let (sine, calib, truth_path) = sine_and_calibration(&dir);
    let truth = by_sample(&truth_path);
    let log_first = stamp_ns(&rows(&sine)[0].0);
    let (plain, ft) = (dir.join("plain.csv"), dir.join("ft.csv"));
    fused(&sine, &calib, &plain, &SMOOTHER);
    fused(
        &sine,
        &calib,
        &ft,
        &[&SMOOTHER[..], &["--fault-tolerant"]].concat(),
    );
    let (mse_plain, mse_ft) = (truth_mse(&plain, &truth), truth_mse(&ft, &truth));
    eprintln!(
        "FIGURES N = 31, p = -15: MSE against the truth {mse_plain:.4} (deg/s)^2 without \
         --fault-tolerant, {mse_ft:.4} with"
    );
    assert!(
        (mse_ft - mse_plain).abs() <= 0.1 * mse_plain,
        "MSE against the truth: {mse_ft} with --fault-tolerant, {mse_plain} without"
    );
    let (rp, rf) = (rows(&plain), rows(&ft));
    for (what, r) in [("plain", &rp), ("fault-tolerant", &rf)] {
        let first = stamp_ns(&r[0].0);
        assert!(
            first >= log_first,
            "{what}: first row at {first} ns before the log's first stamp {log_first} ns"
        );
    }
    // the same rows, stamp for stamp (no frame of this healthy log is left out)
    let stamps = |r: &[(String, Vec<f64>)]| r.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(stamps(&rf), stamps(&rp));
}

/// The sine log with `delta` deg/s added to `imu2.gx` from `onset_s` on, written to `out`.
fn with_step(log: &Path, out: &Path, onset_s: f64, delta: f64) {
    let text = std::fs::read_to_string(log).unwrap();
    let mut s = String::new();
    let mut column = None;
    for l in text.lines() {
        if l.starts_with('#') {
            s += l;
        } else if l.starts_with('t') {
            column = l.split(',').position(|c| c == "imu2.gx");
            s += l;
        } else {
            let mut c: Vec<String> = l.split(',').map(String::from).collect();
            if c[0].parse::<f64>().unwrap() >= onset_s {
                let k = column.expect("an imu2.gx column");
                c[k] = format!("{:.6}", c[k].parse::<f64>().unwrap() + delta);
            }
            s += &c.join(",");
        }
        s.push('\n');
    }
    std::fs::write(out, s).unwrap();
}

#[test]
fn fault_events_and_the_trace_keep_the_frame_s_own_time_whatever_the_shift() {
    let dir = tmp("step");
    let (sine, calib, _) = sine_and_calibration(&dir);
    let stepped = dir.join("step.csv");
    let onset_s = 30.0;
    with_step(&sine, &stepped, onset_s, 3.0);
    let frames = rows(&stepped).len() as u64;
    let run = |p: &str| {
        let (out, events, trace) = (
            dir.join(format!("ft{p}.csv")),
            dir.join(format!("events{p}.csv")),
            dir.join(format!("trace{p}.csv")),
        );
        let args = [
            "--horizon",
            "31",
            "--shift",
            p,
            "--fault-tolerant",
            "--events",
            events.to_str().unwrap(),
            "--fault-trace",
            trace.to_str().unwrap(),
        ];
        fused(&stepped, &calib, &out, &args);
        (
            std::fs::read_to_string(events).unwrap(),
            std::fs::read_to_string(trace).unwrap(),
        )
    };
    let (events_0, trace_0) = run("0");
    let (events_s, trace_s) = run("-15");
    // layer 1 does not see the filter: the same events and trace for p = 0 and p = -15
    assert_eq!(events_s, events_0);
    assert!(trace_s == trace_0, "the trace depends on the shift");
    // the step is excluded at its onset sample, stamped at that frame's time
    let onset = (onset_s * RATE_HZ).round() as u64;
    let exclusion: Vec<&str> = events_s
        .lines()
        .find(|l| l.contains(",2,x,excluded,"))
        .unwrap_or_else(|| panic!("no exclusion of imu 2 x: {events_s}"))
        .split(',')
        .collect();
    let (sample, t_s): (u64, f64) = (exclusion[0].parse().unwrap(), exclusion[1].parse().unwrap());
    assert!(
        (onset..onset + 64).contains(&sample),
        "excluded at sample {sample}, step from {onset}"
    );
    assert!(
        (t_s - sample as f64 / RATE_HZ).abs() < 1e-9,
        "{exclusion:?}"
    );
    // one trace row per frame and IMU axis, frame k at k / fs
    let mut samples = Vec::new();
    for l in trace_s
        .lines()
        .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
    {
        let c: Vec<&str> = l.splitn(3, ',').collect();
        let (k, t): (u64, f64) = (c[0].parse().unwrap(), c[1].parse().unwrap());
        assert!((t - k as f64 / RATE_HZ).abs() < 1e-6, "{l}");
        samples.push(k);
    }
    assert_eq!(samples.len() as u64, frames * 4 * 3);
    assert_eq!(
        (samples[0], *samples.last().unwrap()),
        (0, frames - 1),
        "the trace's first and last frames"
    );
}

/// `mimu fuse` of the five IMUs of robot run `run` with `args` into `out`, checked.
fn fuse_robot(imus: &[String], calib: &Path, out: &Path, args: &[&str]) {
    ok(&fuse_imus(imus, calib, out, args));
}

/// The index of the frame whose stamp is within 1 us of `t_ns` (a shifted stamp is
/// `t_n + round(p / fs)`, which can differ by a ns from `t_{n+p}` on a measured grid).
fn frame_at(frames: &[i64], t_ns: i64) -> Option<usize> {
    let k = frames.partition_point(|&t| t < t_ns - 1_000);
    (k < frames.len() && (frames[k] - t_ns).abs() <= 1_000).then_some(k)
}

#[test]
fn the_accelerometers_are_beside_the_rate_of_their_frame_on_a_robot_run() {
    let dir = tmp("robot");
    let data = robot_data();
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&data, &calib));
    let imus = robot_imus(&data, "talbot_ugv_run1");
    // the layer-1 fusion, one row per frame at its own stamp: the reference
    let reference = dir.join("mmse.csv");
    fuse_robot(&imus, &calib, &reference, &["--method", "mmse"]);
    let reference = rows(&reference);
    let frames: Vec<i64> = reference.iter().map(|r| stamp_ns(&r.0)).collect();
    let mut mse = Vec::new();
    for ft in [false, true] {
        let out = dir.join(format!("smooth-{ft}.csv"));
        let flag: &[&str] = if ft { &["--fault-tolerant"] } else { &[] };
        fuse_robot(&imus, &calib, &out, &[&SMOOTHER[..], flag].concat());
        let out = rows(&out);
        assert!(stamp_ns(&out[0].0) >= frames[0], "ft {ft}: {}", out[0].0);
        let (mut sum, mut n) = (0.0, 0usize);
        for (t, v) in &out {
            let k = frame_at(&frames, stamp_ns(t))
                .unwrap_or_else(|| panic!("ft {ft}: row at {t} is at no frame's stamp"));
            let r = &reference[k].1;
            // the accelerometers do not depend on the rate's filter: those of frame n + p
            assert_eq!(
                v[3..6],
                r[3..6],
                "ft {ft}: accelerometers of the row at {t}"
            );
            sum += (0..3).map(|a| (v[a] - r[a]).powi(2)).sum::<f64>();
            n += 1;
        }
        mse.push(sum / n as f64);
    }
    eprintln!(
        "FIGURES talbot_ugv_run1, N = 31, p = -15: MSE of the smoothed rate against the layer-1 \
         rate at the same stamp {:.4e} (rad/s)^2 without --fault-tolerant, {:.4e} with",
        mse[0], mse[1]
    );
    assert!(
        (mse[1] - mse[0]).abs() <= 0.1 * mse[0],
        "against layer 1 at the same stamp: {} with --fault-tolerant, {} without",
        mse[1],
        mse[0]
    );
}
