//! `mimu calibrate` on the real single-IMU calibration session (static poses), then the turns
//! integrated by `mimu info` after removing that bias.
mod common;
use common::{mimu, ok};

use std::path::PathBuf;

fn session() -> PathBuf {
    common::data_dir("single-imu-calibration-session")
}

#[test]
fn calibrates_the_static_poses_and_integrates_the_turns_to_about_minus_360_deg() {
    let dir = session();
    let log = dir.join("example_ferraris_session.csv");
    let list = dir.join("example_ferraris_session_list.json");
    let calib = std::env::temp_dir().join(format!("mimu-ferraris-{}.toml", std::process::id()));
    let o = mimu(&[
        "calibrate",
        log.to_str().unwrap(),
        "--rate",
        "102.4",
        "--sections",
        list.to_str().unwrap(),
        "--static",
        "x_p,x_a,y_p,y_a,z_p,z_a",
        "-o",
        calib.to_str().unwrap(),
    ]);
    ok(&o);
    let c = mimu_io::Calibration::read(&calib).unwrap();
    assert_eq!(c.gyro_unit, mimu_io::GyroUnit::DegPerS);
    assert_eq!(c.imu.len(), 1);
    // Six static poses: 731 + 741 + 484 + 412 + 453 + 607 samples.
    assert_eq!(c.imu[0].samples, Some(3428));
    let b = c.imu[0].bias;
    eprintln!(
        "FIGURES ferraris bias = {b:?} deg/s, arw = {:?} deg/sqrt(s)",
        c.imu[0].arw
    );
    // The raw static means are about -0.6, -0.37, +0.06 deg/s (a quantum is 0.061 deg/s).
    assert!(
        (b[0] + 0.6).abs() < 0.05 && (b[1] + 0.37).abs() < 0.05 && (b[2] - 0.06).abs() < 0.05,
        "{b:?}"
    );
    assert!(c.arw_method.as_deref().unwrap_or("").contains("Allan"));
    for a in c.imu[0].arw {
        assert!(a > 1e-3 && a < 2e-2, "arw {a} deg/sqrt(s)");
    }
    // The bias's standard error: never below std/sqrt(n), and about it here (a quantised,
    // nearly white gyro over six poses of 4 to 7 s).
    let (se, std) = (c.imu[0].bias_std_error.unwrap(), c.imu[0].std.unwrap());
    eprintln!("FIGURES ferraris bias_std_error = {se:?} deg/s");
    for a in 0..3 {
        let white = std[a] / 3428f64.sqrt();
        assert!(
            se[a] >= white * (1.0 - 1e-12) && se[a] < 3.0 * white,
            "{se:?}"
        );
    }
    // Every noise term, each axis a value inside its interval or a reason.
    let noise = c.imu[0].noise.as_ref().unwrap();
    assert_eq!(
        (noise.method.as_str(), noise.confidence),
        ("weighted_fit", 0.683)
    );
    assert!(
        (noise.segment_s - 741.0 / 102.4).abs() < 1e-9,
        "{}",
        noise.segment_s
    );
    assert_eq!(noise.arw.unit, "deg/sqrt(s)");
    for (name, term) in noise.terms() {
        for axis in term.axes() {
            match (axis.value, axis.low, axis.high, &axis.reason) {
                (Some(v), Some(lo), Some(hi), None) => assert!(lo <= v && v <= hi, "{name}"),
                (None, None, None, Some(r)) => assert!(!r.is_empty(), "{name}"),
                _ => panic!("{name}: {axis:?}"),
            }
        }
    }
    for (v, arw) in noise.arw.values().iter().zip(c.imu[0].arw) {
        // the fit's N and the paper's OADEV(1 s) reading agree within a few tens of percent
        assert!((v.unwrap() / arw - 1.0).abs() < 0.3, "{v:?} {arw}");
    }
    // The written file round-trips: read -> write gives the same bytes, read again the same values.
    let text = std::fs::read_to_string(&calib).unwrap();
    assert_eq!(c.to_toml().unwrap(), text);
    let again =
        std::env::temp_dir().join(format!("mimu-ferraris-again-{}.toml", std::process::id()));
    c.write(&again).unwrap();
    assert_eq!(mimu_io::Calibration::read(&again).unwrap(), c);
    std::fs::remove_file(again).ok();
    let o = mimu(&[
        "info",
        log.to_str().unwrap(),
        "--rate-hz",
        "102.4",
        "--sections",
        list.to_str().unwrap(),
        "--section",
        "x_rot,y_rot,z_rot",
        "--calib",
        calib.to_str().unwrap(),
    ]);
    ok(&o);
    let text = String::from_utf8_lossy(&o.stdout);
    let angle = |section: &str, axis: usize| -> f64 {
        let at = text.find(&format!("section {section} ")).unwrap();
        let line = text[at..].lines().nth(1).unwrap();
        let inside = line.split("integrated angle [").nth(1).unwrap();
        let inside = inside.split(']').next().unwrap();
        inside.split(',').nth(axis).unwrap().trim().parse().unwrap()
    };
    let turns = [angle("x_rot", 0), angle("y_rot", 1), angle("z_rot", 2)];
    eprintln!("FIGURES ferraris turns (true -360 deg): {turns:?} deg");
    for t in turns {
        // A few percent of scale-factor error (the session's point), never the bias.
        assert!((t + 360.0).abs() < 15.0, "{turns:?}");
    }
    std::fs::remove_file(calib).ok();
}

#[test]
fn a_log_indexed_by_sample_needs_the_rate() {
    let dir = session();
    let log = dir.join("example_ferraris_session.csv");
    let o = mimu(&["calibrate", log.to_str().unwrap(), "-o", "/dev/null"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("(--rate)"));
}
