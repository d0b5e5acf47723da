//! `mimu fuse`'s horizon check and `--horizon auto` for the filter the user asked for: the lag
//! error and the noise of the UFIR with the given shift p (`mimu::horizon_check`), over the
//! horizons that filter accepts (N > |p| when smoothing), in the log's gyro unit.
//!
//! The simulated logs here have no sensor low-pass filter (`--dlpf off`): the residual rule
//! estimates the error against the log's own noise-free rate, and the paper preset's 42 Hz DLPF
//! delays that by about one sample (5.4 ms) from the simulator's truth, which no rule on the log
//! alone can see (with it, at p = -15 the truth's best N is 29 where the rule, lag-free on the
//! log, picks 31).
//!
//! `cargo test -p mimu-cli --release --test fuse_horizon -- --nocapture` prints the figures.
mod common;
use common::{calibrate, fuse, imu_args, ok, robot_data, robot_imus, simulate_paper, stderr, tmp};

use std::collections::HashMap;
use std::path::{Path, PathBuf};

const RATE_HZ: f64 = 200.0;

/// A 0.5 Hz, 45 deg/s sine of the paper's array (60 s, with its truth) and a calibration from
/// 120 s at rest, both without the DLPF.
fn sine_and_calibration(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    let common = ["--rate", "200", "--dlpf", "off"];
    let rest = simulate_paper(
        dir,
        "rest.csv",
        &[
            &["--profile", "static", "--duration", "120", "--seed", "2"][..],
            &common[..],
        ]
        .concat(),
    );
    let calib = dir.join("cal.toml");
    ok(&calibrate(&rest, &calib, &[]));
    let sine = simulate_paper(
        dir,
        "sine.csv",
        &[
            &[
                "--profile",
                "sine:0.5:45",
                "--duration",
                "60",
                "--seed",
                "1",
            ][..],
            &common[..],
        ]
        .concat(),
    );
    let truth = dir.join("sine.truth.csv");
    assert!(truth.is_file());
    (sine, calib, truth)
}

/// The rows `t,gx,gy,gz` of a CSV by sample index `round(t fs)`.
fn rates(path: &Path) -> HashMap<i64, [f64; 3]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            ((v[0] * RATE_HZ).round() as i64, [v[1], v[2], v[3]])
        })
        .collect()
}

/// The MSE of a fused output against the truth, summed over x/y/z \[(deg/s)^2\], away from the
/// first and last second (start-up, the smoother's end).
fn truth_mse(out: &Path, truth: &HashMap<i64, [f64; 3]>) -> f64 {
    let last = *truth.keys().max().unwrap();
    let (mut sum, mut count) = (0.0, 0usize);
    for (k, r) in rates(out) {
        if k < RATE_HZ as i64 || k > last - RATE_HZ as i64 {
            continue;
        }
        let t = truth[&k];
        sum += (0..3).map(|a| (r[a] - t[a]).powi(2)).sum::<f64>();
        count += 1;
    }
    sum / count as f64
}

/// The number after `key` in `text`, up to a space, `)` or `;`.
fn after(text: &str, key: &str) -> f64 {
    let rest = text
        .split(key)
        .nth(1)
        .unwrap_or_else(|| panic!("`{key}` not in: {text}"));
    let end = rest.find([' ', ')', ';']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("`{key}`: {text}"))
}

/// `mimu fuse` of `log` with `args`, checked: its standard error.
fn fused(log: &Path, calib: &Path, out: &Path, args: &[&str]) -> String {
    let o = fuse(log, calib, &[args, &["-o", out.to_str().unwrap()]].concat());
    ok(&o);
    stderr(&o)
}

