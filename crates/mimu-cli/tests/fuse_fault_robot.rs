//! `mimu fuse --method mmse --fault-tolerant` on the real 5-IMU robot logs
//! (`tests/data/multi-imu-5-robot`, calibration by `mimu calibrate` with the Kalibr chain):
//! - healthy runs: `talbot_ugv_run1` (driving) logs no exclusion; `csl_wlk_run1` (walking,
//!   the calibration of the other run) at most one (measured: one, imu 1 axis z during a fast
//!   1.1 rad/s turn about y, where it disagrees with the others by a 1.4 % cross-axis term
//!   the model does not learn);
//! - faults injected into imu3 of `talbot_ugv_run1` from t = 30 s (a stuck output, a bias
//!   step of 0.05 rad/s on its y axis, a noise burst of 0.3 rad/s): imu3 excluded within
//!   0.3 s, no other IMU excluded, and the fused error from the onset on against the
//!   fault-tolerant fusion of the healthy run at most a quarter of plain MMSE's on the faulty
//!   log (measured: 0.105, 0.234, 0.072).
//!
//! A dead IMU cannot be injected here: a per-IMU file that stops early ends the common time
//! grid, so the fused output stops with it (the simulated tests cover dead sensors).
mod common;
use common::{calibrate_robot, mimu, ok, robot_data, robot_imus, stderr, tmp};

use std::path::{Path, PathBuf};

const ONSET_S: f64 = 30.0;
const FAULTY: usize = 2; // imu3

/// An exclusion from the event file: imu, axis, t_s, kind.
type Exclusion = (usize, String, f64, String);

/// Runs `mimu fuse` on `imus`; returns the rows (t, gx, gy, gz) and the exclusions
/// (imu, axis, t_s, kind) from the event file.
fn fuse(imus: &[String], calib: &Path, ft: bool, out: &Path) -> (Vec<[f64; 4]>, Vec<Exclusion>) {
    let events = out.with_extension("events.csv");
    let mut a: Vec<String> = vec!["fuse".into()];
    for f in imus {
        a.push("--imu".into());
        a.push(f.clone());
    }
    a.extend(
        [
            "--calib",
            calib.to_str().unwrap(),
            "--method",
            "mmse",
            "-o",
            out.to_str().unwrap(),
        ]
        .map(String::from),
    );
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

/// imu3's file with `fault` applied to every row from `ONSET_S` after the first fused stamp.
fn inject(
    src: &str,
    dir: &Path,
    name: &str,
    t0_s: f64,
    fault: &dyn Fn(usize, [f64; 3]) -> [f64; 3],
) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let mut out = String::new();
    let mut k = 0usize;
    for (n, line) in text.lines().enumerate() {
        if n == 0 {
            out.push_str(line);
            out.push('\n');
            continue;
        }
        let mut c: Vec<String> = line.split(',').map(String::from).collect();
        let t_s = c[0].parse::<i64>().unwrap() as f64 * 1e-9;
        if t_s >= t0_s + ONSET_S {
            let g = [1, 2, 3].map(|i| c[i].parse::<f64>().unwrap());
            let y = fault(k, g);
            k += 1;
            for i in 0..3 {
                c[i + 1] = format!("{}", y[i]);
            }
        }
        out.push_str(&c.join(","));
        out.push('\n');
    }
    let path = dir.join(format!("imu3_{name}.csv"));
    std::fs::write(&path, out).unwrap();
    path
}

/// RMS over the three axes of `a - b` from `from_s` on (same stamps, row for row).
fn rms_from(a: &[[f64; 4]], b: &[[f64; 4]], from_s: f64) -> f64 {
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

#[test]
fn healthy_robot_runs_and_injected_faults() {
    let data = robot_data();
    let dir = tmp("robot-fault");
    let calib = dir.join("robot.toml");
    ok(&calibrate_robot(&data, &calib));
    let talbot = robot_imus(&data, "talbot_ugv_run1");
    let (healthy_ft, excl) = fuse(&talbot, &calib, true, &dir.join("talbot-ft.csv"));
    assert!(excl.is_empty(), "talbot_ugv_run1: {excl:?}");
    let (_, excl) = fuse(
        &robot_imus(&data, "csl_wlk_run1"),
        &calib,
        true,
        &dir.join("csl-ft.csv"),
    );
    eprintln!("csl_wlk_run1 exclusions: {excl:?}");
    assert!(excl.len() <= 1, "csl_wlk_run1: {excl:?}");
    let t0 = healthy_ft[0][0];
    let onset = t0 + ONSET_S;
    for name in ["stuck", "step", "burst"] {
        let mut noise = normals(11);
        let z: Vec<[f64; 3]> = (0..8000).map(|_| [noise(), noise(), noise()]).collect();
        let held = std::cell::Cell::new(None::<[f64; 3]>);
        let f = |k: usize, g: [f64; 3]| {
            let y = match name {
                "stuck" => held.get().unwrap_or(g),
                "step" => [g[0], g[1] + 0.05, g[2]],
                _ => [0, 1, 2].map(|a| g[a] + 0.3 * z[k][a]),
            };
            held.set(Some(y));
            y
        };
        let bad = inject(&talbot[FAULTY], &dir, name, t0, &f);
        let mut imus = talbot.clone();
        imus[FAULTY] = bad.display().to_string();
        let (ft, excl) = fuse(&imus, &calib, true, &dir.join(format!("{name}-ft.csv")));
        let (plain, _) = fuse(&imus, &calib, false, &dir.join(format!("{name}-plain.csv")));
        let (e_ft, e_plain) = (
            rms_from(&ft, &healthy_ft, onset),
            rms_from(&plain, &healthy_ft, onset),
        );
        eprintln!(
            "{name}: exclusions {excl:?}; fused error vs the healthy run {e_ft:.5} rad/s, plain MMSE {e_plain:.5} rad/s (ratio {:.3})",
            e_ft / e_plain
        );
        assert!(
            excl.iter().all(|e| e.0 == FAULTY),
            "{name}: a healthy IMU excluded: {excl:?}"
        );
        let first = excl.iter().map(|e| e.2).fold(f64::INFINITY, f64::min);
        assert!(
            first >= ONSET_S - 1e-6 && first - ONSET_S <= 0.3,
            "{name}: first exclusion at {first} s"
        );
        assert!(e_ft <= 0.25 * e_plain, "{name}: {e_ft} vs plain {e_plain}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
