//! `mimu fuse`: simulated arrays with known truth, the real 5-IMU robot logs against the
//! authors' virtual IMU, and the errors of the issue (non-zero exit, file and line named).
mod common;
use common::{calibrate, calibrate_robot, fuse, mimu, ok, robot_data, stderr, tmp};

use std::path::Path;

/// A seeded Gaussian from a small LCG (Box-Muller), so the test needs no RNG crate.
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|c| c.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

/// Four IMUs at 200 Hz: a constant body rate plus white noise of known std and known biases.
fn write_array(path: &Path, rows: usize, sigma: &[f64; 4], bias: &[f64; 4], rate: [f64; 3]) {
    let mut noise = Noise(42);
    let mut s = String::from("# gyro_unit=deg/s\n# rate_hz=200\nt");
    for i in 0..4 {
        s.push_str(&format!(",imu{i}.gx,imu{i}.gy,imu{i}.gz"));
    }
    s.push('\n');
    for k in 0..rows {
        s.push_str(&format!("{}", k as f64 / 200.0));
        for i in 0..4 {
            for a in 0..3 {
                s.push_str(&format!(
                    ",{}",
                    rate[a] + bias[i] + sigma[i] * noise.gauss()
                ));
            }
        }
        s.push('\n');
    }
    std::fs::write(path, s).unwrap();
}

fn std_of(x: &[f64]) -> f64 {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt()
}

#[test]
fn fuses_a_simulated_array_to_the_inverse_variance_optimum_and_smooths_it() {
    let dir = tmp("sim");
    let static_log = dir.join("static.csv");
    let dynamic_log = dir.join("dynamic.csv");
    let sigma = [0.1, 0.2, 0.3, 0.4];
    let bias = [0.5, -0.2, 0.1, 0.3];
    write_array(&static_log, 24_000, &sigma, &bias, [0.0; 3]);
    write_array(&dynamic_log, 20_000, &sigma, &bias, [10.0, -20.0, 5.0]);
    let calib = dir.join("calib.toml");
    ok(&calibrate(&static_log, &calib, &[]));
    let text = std::fs::read_to_string(&calib).unwrap();
    assert!(text.contains("Allan"), "{text}");
    let c = mimu_io::Calibration::read(&calib).unwrap();
    for i in 0..4 {
        for a in 0..3 {
            assert!(
                (c.imu[i].bias[a] - bias[i]).abs() < 0.01,
                "bias {i} {a}: {}",
                c.imu[i].bias[a]
            );
            // White noise of std sigma at 200 Hz: ARW = sigma / sqrt(200).
            let arw = sigma[i] / 200f64.sqrt();
            assert!(
                (c.imu[i].arw[a] / arw - 1.0).abs() < 0.15,
                "arw {i} {a}: {} vs {arw}",
                c.imu[i].arw[a]
            );
        }
    }
    // Inverse-variance optimum: 1/sigma_f^2 = sum 1/sigma_i^2.
    let optimum = 1.0 / sigma.iter().map(|s| 1.0 / (s * s)).sum::<f64>().sqrt();
    let mut results = Vec::new();
    for (method, expected) in [
        ("mmse", optimum),
        (
            "mean",
            (sigma.iter().map(|s| s * s).sum::<f64>()).sqrt() / 4.0,
        ),
        ("imu:0", sigma[0]),
        ("mmse-ufir", optimum / 30f64.sqrt()),
    ] {
        let out = dir.join(format!("fused-{}.csv", method.replace(':', "")));
        let o = fuse(
            &dynamic_log,
            &calib,
            &["--method", method, "-o", out.to_str().unwrap()],
        );
        ok(&o);
        let (header, rows) = read_csv(&out);
        assert_eq!(header, ["t", "gx", "gy", "gz"]);
        assert_eq!(rows.len(), 20_000);
        for (a, truth) in [10.0, -20.0, 5.0].iter().enumerate() {
            let x: Vec<f64> = rows[100..].iter().map(|r| r[a + 1]).collect();
            let mean = x.iter().sum::<f64>() / x.len() as f64;
            assert!(
                (mean - truth).abs() < 0.01,
                "{method} axis {a}: mean {mean}"
            );
            let s = if method == "mmse-ufir" {
                // Samples of a moving average are correlated; take every 30th.
                std_of(&x.iter().step_by(30).copied().collect::<Vec<_>>())
            } else {
                std_of(&x)
            };
            assert!(
                (s / expected - 1.0).abs() < 0.1,
                "{method} axis {a}: std {s} vs {expected}"
            );
            results.push((method, a, s));
        }
    }
    eprintln!("{results:?}");
}

