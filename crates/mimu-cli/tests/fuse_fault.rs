//! `mimu fuse --fault-tolerant`: a simulated 4-IMU array CSV (mimu-sim, the paper's noise) with
//! a 3 deg/s step on every axis of IMU 2 from t = 5 s and IMU 3 dead (empty cells) from 7 s;
//! the event CSV names both, the fused output stays on the truth, and the plain fuser does not.
mod common;
use common::{fuse, tmp};

use std::path::{Path, PathBuf};

use mimu_sim::fault::{FaultInjection, InjectedFault};
use mimu_sim::{ArrayConfig, ArraySimulator, ProfileSpec};

/// A temp folder `name` with the log and the calibration of [`write_inputs`]: the folder,
/// the log, the calibration and the truth z rate.
fn inputs(name: &str) -> (PathBuf, PathBuf, PathBuf, Vec<f64>) {
    let dir = tmp(name);
    let (log, calib) = (dir.join("array.csv"), dir.join("calib.toml"));
    let truth = write_inputs(&log, &calib);
    (dir, log, calib, truth)
}

/// Writes the log and the calibration (true biases, Table 1 ARW); returns the truth z rate.
fn write_inputs(log: &Path, calib: &Path) -> Vec<f64> {
    let cfg = ArrayConfig::paper();
    let profile: ProfileSpec = "sine:0.5:45".parse().unwrap();
    let sim = ArraySimulator::new(&cfg, &profile, 10.0, 5).unwrap();
    let mut step = FaultInjection::new(2, InjectedFault::Step { bias_dps: 3.0 }, 5.0, 1);
    let mut dead = FaultInjection::new(3, InjectedFault::Dead, 7.0, 2);
    let mut s = String::from("# gyro_unit=deg/s\n# rate_hz=200\nt");
    for i in 0..4 {
        s.push_str(&format!(",imu{i}.gx,imu{i}.gy,imu{i}.gz"));
    }
    s.push('\n');
    let mut truth = Vec::new();
    for f in sim {
        let f = f.unwrap();
        let mut y = f.gyro_dps.clone();
        let mut valid = vec![[true; 3]; 4];
        step.apply(f.t_s, &mut y, &mut valid);
        dead.apply(f.t_s, &mut y, &mut valid);
        s.push_str(&format!("{}", f.t_s));
        for i in 0..4 {
            for a in 0..3 {
                if valid[i][a] {
                    s.push_str(&format!(",{}", y[i][a]));
                } else {
                    s.push(',');
                }
            }
        }
        s.push('\n');
        truth.push(f.truth_dps[2]);
    }
    std::fs::write(log, s).unwrap();
    let mut c = String::from("rate_hz = 200.0\ngyro_unit = \"deg/s\"\n");
    for (i, imu) in cfg.imu.iter().enumerate() {
        c.push_str(&format!(
            "[[imu]]\nindex = {i}\nbias = {:?}\narw = {:?}\n",
            imu.bias_dps, imu.arw_deg_per_sqrt_s
        ));
    }
    std::fs::write(calib, c).unwrap();
    truth
}

fn rms_after(path: &Path, truth: &[f64], from_s: f64) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    let (mut se, mut n) = (0.0, 0);
    for l in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
        let k = (v[0] * 200.0).round() as usize;
        if v[0] >= from_s {
            se += (v[3] - truth[k]).powi(2);
            n += 1;
        }
    }
    (se / n as f64).sqrt()
}

#[test]
fn fault_tolerant_fuse_reports_and_survives_faults() {
    let (dir, log, calib, truth) = inputs("ft");
    let (ft_out, plain_out, events) = (
        dir.join("ft.csv"),
        dir.join("plain.csv"),
        dir.join("ev.csv"),
    );
    let run = |extra: &[&str], out: &Path| {
        let o = fuse(
            &log,
            &calib,
            &[&["--method", "mmse", "-o", out.to_str().unwrap()], extra].concat(),
        );
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(o.status.success(), "{err}");
        err
    };
    let err = run(
        &["--fault-tolerant", "--events", events.to_str().unwrap()],
        &ft_out,
    );
    run(&[], &plain_out);
    assert!(
        err.contains("fault: imu 2 axis z excluded (step) at sample 1000"),
        "{err}"
    );
    assert!(
        err.contains("fault: imu 3 axis z excluded (dead) at sample 1439"),
        "{err}"
    );
    let ev = std::fs::read_to_string(&events).unwrap();
    let rows: Vec<&str> = ev.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows[0], "sample,t_s,imu,axis,action,kind,variance");
    assert_eq!(rows.len(), 1 + 6, "{ev}");
    assert!(rows[1..].iter().all(|r| r.contains(",excluded,")));
    let ft = rms_after(&ft_out, &truth, 5.0);
    let plain = rms_after(&plain_out, &truth, 5.0);
    eprintln!("z rms after the step: fault-tolerant {ft:.4} deg/s, plain {plain:.4} deg/s");
    assert!(ft < 0.15 && plain > 0.5, "{ft} {plain}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn events_need_the_flag_and_mean_is_refused() {
    let (dir, log, calib, _) = inputs("args");
    let out = dir.join("o.csv");
    let o = fuse(
        &log,
        &calib,
        &["--events", "e.csv", "-o", out.to_str().unwrap()],
    );
    assert!(!o.status.success());
    let o = fuse(
        &log,
        &calib,
        &[
            "--method",
            "mean",
            "--fault-tolerant",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--fault-tolerant needs"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--fault-margins`: three finite margins >= 0, only with `--fault-tolerant`; the help names
/// the built-in ones, and a set given explicitly equal to them gives the same output.
#[test]
fn fault_margins_are_checked_and_the_default_is_the_library_s() {
    let (dir, log, calib, _) = inputs("margins");
    let out = dir.join("o.csv");
    let out_s = out.to_str().unwrap();
    for (bad, says) in [
        ("1,2", "three margins"),
        ("1,x,2", "'x' is not a number"),
        ("1,-2,3", "at least 0"),
        ("1,inf,3", "finite"),
    ] {
        let o = fuse(
            &log,
            &calib,
            &["--fault-tolerant", "--fault-margins", bad, "-o", out_s],
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{bad}: {err}");
    }
    let o = fuse(&log, &calib, &["--fault-margins", "6,12,18", "-o", out_s]);
    assert!(
        !o.status.success(),
        "--fault-margins without --fault-tolerant"
    );
    let built_in = mimu_core::fault::MEAN_MARGINS
        .map(|k| k.to_string())
        .join(",");
    let help = common::mimu(&["fuse", "--help"]);
    assert!(
        String::from_utf8_lossy(&help.stdout).contains(&format!("default {built_in},")),
        "the help names {built_in}"
    );
    let default_out = dir.join("default.csv");
    common::ok(&fuse(
        &log,
        &calib,
        &["--fault-tolerant", "-o", default_out.to_str().unwrap()],
    ));
    common::ok(&fuse(
        &log,
        &calib,
        &[
            "--fault-tolerant",
            "--fault-margins",
            &built_in,
            "-o",
            out_s,
        ],
    ));
    assert_eq!(
        std::fs::read_to_string(&default_out).unwrap(),
        std::fs::read_to_string(&out).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}
