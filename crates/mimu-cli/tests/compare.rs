//! `mimu compare`: every method on simulated static and sine logs with known truth, the robot
//! logs at rest, and the errors.
mod common;
use common::{
    calibrate, calibrate_robot, fuse, imu_args, mimu, ok, robot_data, robot_imus, simulate_paper,
    tmp,
};

use std::path::{Path, PathBuf};

use serde_json::Value;

/// The paper preset's Table 1 ARWs fused by inverse variance, (sum_i ARW_i^-2)^-1/2 per axis,
/// deg/sqrt(s).
const TABLE1_IV: [f64; 3] = [0.0051314, 0.0051575, 0.0051243];

/// The paper's array sampled ideally (`--dlpf off`): the preset's 42 Hz DLPF would add its
/// 5.4 ms delay to every method's lag and correlate the samples the std ratios count on.
fn simulate(dir: &Path, name: &str, profile: &str, duration: &str, seed: &str) -> PathBuf {
    let args = [
        "--dlpf",
        "off",
        "--profile",
        profile,
        "--duration",
        duration,
        "--seed",
        seed,
    ];
    simulate_paper(dir, &format!("{name}.csv"), &args)
}

fn truth_of(log: &Path) -> PathBuf {
    log.with_extension("truth.csv")
}

/// A calibration from a simulated static log of the same array.
fn calibration(dir: &Path) -> PathBuf {
    let log = simulate(dir, "calib-static", "static", "120", "101");
    let calib = dir.join("calib.toml");
    ok(&calibrate(&log, &calib, &[]));
    calib
}

fn compare(log: &Path, calib: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "compare",
        log.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--json",
        "-",
    ];
    args.extend_from_slice(extra);
    let o = mimu(&args);
    ok(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}

fn method<'a>(doc: &'a Value, name: &str) -> &'a Value {
    doc["methods"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["method"] == name)
        .unwrap_or_else(|| panic!("no method {name}"))
}

fn mean3(v: &Value) -> f64 {
    let a = v.as_array().unwrap();
    a.iter().map(|x| x.as_f64().unwrap()).sum::<f64>() / a.len() as f64
}

#[test]
fn static_log_scores_against_the_truth() {
    let dir = tmp("static");
    let calib = calibration(&dir);
    let log = simulate(&dir, "static", "static", "300", "7");
    let truth = truth_of(&log);
    let doc = compare(&log, &calib, &["--truth", truth.to_str().unwrap()]);
    assert_eq!(doc["methods"].as_array().unwrap().len(), 8);
    let want = TABLE1_IV.iter().sum::<f64>() / 3.0;
    let mmse = method(&doc, "mmse");
    let arw_mmse = mean3(&mmse["arw_deg_per_sqrt_s"]);
    assert!((arw_mmse / want - 1.0).abs() < 0.06, "{arw_mmse} vs {want}");
    let single = mean3(&method(&doc, "imu:0")["arw_deg_per_sqrt_s"]);
    assert!(single > 1.8 * arw_mmse);
    // the Kalman filter, matched to the bandwidth of the N = 30 moving average, reaches the
    // static ARW of layers 1 + 2 (both sit a few percent below layer 1 at tau = 1 s: that is
    // their smoothing); its lower short-term std is its bandwidth
    let kal = method(&doc, "kalman");
    let arw_kal = mean3(&kal["arw_deg_per_sqrt_s"]);
    let arw_ufir = mean3(&method(&doc, "mmse-ufir K=1 N=30")["arw_deg_per_sqrt_s"]);
    assert!(arw_ufir < arw_mmse && arw_kal < arw_mmse);
    assert!(
        (arw_kal / arw_ufir - 1.0).abs() < 0.05,
        "{arw_kal} vs {arw_ufir}"
    );
    // layer 2 (N = 30) divides the per-sample std by about sqrt(30)
    let s1 = mean3(&mmse["std_constant_dps"]);
    let s30 = mean3(&method(&doc, "mmse-ufir K=1 N=30")["std_constant_dps"]);
    assert!((s1 / s30 / 30f64.sqrt() - 1.0).abs() < 0.1, "{s1} / {s30}");
    let skal = mean3(&kal["std_constant_dps"]);
    assert!(
        (skal / s30 - 1.0).abs() < 0.15,
        "Kalman {skal} vs UFIR {s30}"
    );
    for m in doc["methods"].as_array().unwrap() {
        assert!(m["cpu_ns_per_frame"].as_f64().unwrap() > 0.0);
        assert!(m["lag_ms"].is_null(), "no motion, no lag: {m}");
    }
}

