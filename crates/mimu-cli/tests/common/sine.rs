//! A 0.5 Hz, 45 deg/s sine of the paper's array with its truth, and the fused output's error
//! against that truth: shared by the tests of `mimu fuse`'s shifted (smoothing) filter.
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::{calibrate, fuse, ok, simulate_paper, stderr};

/// The sample rate of the logs \[Hz\].
pub const RATE_HZ: f64 = 200.0;

/// The sine (60 s, with its truth) and a calibration from 120 s at rest, both at 200 Hz
/// without the DLPF: the log, the calibration, the truth.
pub fn sine_and_calibration(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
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

/// A stamp `S.FFFFFFFFF` (up to 9 decimals) in integer ns, exactly (an f64 of a 1.7e9 s epoch
/// stamp keeps only about 0.2 us).
pub fn stamp_ns(s: &str) -> i64 {
    let (whole, frac) = s.split_once('.').unwrap_or((s, ""));
    assert!(frac.len() <= 9, "{s}");
    let frac: i64 = format!("{frac:0<9}").parse().unwrap();
    whole.parse::<i64>().unwrap() * 1_000_000_000 + frac
}

/// The data rows of a CSV: the stamp text and the other columns.
pub fn rows(path: &Path) -> Vec<(String, Vec<f64>)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('t'))
        .map(|l| {
            let (t, rest) = l.split_once(',').unwrap();
            let v = rest.split(',').map(|c| c.parse().unwrap()).collect();
            (t.to_string(), v)
        })
        .collect()
}

/// The rows `t,gx,gy,gz` of a CSV by sample index `round(t fs)`.
pub fn by_sample(path: &Path) -> HashMap<i64, [f64; 3]> {
    rows(path)
        .into_iter()
        .map(|(t, v)| {
            let k = (stamp_ns(&t) as f64 * 1e-9 * RATE_HZ).round() as i64;
            (k, [v[0], v[1], v[2]])
        })
        .collect()
}

/// The MSE of a fused output against the truth at the same stamps, summed over x/y/z
/// \[(deg/s)^2\], away from the first and last second (start-up, the smoother's end).
pub fn truth_mse(out: &Path, truth: &HashMap<i64, [f64; 3]>) -> f64 {
    let last = *truth.keys().max().unwrap();
    let (mut sum, mut count) = (0.0, 0usize);
    for (k, r) in by_sample(out) {
        if k < RATE_HZ as i64 || k > last - RATE_HZ as i64 {
            continue;
        }
        let t = truth[&k];
        sum += (0..3).map(|a| (r[a] - t[a]).powi(2)).sum::<f64>();
        count += 1;
    }
    assert!(count > 0, "{}: no row matches the truth", out.display());
    sum / count as f64
}

/// `mimu fuse` of `log` with `args` into `out`, checked: its standard error.
pub fn fused(log: &Path, calib: &Path, out: &Path, args: &[&str]) -> String {
    let o = fuse(log, calib, &[args, &["-o", out.to_str().unwrap()]].concat());
    ok(&o);
    stderr(&o)
}
