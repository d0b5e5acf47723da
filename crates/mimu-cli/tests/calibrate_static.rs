//! `mimu calibrate` uses only the stretches at rest of a log: a moving log (a 0.5 Hz sine) is
//! refused, a log with motion between rests is calibrated from the rests, a window past the end
//! is an error; `mimu compare` without a truth scores the Allan columns only where at rest, or
//! in the window `--from-s/--to-s` given as for `mimu calibrate`.
mod common;
use common::{calibrate, mimu, ok, simulate_paper, stderr, tmp};

use std::path::{Path, PathBuf};

/// The paper preset's imu0 ARW (Table 1), deg/sqrt(s).
const TRUTH_ARW: [f64; 3] = [0.0108, 0.0107, 0.0126];

/// 60 s of the paper's array moving as `profile`.
fn simulate(dir: &Path, name: &str, profile: &str, seed: &str) -> PathBuf {
    let args = ["--profile", profile, "--duration", "60", "--seed", seed];
    simulate_paper(dir, &format!("{name}.csv"), &args)
}

#[test]
fn a_log_in_motion_throughout_is_refused() {
    let dir = tmp("sine");
    let log = simulate(&dir, "sine", "sine:0.5:45", "1");
    let out = dir.join("sine.toml");
    let o = calibrate(&log, &out, &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("no stretch at rest") && e.contains("--from-s"),
        "{e}"
    );
    assert!(!out.exists());
    // the whole log given as static is tested too, and refused: it moves in every window
    for given in [
        &["--whole-log"][..],
        &["--from-s", "5", "--to-s", "15"],
        &["--to-s", "30"],
    ] {
        let o = calibrate(&log, &out, given);
        assert!(!o.status.success(), "{given:?}");
        let e = stderr(&o);
        assert!(
            e.contains("the data given as static move")
                && e.contains("windows of 1 s are not at rest")
                && e.contains("--allow-motion"),
            "{given:?}: {e}"
        );
        assert!(!out.exists());
    }
    // taken as static anyway, as before: an ARW three orders of magnitude off
    ok(&calibrate(&log, &out, &["--whole-log", "--allow-motion"]));
    let c = mimu_io::Calibration::read(&out).unwrap();
    eprintln!(
        "FIGURES sine --whole-log arw z = {} deg/sqrt(s)",
        c.imu[0].arw[2]
    );
    assert!(c.imu[0].arw[2] > 100.0 * TRUTH_ARW[2]);
}

#[test]
fn only_the_stretches_at_rest_are_used() {
    let dir = tmp("mixed");
    let log = simulate(&dir, "mixed", "seq:static@20,sine:0.5:45@20,static@20", "2");
    let out = dir.join("mixed.toml");
    let o = calibrate(&log, &out, &[]);
    ok(&o);
    let e = stderr(&o);
    assert!(e.contains("at rest (moving-variance test"), "{e}");
    let c = mimu_io::Calibration::read(&out).unwrap();
    let source = c.source.clone().unwrap();
    assert!(source.contains("in 2 segment(s)"), "{source}");
    // the rests are 0-20 s and 40-60 s: 39 s of them found (half a window trimmed at the motion)
    let samples = c.imu[0].samples.unwrap();
    assert!((7600..=8000).contains(&samples), "{samples} samples");
    eprintln!(
        "FIGURES mixed log arw = {:?} deg/sqrt(s) from {samples} samples",
        c.imu[0].arw
    );
    for a in 0..3 {
        let r = c.imu[0].arw[a] / TRUTH_ARW[a];
        assert!((0.8..1.25).contains(&r), "axis {a}: arw ratio {r}");
    }
    // the sine about z never reaches the bias: the paper preset's imu0 z bias is 0.27 deg/s
    assert!(
        (c.imu[0].bias[2] - 0.27).abs() < 0.02,
        "{:?}",
        c.imu[0].bias
    );
}

#[test]
fn windows_past_the_end_are_errors() {
    let dir = tmp("window");
    let log = simulate(&dir, "static", "static", "3");
    let out = dir.join("w.toml");
    for flag in ["--to-s", "--from-s"] {
        let o = calibrate(&log, &out, &[flag, "75"]);
        assert!(!o.status.success(), "{flag}");
        let e = stderr(&o);
        assert!(
            e.contains(flag) && e.contains("past the end of the log"),
            "{e}"
        );
    }
    ok(&calibrate(&log, &out, &["--to-s", "30"]));
    let o = calibrate(&log, &out, &["--min-static-s", "-1"]);
    assert!(!o.status.success() && stderr(&o).contains("--min-static-s"));
}