#[test]
fn refuses_a_calibration_with_another_imu_count() {
    let dir = tmp("count");
    let log = dir.join("log.csv");
    write_array(&log, 100, &[0.1; 4], &[0.0; 4], [0.0; 3]);
    let calib = dir.join("c.toml");
    std::fs::write(
        &calib,
        "rate_hz = 200.0\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\n",
    )
    .unwrap();
    let out = dir.join("o.csv");
    let o = fuse(&log, &calib, &["-o", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("c.toml") && e.contains("4 IMUs") && e.contains("calibration has 1"),
        "{e}"
    );
}

#[test]
fn bad_input_gives_the_file_line_and_reason_and_a_non_zero_exit() {
    let dir = tmp("bad");
    let calib = dir.join("c.toml");
    std::fs::write(
        &calib,
        "rate_hz = 200.0\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\n",
    )
    .unwrap();
    let header = "t,imu0.gx,imu0.gy,imu0.gz\n";
    let cases: [(&str, String, &str); 7] = [
        (
            "nan",
            format!("{header}0,1,2,3\n0.005,1,NaN,3\n"),
            "bad.csv:line 3: column 3 (`imu0.gy`): NaN is not a finite number",
        ),
        (
            "text",
            format!("{header}0,1,2,3\n0.005,1,abc,3\n"),
            "bad.csv:line 3: column 3 (`imu0.gy`): `abc` is not a number",
        ),
        (
            "columns",
            format!("{header}0,1,2,3\n0.005,1,2\n"),
            "bad.csv:line 3: 3 columns, the header has 4",
        ),
        (
            "time",
            format!("{header}0,1,2,3\n0.005,1,2,3\n0.004,1,2,3\n"),
            "bad.csv:line 4: time 0.004 s is not after the previous time 0.005 s",
        ),
        ("empty", String::new(), "bad.csv: the file is empty"),
        (
            "header-only",
            header.to_string(),
            "bad.csv:line 1: the header has no data rows after it",
        ),
        (
            "unknown",
            "time_us;x;y\n1;2;3\n".to_string(),
            "bad.csv: unknown format",
        ),
    ];
    for (name, content, expected) in cases {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).unwrap();
        let log = sub.join("bad.csv");
        std::fs::write(&log, content).unwrap();
        let out = sub.join("o.csv");
        let o = fuse(&log, &calib, &["-o", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}");
        let e = stderr(&o);
        assert!(e.contains(expected), "{name}: {e}");
        assert!(!e.contains("panicked"), "{name}: {e}");
    }
}

// ---- the real 5-IMU robot logs ----

/// Linear interpolation of (t, y) at `at` (t increasing).
fn interp(t: &[f64], y: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&v| v <= at).clamp(1, t.len() - 1);
    let w = (at - t[k - 1]) / (t[k] - t[k - 1]);
    y[k - 1] + w * (y[k] - y[k - 1])
}

struct RobotFigures {
    rms_vs_virtual: [f64; 3],
    std_i_minus_j: [f64; 3],
    std_i_minus_fused: [f64; 3],
}

fn robot_run(dir: &Path, run: &str, calib: &Path, method: &str, out_dir: &Path) -> RobotFigures {
    let imus: Vec<String> = (1..=5)
        .map(|i| dir.join(format!("{run}_imu{i}.csv")).display().to_string())
        .collect();
    let args = common::imu_args(&imus);
    let fuse = |method: &str| -> Vec<Vec<f64>> {
        let out = out_dir.join(format!("{run}-{}.csv", method.replace(':', "")));
        let mut a: Vec<&str> = vec!["fuse"];
        a.extend(args.iter().map(String::as_str));
        a.extend([
            "--calib",
            calib.to_str().unwrap(),
            "--method",
            method,
            "-o",
            out.to_str().unwrap(),
        ]);
        let o = mimu(&a);
        assert!(o.status.success(), "{run} {method}: {}", stderr(&o));
        read_csv(&out).1
    };
    let fused = fuse(method);
    // The authors' virtual IMU: imu1's frame, t from imu1's first stamp.
    let chain =
        mimu_io::kalibr::KalibrChain::read(&dir.join("kalibr_imu_chain_000-imu.yaml")).unwrap();
    let c1 = chain.imus.iter().find(|i| i.name == "imu1").unwrap().t_i_b;
    let first_line = std::fs::read_to_string(&imus[0])
        .unwrap()
        .lines()
        .nth(1)
        .unwrap()
        .to_string();
    let t0_ns: i64 = first_line.split(',').next().unwrap().parse().unwrap();
    let t0 = t0_ns as f64 * 1e-9;
    let (_, virt) = read_csv(&dir.join(format!("{run}_imuv.csv")));
    let t: Vec<f64> = fused.iter().map(|r| r[0]).collect();
    let mut sq = [0.0; 3];
    let mut count = 0;
    for v in &virt {
        let at = v[0] + t0;
        if at < t[0] || at > t[t.len() - 1] {
            continue;
        }
        let body: Vec<f64> = (0..3)
            .map(|a| interp(&t, &fused.iter().map(|r| r[a + 1]).collect::<Vec<_>>(), at))
            .collect();
        for a in 0..3 {
            let w1: f64 = (0..3).map(|k| c1[a][k] * body[k]).sum();
            sq[a] += (w1 - v[4 + a]).powi(2);
        }
        count += 1;
    }
    let rms_vs_virtual = sq.map(|s| (s / count as f64).sqrt());
    // Noise: single IMUs (bias-corrected, rotated) on the same grid points.
    let singles: Vec<Vec<Vec<f64>>> = (0..5).map(|i| fuse(&format!("imu:{i}"))).collect();
    let key = |r: &Vec<f64>| (r[0] * 1e6).round() as i64;
    let maps: Vec<std::collections::HashMap<i64, [f64; 3]>> = singles
        .iter()
        .map(|s| s.iter().map(|r| (key(r), [r[1], r[2], r[3]])).collect())
        .collect();
    let common: Vec<(i64, [f64; 3])> = fused
        .iter()
        .map(|r| (key(r), [r[1], r[2], r[3]]))
        .filter(|(k, _)| maps.iter().all(|m| m.contains_key(k)))
        .collect();
    let mut std_i_minus_j = [0.0; 3];
    let mut std_i_minus_fused = [0.0; 3];
    for a in 0..3 {
        let mut pairs = Vec::new();
        for i in 0..5 {
            for j in i + 1..5 {
                let d: Vec<f64> = common
                    .iter()
                    .map(|(k, _)| maps[i][k][a] - maps[j][k][a])
                    .collect();
                pairs.push(std_of(&d));
            }
        }
        std_i_minus_j[a] = pairs.iter().sum::<f64>() / pairs.len() as f64;
        std_i_minus_fused[a] = (0..5)
            .map(|i| {
                std_of(
                    &common
                        .iter()
                        .map(|(k, f)| maps[i][k][a] - f[a])
                        .collect::<Vec<_>>(),
                )
            })
            .sum::<f64>()
            / 5.0;
    }
    RobotFigures {
        rms_vs_virtual,
        std_i_minus_j,
        std_i_minus_fused,
    }
}

