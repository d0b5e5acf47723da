//! A calibration is checked against the log it is applied to: a rate more than 1 % from the
//! log's is an error naming both; a gyro unit other than the log's is converted, with a note,
//! and gives the same result.
mod common;
use common::{calibrate, fuse, mimu, ok, simulate_paper, stderr, tmp};

use std::path::{Path, PathBuf};

/// 4 s of the paper's array at `rate` Hz moving as `profile`.
fn simulate(dir: &Path, name: &str, rate: &str, profile: &str) -> PathBuf {
    let args = [
        "--rate",
        rate,
        "--profile",
        profile,
        "--duration",
        "4",
        "--seed",
        "7",
    ];
    simulate_paper(dir, name, &args)
}

/// The numeric rows of a CSV (comments and the header left out).
fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            l.split(',')
                .map(|c| c.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn a_calibration_at_another_rate_is_refused_naming_both_rates() {
    let d = tmp("rate");
    let at_200 = simulate(&d, "s200.csv", "200", "static");
    let calib = d.join("c200.toml");
    ok(&calibrate(&at_200, &calib, &[]));
    let at_100 = simulate(&d, "s100.csv", "100", "sine:1:20:z");
    let out = d.join("fused.csv");
    let o = fuse(&at_100, &calib, &["-o", out.to_str().unwrap()]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("200 Hz") && err.contains("100.0"), "{err}");
    assert!(!out.exists(), "an output was written");
    let o = mimu(&[
        "compare",
        at_100.to_str().unwrap(),
        "--calib",
        calib.to_str().unwrap(),
        "--cpu-repeats",
        "1",
    ]);
    let err = stderr(&o);
    assert!(!o.status.success(), "{err}");
    assert!(err.contains("200 Hz") && err.contains("100.0"), "{err}");
    // the same rate passes
    ok(&fuse(&at_200, &calib, &["-o", out.to_str().unwrap()]));
}

#[test]
fn a_deg_per_s_calibration_on_a_rad_per_s_log_is_converted_and_gives_the_same_output() {
    let d = tmp("unit");
    let deg = simulate(&d, "deg.csv", "200", "sine:1:20:z");
    let calib = d.join("deg.toml");
    ok(&calibrate(
        &simulate(&d, "rest.csv", "200", "static"),
        &calib,
        &[],
    ));
    // the same log in rad/s, at full precision, without a rate comment (measured from t)
    let to_rad = std::f64::consts::PI / 180.0;
    let text = std::fs::read_to_string(&deg).unwrap();
    let mut rad_text = String::from("# gyro_unit=rad/s\n");
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        if line.starts_with('t') {
            rad_text += line;
        } else {
            let cells: Vec<String> = line
                .split(',')
                .enumerate()
                .map(|(k, c)| match k {
                    0 => c.to_string(),
                    _ => format!("{}", c.parse::<f64>().unwrap() * to_rad),
                })
                .collect();
            rad_text += &cells.join(",");
        }
        rad_text += "\n";
    }
    let rad = d.join("rad.csv");
    std::fs::write(&rad, rad_text).unwrap();
    for method in ["mmse-ufir", "kalman"] {
        let (out_deg, out_rad) = (d.join("f-deg.csv"), d.join("f-rad.csv"));
        let o = fuse(
            &deg,
            &calib,
            &["--method", method, "-o", out_deg.to_str().unwrap()],
        );
        ok(&o);
        assert!(!stderr(&o).contains("converted"), "{}", stderr(&o));
        let o = fuse(
            &rad,
            &calib,
            &["--method", method, "-o", out_rad.to_str().unwrap()],
        );
        ok(&o);
        assert!(
            stderr(&o).contains("note: calibration in deg/s, log in rad/s: calibration converted"),
            "{}",
            stderr(&o)
        );
        let (a, b) = (rows(&out_deg), rows(&out_rad));
        assert_eq!(a.len(), b.len());
        let scale = a
            .iter()
            .flat_map(|r| r[1..].iter())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(scale > 10.0, "the sine is in the output");
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x[0], y[0]);
            for k in 1..4 {
                let back = y[k] / to_rad;
                assert!(
                    (back - x[k]).abs() <= 1e-9 * scale,
                    "{method}: t {}: {} deg/s vs {back} deg/s",
                    x[0],
                    x[k]
                );
            }
        }
    }
}