fn compare_table(log: &Path, calib: &Path, extra: &[&str]) -> std::process::Output {
    let head = [
        "compare",
        log.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--cpu-repeats",
        "1",
    ];
    mimu(&[&head[..], extra].concat())
}

#[test]
fn compare_without_truth_needs_a_stretch_at_rest() {
    let dir = tmp("compare");
    let calib_log = simulate(&dir, "calib", "static", "4");
    let calib = dir.join("calib.toml");
    ok(&calibrate(&calib_log, &calib, &[]));
    // in motion throughout: no Allan numbers, and it says why
    let sine = simulate(&dir, "sine", "sine:0.5:45", "5");
    let o = compare_table(&sine, &calib, &[]);
    ok(&o);
    let t = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        t.contains("no stretch at rest found") && t.contains("need one"),
        "{t}"
    );
    let mmse = t.lines().find(|l| l.starts_with("mmse ")).unwrap();
    let cells: Vec<&str> = mmse.split_whitespace().collect();
    assert_eq!(&cells[1..4], &["-", "-", "-"], "{mmse}");
    // rests around the motion: scored over the longest one
    let mixed = simulate(&dir, "mixed", "seq:static@20,sine:0.5:45@20,static@20", "6");
    let o = compare_table(&mixed, &calib, &[]);
    ok(&o);
    let t = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(t.contains("longest stretch at rest"), "{t}");
    let mmse = t.lines().find(|l| l.starts_with("mmse ")).unwrap();
    let arw: f64 = mmse.split_whitespace().nth(1).unwrap().parse().unwrap();
    // four IMUs fused by inverse variance: about 0.0051 deg/sqrt(s)
    assert!((0.004..0.0065).contains(&arw), "{mmse}");
    // --static-until-s past the end
    let o = compare_table(&mixed, &calib, &["--static-until-s", "61"]);
    assert!(!o.status.success() && stderr(&o).contains("past the end of the log"));
}

#[test]
fn compare_takes_its_rest_as_calibrate_takes_its_window() {
    // both commands name the static window --from-s/--to-s; compare kept --static-until-s
    for cmd in ["calibrate", "compare"] {
        let help = String::from_utf8_lossy(&mimu(&[cmd, "--help"]).stdout).into_owned();
        assert!(
            help.contains("--from-s <FROM_S>") && help.contains("--to-s <TO_S>"),
            "{cmd}: {help}"
        );
    }
    let dir = tmp("window");
    let calib_log = simulate(&dir, "calib", "static", "4");
    let calib = dir.join("calib.toml");
    ok(&calibrate(&calib_log, &calib, &[]));
    // at rest only in the middle: a window from the start cannot reach it
    let log = simulate(
        &dir,
        "mid",
        "seq:sine:0.5:45@20,static@20,sine:0.5:45@20",
        "8",
    );
    let mmse_arw = |extra: &[&str]| {
        let o = compare_table(&log, &calib, extra);
        ok(&o);
        let t = String::from_utf8_lossy(&o.stdout).into_owned();
        let mmse = t.lines().find(|l| l.starts_with("mmse ")).unwrap();
        let arw: f64 = mmse.split_whitespace().nth(1).unwrap().parse().unwrap();
        (t, arw)
    };
    let (t, arw) = mmse_arw(&["--from-s", "20", "--to-s", "40"]);
    assert!(
        t.contains("output at rest (--from-s/--to-s): 20.00-40.00 s"),
        "{t}"
    );
    // four IMUs fused by inverse variance: about 0.0051 deg/sqrt(s)
    assert!((0.004..0.0065).contains(&arw), "{t}");
    // --to-s alone is the first seconds, as --static-until-s was: in motion here
    let (t, moving) = mmse_arw(&["--to-s", "20"]);
    assert!(t.contains("0.00-20.00 s") && moving > 1.0, "{t}");
    assert_eq!(mmse_arw(&["--static-until-s", "20"]).1, moving);
    // the window's rules are calibrate's
    for (window, says) in [
        (
            &["--from-s", "30", "--to-s", "20"][..],
            "--from-s 30 s must be before --to-s 20 s",
        ),
        (
            &["--from-s", "-1"],
            "--from-s -1 s must be a time of 0 s or more",
        ),
        (
            &["--from-s", "61"],
            "--from-s 61 s is past the end of the log",
        ),
    ] {
        let o = compare_table(&log, &calib, window);
        assert!(!o.status.success(), "{window:?}");
        assert!(stderr(&o).contains(says), "{window:?}: {}", stderr(&o));
        let o = calibrate(&log, &dir.join("w.toml"), window);
        assert!(!o.status.success(), "{window:?}");
        assert!(
            stderr(&o).contains(says),
            "calibrate {window:?}: {}",
            stderr(&o)
        );
    }
}