#[test]
fn fuses_both_real_robot_runs_close_to_the_authors_virtual_imu() {
    let dir = robot_data();
    let out = tmp("robot");
    let calib = out.join("talbot-static.toml");
    ok(&calibrate_robot(&dir, &calib));
    for run in ["talbot_ugv_run1", "csl_wlk_run1"] {
        for method in ["mmse", "mean", "mmse-ufir"] {
            let f = robot_run(&dir, run, &calib, method, &out);
            // sigma_single^2 = var(i - j) / 2; for a fused mean of n uncorrelated IMUs
            // var(i - fused) = sigma_single^2 - sigma_fused^2.
            let reduction: Vec<f64> = (0..3)
                .map(|a| {
                    let single = f.std_i_minus_j[a].powi(2) / 2.0;
                    let fused = single - f.std_i_minus_fused[a].powi(2);
                    if fused > 0.0 {
                        (single / fused).sqrt()
                    } else {
                        f64::NAN
                    }
                })
                .collect();
            eprintln!(
                "FIGURES {run} {method}: RMS(fused - virtual IMU) x/y/z = {:.5} {:.5} {:.5} rad/s; \
                 mean std(IMU i - IMU j) = {:.5} {:.5} {:.5} rad/s; mean std(IMU i - fused) = {:.5} {:.5} {:.5} rad/s; \
                 implied noise reduction {:.2} {:.2} {:.2}",
                f.rms_vs_virtual[0],
                f.rms_vs_virtual[1],
                f.rms_vs_virtual[2],
                f.std_i_minus_j[0],
                f.std_i_minus_j[1],
                f.std_i_minus_j[2],
                f.std_i_minus_fused[0],
                f.std_i_minus_fused[1],
                f.std_i_minus_fused[2],
                reduction[0],
                reduction[1],
                reduction[2],
            );
            if method != "mmse-ufir" {
                // Layer 1 alone is within 0.02 rad/s (about 1 deg/s) of the authors' fusion, and
                // the IMUs differ from the fused rate less than from each other.
                for a in 0..3 {
                    assert!(
                        f.rms_vs_virtual[a] < 0.02,
                        "{run} {method} axis {a}: {:?}",
                        f.rms_vs_virtual
                    );
                    assert!(
                        f.std_i_minus_fused[a] < 0.8 * f.std_i_minus_j[a],
                        "{run} {method} axis {a}"
                    );
                }
            } else {
                // The 30-sample moving average lags (N - 1) / 2 samples = 0.14 s at 104 Hz: on a
                // walking log that costs more than the noise it removes (DESIGN.md, choosing N).
                for a in 0..3 {
                    assert!(
                        f.rms_vs_virtual[a] > f.std_i_minus_j[a] / 2f64.sqrt(),
                        "{run} ufir axis {a}"
                    );
                }
            }
        }
    }
}
