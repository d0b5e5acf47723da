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
use common::sine::{by_sample, fused, sine_and_calibration, truth_mse};
use common::{fuse, fuse_imus, ok, robot_data, robot_imus, stderr, tmp};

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

#[test]
fn the_note_follows_the_shift_and_names_a_horizon_near_the_truths_best() {
    let dir = tmp("shift-note");
    let (sine, calib, truth_path) = sine_and_calibration(&dir);
    let truth = by_sample(&truth_path);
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
    let imus = robot_imus(&data, "talbot_ugv_run1");
    let out = dir.join("f.csv");
    let run = |extra: &[&str]| {
        let o = fuse_imus(&imus, &calib, &out, extra);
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