#[test]
fn a_constant_rotation_between_rests_is_refused() {
    // gyros only: a steady 30 deg/s turn passes the moving-variance test like rest; the
    // stretches then read means 30 deg/s apart, which the bias must not average
    let dir = tmp("turn");
    let log = simulate(&dir, "turn", "seq:static@20,rate:30@20,static@20", "3");
    let out = dir.join("turn.toml");
    let o = calibrate(&log, &out, &[]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("read different rates") && e.contains("axis z"),
        "{e}"
    );
    assert!(!out.exists());
    // the first 20 s, given, are at rest and accepted
    ok(&calibrate(&log, &out, &["--to-s", "19"]));
}

#[test]
fn a_low_pass_filtered_static_log_is_at_rest() {
    // a 10 Hz DLPF correlates the noise over about 0.05 s; the test took it for motion before
    // (128 of 600 windows at rest, 10 s of 600 used)
    let dir = tmp("dlpf10");
    let log = dir.join("dlpf10.csv");
    let o = mimu(&[
        "simulate",
        "--preset",
        "paper",
        "--profile",
        "static",
        "--duration",
        "120",
        "--rate",
        "200",
        "--dlpf",
        "10",
        "--seed",
        "4",
        "-o",
        log.to_str().unwrap(),
    ]);
    ok(&o);
    let out = dir.join("dlpf10.toml");
    let o = calibrate(&log, &out, &[]);
    ok(&o);
    let e = stderr(&o);
    assert!(
        e.contains("from 24000 static samples") || e.contains("from 23"),
        "{e}"
    );
}

#[test]
fn given_times_must_be_a_window_of_the_log() {
    let dir = tmp("times");
    let log = simulate(&dir, "times", "static", "5");
    let out = dir.join("t.toml");
    for (given, says) in [
        (
            &["--from-s", "-1"][..],
            "--from-s -1 s must be a time of 0 s or more",
        ),
        (
            &["--to-s", "nan"],
            "--to-s NaN s must be a time of 0 s or more",
        ),
        (
            &["--from-s", "10", "--to-s", "5"],
            "--from-s 10 s must be before --to-s 5 s",
        ),
    ] {
        let o = calibrate(&log, &out, given);
        assert!(!o.status.success(), "{given:?}");
        assert!(stderr(&o).contains(says), "{given:?}: {}", stderr(&o));
        assert!(!out.exists());
    }
}

#[test]
fn a_short_rest_takes_the_arw_from_the_fit() {
    // 4.5 s at rest, too short for tau = 1 s: the weighted fit's ARW (the 42 Hz DLPF's bend
    // left out) instead of std / sqrt(rate), which reads the filtered noise a third low
    let dir = tmp("short");
    let log = simulate_paper(
        &dir,
        "short.csv",
        &[
            "--profile",
            "seq:static@3,sine:0.5:45@50,static@2.5",
            "--duration",
            "55.5",
            "--seed",
            "7",
        ],
    );
    let out = dir.join("short.toml");
    ok(&calibrate(&log, &out, &[]));
    let c = mimu_io::Calibration::read(&out).unwrap();
    for (a, truth) in TRUTH_ARW.iter().enumerate() {
        let arw = c.imu[0].arw[a];
        eprintln!("FIGURES short rest imu0 axis {a}: arw {arw} deg/sqrt(s), truth {truth}");
        assert!(
            (arw / truth - 1.0).abs() < 0.15,
            "axis {a}: {arw} vs {truth}"
        );
    }
}