#[test]
fn the_note_follows_the_shift_and_names_a_horizon_near_the_truths_best() {
    let dir = tmp("shift-note");
    let (sine, calib, truth_path) = sine_and_calibration(&dir);
    let truth = rates(&truth_path);
    let out = dir.join("f.csv");
    let mut notes = Vec::new();
    // p, and the horizons to search the truth's best over (every N the filter accepts up to
    // well past the centred window 1 - 2p, where the lag of the moving average grows again)
    for (p, range) in [(0, 2..=12), (-15, 16..=46), (-29, 30..=70), (5, 2..=12)] {
        let shift = p.to_string();
        let e = fused(&sine, &calib, &out, &["--shift", &shift]);
        let note = e
            .lines()
            .find(|l| l.starts_with("note: at N = 30"))
            .unwrap_or_else(|| panic!("p = {p}: no note: {e}"))
            .to_string();
        let mse_30 = after(&note, "estimated output MSE ");
        let picked = after(&note, "residual rule picks N = ") as usize;
        let picked_mse = after(&note, &format!("for p = {p} (MSE "));
        assert!(note.contains(&format!("at N = 30, p = {p} ")), "{note}");
        assert!(note.contains("(deg/s)^2"), "{note}");
        // the check's MSE at N = 30 is that of the filter with this shift
        let true_30 = truth_mse(&out, &truth);
        assert!(
            (mse_30 / true_30 - 1.0).abs() < 0.25,
            "p = {p}: estimated {mse_30} vs true {true_30} at N = 30"
        );
        // the pick is a horizon the filter accepts for p, and near the truth's best
        assert!(range.contains(&picked), "p = {p}: N = {picked}");
        let scan: Vec<(usize, f64)> = range
            .clone()
            .map(|n| {
                let o = dir.join(format!("n{n}.csv"));
                fused(
                    &sine,
                    &calib,
                    &o,
                    &["--shift", &shift, "--horizon", &n.to_string()],
                );
                (n, truth_mse(&o, &truth))
            })
            .collect();
        let (best_n, best) = scan
            .iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        let at_pick = scan.iter().find(|(n, _)| *n == picked).unwrap().1;
        eprintln!(
            "FIGURES p = {p}: N = 30 estimated {mse_30:.4e} true {true_30:.4e}; rule N = {picked} \
             estimated {picked_mse:.4e} true {at_pick:.4e}; truth's best N = {best_n} ({best:.4e})"
        );
        assert!(
            at_pick <= 1.2 * best,
            "p = {p}: N = {picked} has {at_pick}, N = {best_n} {best}"
        );
        assert!(
            (picked_mse / at_pick - 1.0).abs() < 0.25,
            "p = {p}: estimated {picked_mse} vs true {at_pick}"
        );
        notes.push((note, (mse_30.to_bits(), picked, picked_mse.to_bits())));
    }
    // what the note says differs with the shift: no two the same (the MSE at N = 30 may
    // repeat: for K = 1, p = 0 lags the sine by (N-1)/2 = 14.5 samples and p = -29 leads it by
    // as much, but the horizon each shift needs does not)
    for i in 0..notes.len() {
        for j in i + 1..notes.len() {
            assert_ne!(notes[i].1, notes[j].1, "{}\n{}", notes[i].0, notes[j].0);
        }
    }
}

#[test]
fn horizon_auto_searches_only_the_horizons_the_shift_allows() {
    let dir = tmp("shift-auto");
    let (sine, calib, _) = sine_and_calibration(&dir);
    let out = dir.join("f.csv");
    for p in [-15, -29, 0, 5] {
        let shift = p.to_string();
        let note = fused(&sine, &calib, &out, &["--shift", &shift]);
        let picked = after(&note, "residual rule picks N = ") as usize;
        let e = fused(
            &sine,
            &calib,
            &out,
            &["--horizon", "auto", "--shift", &shift],
        );
        let n = after(&e, "--horizon auto: N = ") as usize;
        assert_eq!(n, picked, "p = {p}: {e}");
        assert!(n > 1 && i64::from(p) >= -(n as i64 - 1), "p = {p}: N = {n}");
        assert!(
            e.contains(&format!("at p = {p} over {} <= N", 1 + (-p).max(1))),
            "{e}"
        );
        assert!(e.contains(&format!("N = {n} samples, p = {p})")), "{e}");
    }
    // a horizon the shift cannot have is the options' fault, not the calibration's
    let o = fuse(
        &sine,
        &calib,
        &[
            "--horizon",
            "10",
            "--shift",
            "-15",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("--horizon 10 --shift -15: shift p = -15 reaches before the horizon N = 10"),
        "{e}"
    );
    assert!(!e.contains("cal.toml"), "{e}");
}

#[test]
fn the_note_is_in_the_unit_of_a_rad_per_s_log() {
    // the real 5-IMU robot, driving: rad/s, about 104 Hz, a Kalibr chain's rotations
    let data = robot_data();
    let dir = tmp("rad-unit");
    let calib = dir.join("talbot.toml");
    ok(&common::calibrate_robot(&data, &calib));
    let imus = imu_args(&robot_imus(&data, "talbot_ugv_run1"));
    let out = dir.join("f.csv");
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = vec!["fuse"];
        a.extend(imus.iter().map(String::as_str));
        a.extend([
            "--calib",
            calib.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        a.extend(extra);
        let o = common::mimu(&a);
        ok(&o);
        stderr(&o)
    };
    let e = run(&[]);
    let note = e
        .lines()
        .find(|l| l.starts_with("note: at N = 30"))
        .unwrap_or_else(|| panic!("no note: {e}"));
    assert!(
        note.contains("(rad/s)^2") && !note.contains("deg/s"),
        "{note}"
    );
    // the fused white noise sum_a fs / sum_i N_i,a^-2 from the calibration, in (rad/s)^2
    let c = mimu_io::Calibration::read(&calib).unwrap();
    assert_eq!(c.gyro_unit, mimu_io::GyroUnit::RadPerS);
    let want: f64 = (0..3)
        .map(|a| {
            let inv: f64 = c
                .imu
                .iter()
                .map(|i| mimu::methods::body_axis(&i.rotation_or_identity(), i.arw, a).powi(-2))
                .sum();
            c.rate_hz / inv
        })
        .sum();
    let got = after(note, "fused white noise ");
    eprintln!(
        "FIGURES robot: fused white noise {got:.4e} (rad/s)^2, from the calibration {want:.4e}"
    );
    assert!((got / want - 1.0).abs() < 0.02, "{got} vs {want}: {note}");
    let e = run(&["--horizon", "auto"]);
    assert!(
        e.contains("(rad/s)^2 over x/y/z") && !e.contains("(deg/s)"),
        "{e}"
    );
}
