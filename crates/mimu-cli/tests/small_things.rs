//! Smaller things a user meets: `mimu fuse --shift` stamps (none before the log, fixed
//! decimals), a 10-sample log in `mimu allan` (deviations, no noise terms), `--rate` in every
//! command (with `--rate-hz` kept as an alias), negative numbers taken as values.
mod common;
use common::{calibrate, mimu, ok, simulate_and_calibrate, simulate_paper, stderr, tmp};

#[test]
fn smoothed_stamps_start_at_the_log_and_have_fixed_decimals() {
    let dir = tmp("shift");
    let sim = simulate_and_calibrate(&dir, &["--duration", "20", "--seed", "7"], &[]);
    let out = sim.fuse(&dir.join("fused.csv"), &["--shift", "-14"]);
    let text = std::fs::read_to_string(&out).unwrap();
    let stamps: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| l.split(',').next().unwrap())
        .collect();
    // 4000 frames, the first 14 estimates fall before the log's first stamp (0 s): left out
    assert_eq!(stamps.len(), 4000 - 14);
    assert_eq!(stamps[0], "0.000000000");
    assert_eq!(stamps[1], "0.005000000");
    for s in &stamps {
        let (_, frac) = s.split_once('.').unwrap();
        assert_eq!(frac.len(), 9, "{s}");
        assert!(!s.starts_with('-'), "{s}");
    }
}

#[test]
fn a_ten_sample_log_gives_deviations_and_no_noise_terms() {
    let dir = tmp("ten");
    let f = dir.join("ten.txt");
    let text: String = (0..10)
        .map(|k| {
            format!(
                "{}\n",
                [0.1, -0.2, 0.05, 0.3, -0.1][k % 5] + k as f64 * 1e-3
            )
        })
        .collect();
    std::fs::write(&f, text).unwrap();
    let o = mimu(&["allan", f.to_str().unwrap(), "--rate", "10", "--json", "-"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let ch = &v["channels"][0];
    assert!(!ch["deviations"]["oadev"].as_array().unwrap().is_empty());
    for term in [
        "arw",
        "bias_instability",
        "rrw",
        "quantization",
        "rate_ramp",
    ] {
        let t = &ch["noise"][term];
        assert!(t["value"].is_null() && t["ci_low"].is_null(), "{term}: {t}");
        assert!(t["reason"].as_str().unwrap().contains("too short"), "{t}");
    }
}

#[test]
fn rate_is_spelled_the_same_everywhere_and_negative_values_parse() {
    let dir = tmp("rate");
    let log = simulate_paper(&dir, "s.csv", &["--duration", "4", "--rate", "100"]);
    for cmd in [
        "info",
        "calibrate",
        "fuse",
        "compare",
        "plot",
        "convert",
        "allan",
        "horizon",
    ] {
        let o = mimu(&[cmd, "--help"]);
        let help = String::from_utf8_lossy(&o.stdout).into_owned();
        assert!(help.contains("--rate "), "{cmd} has no --rate");
    }
    // the old spelling still works
    let calib = dir.join("c.toml");
    ok(&calibrate(&log, &calib, &["--rate-hz", "100"]));
    // a negative number reaches the command, which names what is wrong
    let o = calibrate(&log, &calib, &["--rate", "-100"]);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("--rate -100 Hz must be positive"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn fuse_says_when_the_horizon_lags_the_motion_and_auto_uses_the_residual_rule() {
    let dir = tmp("horizon");
    let sim = |name: &str, profile: &str| {
        let args = ["--profile", profile, "--duration", "30", "--seed", "9"];
        simulate_paper(&dir, &format!("{name}.csv"), &args)
    };
    let rest = sim("rest", "static");
    let calib = dir.join("c.toml");
    ok(&calibrate(&rest, &calib, &[]));
    let out = dir.join("f.csv");
    let fuse = |log: &std::path::Path, extra: &[&str]| {
        let head = [
            "fuse",
            log.to_str().unwrap(),
            "--calib",
            calib.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ];
        let o = mimu(&[&head[..], extra].concat());
        ok(&o);
        stderr(&o)
    };
    // at rest N = 30 removes noise and lags nothing: no note
    assert!(!fuse(&rest, &[]).contains("lag error"));
    // a 2 Hz sine of 90 deg/s: N = 30 (0.15 s) lags it by far more than the noise it removes
    let sine = sim("sine", "sine:2:90");
    let e = fuse(&sine, &[]);
    assert!(
        e.contains("lag error on this log's own motion exceeds")
            && e.contains("residual rule picks N = "),
        "{e}"
    );
    let picked: usize = e
        .split("residual rule picks N = ")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(picked < 30, "{picked}");
    let e = fuse(&sine, &["--horizon", "auto"]);
    assert!(e.contains(&format!("--horizon auto: N = {picked} ")), "{e}");
    assert!(e.contains(&format!("N = {picked} samples")), "{e}");
    // other methods take a number only
    let o = mimu(&[
        "fuse",
        sine.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--method",
        "mmse",
        "--horizon",
        "auto",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success() && stderr(&o).contains("mmse-ufir"));
}