#[test]
fn sine_log_shows_the_lag_of_each_method() {
    let dir = tmp("sine");
    let calib = calibration(&dir);
    let log = simulate(&dir, "sine", "sine:0.5:45", "40", "8");
    let truth = truth_of(&log);
    let doc = compare(&log, &calib, &["--truth", truth.to_str().unwrap()]);
    let lag = |name: &str| method(&doc, name)["lag_ms"].as_f64().unwrap();
    let rms = |name: &str| mean3(&method(&doc, name)["rms_error_dps"]);
    // the paper's filter lags (N - 1) / 2 samples = 72.5 ms; the Kalman filter matched to it too
    assert!((lag("mmse-ufir K=1 N=30") - 72.5).abs() < 2.0);
    assert!((lag("kalman") - 72.5).abs() < 5.0, "{}", lag("kalman"));
    // the ramp model removes most of the lag and the error
    assert!(lag("mmse-ufir K=2 N=30").abs() < 5.0);
    assert!(rms("mmse-ufir K=2 N=30") < 0.2 * rms("mmse-ufir K=1 N=30"));
    // smoothing: no lag against the time it estimates, delivered 15 samples late
    let smooth = method(&doc, "mmse-ufir K=2 N=30 p=-15");
    assert!((smooth["delay_ms"].as_f64().unwrap() - 75.0).abs() < 1e-9);
    assert!(lag("mmse-ufir K=2 N=30 p=-15").abs() < 2.0);
    assert!(rms("mmse-ufir K=2 N=30 p=-15") < rms("mmse-ufir K=2 N=30"));
    // layer 1 alone has no lag beyond the sampling skew (< 0.12 ms)
    assert!(lag("mmse").abs() < 1.0);
    // the table form carries the units
    let o = mimu(&[
        "compare",
        log.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
    ]);
    ok(&o);
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(t.contains("[deg/rt(s)]") && t.contains("[ns/frm]") && t.contains("kalman"));
}

#[test]
fn robot_logs_are_scored_while_at_rest() {
    let d = robot_data();
    let dir = tmp("robot");
    let calib = dir.join("robot.toml");
    let imus = robot_imus(&d, "talbot_ugv_run1");
    ok(&calibrate_robot(&d, &calib));
    let mut args = vec!["compare".to_string()];
    args.extend(imu_args(&imus));
    args.extend(
        [
            "--calib",
            calib.to_str().unwrap(),
            "--static-until-s",
            "2",
            "--json",
            "-",
        ]
        .map(String::from),
    );
    let o = mimu(&args.iter().map(String::as_str).collect::<Vec<_>>());
    ok(&o);
    let doc: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(doc["imus"], 5);
    let s = |name: &str| mean3(&method(&doc, name)["std_constant_dps"]);
    // at rest the fused std is below a single IMU's, and layer 2 lowers it further
    assert!(
        s("mmse") < 0.8 * s("imu:0"),
        "{} vs {}",
        s("mmse"),
        s("imu:0")
    );
    assert!(s("mmse-ufir K=1 N=30") < s("mmse"));
    assert!(method(&doc, "kalman")["rms_error_dps"][0].is_null());
}

#[test]
fn a_calibration_for_another_array_is_refused() {
    let dir = tmp("errors");
    let log = simulate(&dir, "short", "static", "2", "1");
    let calib = dir.join("one.toml");
    std::fs::write(
        &calib,
        "rate_hz = 200.0\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0, 0, 0]\narw = [0.01, 0.01, 0.01]\n",
    )
    .unwrap();
    let o = mimu(&[
        "compare",
        log.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("one.toml"));
    let bad_truth = dir.join("truth.csv");
    std::fs::write(&bad_truth, "t,gx,gy,gz\n0,1,2\n").unwrap();
    let calib4 = calibration(&dir);
    let o = mimu(&[
        "compare",
        log.to_str().unwrap(),
        "--calib",
        calib4.to_str().unwrap(),
        "--truth",
        bad_truth.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("truth.csv:line 2: 3 columns, the header has 4")
    );
}

#[test]
fn fuse_runs_the_kalman_method_and_the_shifted_ufir() {
    let dir = tmp("fuse");
    let calib = calibration(&dir);
    let log = simulate(&dir, "rate", "rate:90", "10", "3");
    let read = |p: &Path| -> Vec<Vec<f64>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| !l.starts_with('#'))
            .skip(1)
            .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
            .collect()
    };
    let kal = dir.join("kalman.csv");
    ok(&fuse(
        &log,
        &calib,
        &["--method", "kalman", "-o", kal.to_str().unwrap()],
    ));
    let rows = read(&kal);
    assert_eq!(rows.len(), 2000);
    let z: Vec<f64> = rows[400..].iter().map(|r| r[3]).collect();
    let m = z.iter().sum::<f64>() / z.len() as f64;
    assert!((m - 90.0).abs() < 0.05, "{m}");
    let sm = dir.join("smooth.csv");
    ok(&fuse(
        &log,
        &calib,
        &["--order", "2", "--shift", "-15", "-o", sm.to_str().unwrap()],
    ));
    let rows = read(&sm);
    // time stamps are those of the estimated instant, 15 samples back: the first 15 frames
    // estimate times before the log and give no row, so row k estimates frame k
    assert_eq!(rows.len(), 2000 - 15);
    assert!(
        (rows[100][0] - 100.0 / 200.0).abs() < 1e-9,
        "{}",
        rows[100][0]
    );
    let o = fuse(
        &log,
        &calib,
        &[
            "--method",
            "kalman",
            "--correlation",
            "1.0",
            "-o",
            kal.to_str().unwrap(),
        ],
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--correlation"));
}
