//! The sensors' low-pass filter end to end: `mimu simulate --dlpf` (the paper preset's 42 Hz by
//! default, recorded in the note and the binary log's DLPF_CFG byte), and `mimu allan` saying
//! which taus its fit used and which it left out behind the filter.
mod common;
use common::{calibrate, mimu, ok, simulate_paper, stderr, tmp};

/// 600 s of the paper's array at rest to `out`, with `extra` (the DLPF).
fn simulate(out: &std::path::Path, extra: &[&str]) {
    let name = out.file_name().unwrap().to_str().unwrap();
    let args = [&["--duration", "600", "--seed", "3"][..], extra].concat();
    simulate_paper(out.parent().unwrap(), name, &args);
}

#[test]
fn simulate_records_the_dlpf_and_refuses_a_bandwidth_not_in_the_table() {
    let d = tmp("dlpf-sim");
    let csv = d.join("paper.csv");
    simulate(&csv, &[]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.lines().nth(1).unwrap().contains("dlpf=42 Hz"),
        "{}",
        &text[..200]
    );
    for (spec, byte) in [("20", 4u8), ("188", 1), ("off", 0xFF)] {
        let log = d.join(format!("paper-{spec}.log"));
        simulate(&log, &["--dlpf", spec]);
        // byte 23 of the header is the MPU9150's DLPF_CFG (docs/log-format.md)
        assert_eq!(std::fs::read(&log).unwrap()[23], byte, "--dlpf {spec}");
    }
    let o = mimu(&[
        "simulate",
        "--preset",
        "paper",
        "--dlpf",
        "50",
        "--duration",
        "1",
        "-o",
        d.join("bad.csv").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(
        e.contains("--dlpf") && e.contains("188, 98, 42, 20, 10, 5"),
        "{e}"
    );
}

#[test]
fn allan_says_which_taus_the_fit_used_behind_a_20_hz_dlpf() {
    let d = tmp("dlpf-allan");
    let csv = d.join("paper20.csv");
    simulate(&csv, &["--dlpf", "20"]);
    let o = mimu(&["allan", csv.to_str().unwrap(), "--columns", "imu0.gx"]);
    ok(&o);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.contains("fit used"), "{text}");
    assert!(
        text.contains("left out tau = 0.0050 s: short end"),
        "{text}"
    );
    assert!(text.contains("low-pass attenuation"), "{text}");
    let o = mimu(&[
        "allan",
        csv.to_str().unwrap(),
        "--columns",
        "imu0.gx",
        "--json",
        "-",
    ]);
    ok(&o);
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let noise = &doc["channels"][0]["noise"];
    let range = &noise["fit_range"];
    let tau_min = range["tau_min_s"].as_f64().unwrap();
    // the 20 Hz filter's band edge: the fit starts well above the 5 ms sample interval
    assert!(tau_min >= 0.02, "{range}");
    let left = range["left_out"].as_array().unwrap();
    assert!(!left.is_empty());
    assert!(left.iter().all(|l| l["tau_s"].as_f64().unwrap() < tau_min));
    assert!(range["filter_attenuation"].as_f64().unwrap() > 0.0);
    // the paper's Table 1 ARW of imu0 x, 0.0108 deg/sqrt(s), plus the white rate noise of the
    // 1/16.4 deg/s rounding, (0.061 / sqrt(12))^2 / 200: 0.01087; within the interval
    let arw = &noise["arw"];
    let (lo, hi) = (
        arw["ci_low"].as_f64().unwrap(),
        arw["ci_high"].as_f64().unwrap(),
    );
    let want = (0.0108f64.powi(2) + (1.0 / 16.4f64).powi(2) / 12.0 / 200.0).sqrt();
    assert!(lo <= want && want <= hi, "{want} not in [{lo}, {hi}]");
}

#[test]
fn calibrate_weights_the_fusion_by_the_fit_s_arw_behind_the_dlpf() {
    let d = tmp("dlpf-calib");
    let csv = d.join("paper.csv");
    simulate(&csv, &["--dlpf", "20"]);
    let calib = d.join("calib.toml");
    ok(&calibrate(&csv, &calib, &[]));
    let c = mimu_io::Calibration::read(&calib).unwrap();
    let method = c.arw_method.as_deref().unwrap_or("");
    assert!(method.contains("weighted fit"), "{method}");
    let table1 = [
        [0.0108, 0.0107, 0.0126],
        [0.0095, 0.0094, 0.0087],
        [0.0106, 0.0111, 0.0100],
        [0.0103, 0.0103, 0.0108],
    ];
    let rounding = (1.0 / 16.4f64).powi(2) / 12.0 / 200.0;
    for (imu, want) in c.imu.iter().zip(table1) {
        let noise = imu.noise.as_ref().unwrap();
        for (a, v) in noise.arw.values().iter().enumerate() {
            // R_i = ARW^2 is the fit's ARW, the one beside it in [imu.noise]
            assert_eq!(Some(imu.arw[a]), *v);
            let w = (want[a] * want[a] + rounding).sqrt();
            assert!(
                (imu.arw[a] / w - 1.0).abs() < 0.05,
                "imu{} axis {a}: {} vs {w}",
                imu.index,
                imu.arw[a]
            );
        }
    }
}
