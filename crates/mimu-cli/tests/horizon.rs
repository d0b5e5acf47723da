//! `mimu horizon`: the JSON contract of the issue, DESIGN.md's numbers through the command, the
//! three rules with and without the inputs they need, the plot, and the errors.
mod common;
use common::{mimu, ok, simulate_paper, svg, tmp};

use std::path::Path;
use std::process::Output;

use serde_json::Value;

fn json_of(o: &Output) -> Value {
    ok(o);
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

fn candidate(doc: &Value, n: u64) -> &Value {
    doc["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["horizon"] == n)
        .unwrap()
}

/// Four identical sensors: ARW 0.01 deg/sqrt(s) and RRW `rrw` deg/s/sqrt(s) on every axis.
fn write_calib(path: &Path, rrw: f64) {
    let mut s = String::from("rate_hz = 200.0\ngyro_unit = \"deg/s\"\n");
    for i in 0..4 {
        s.push_str(&format!(
            "[[imu]]\nindex = {i}\nbias = [0.0, 0.0, 0.0]\narw = [0.01, 0.01, 0.01]\nrrw = [{rrw}, {rrw}, {rrw}]\n"
        ));
    }
    std::fs::write(path, s).unwrap();
}

#[test]
fn json_contract_and_design_figures_without_noise() {
    let o = mimu(&[
        "horizon",
        "--rate",
        "200",
        "--freq",
        "0.5",
        "--amplitude",
        "45",
        "--max-horizon",
        "60",
        "--json",
        "-",
    ]);
    let doc = json_of(&o);
    for c in doc["candidates"].as_array().unwrap() {
        for key in [
            "horizon",
            "attenuation_pct",
            "lag_ms",
            "tracking_error",
            "noise_std",
            "rms_error",
        ] {
            assert!(c.get(key).is_some(), "missing {key}");
        }
        assert!(c["noise_std"].is_null());
    }
    let c30 = candidate(&doc, 30);
    assert!((c30["attenuation_pct"].as_f64().unwrap() - 0.922).abs() < 1e-3);
    assert!((c30["lag_ms"].as_f64().unwrap() - 72.5).abs() < 1e-9);
    assert!((c30["tracking_error"].as_f64().unwrap() - 10.19).abs() < 0.005);
    let c15 = candidate(&doc, 15);
    assert!((c15["tracking_error"].as_f64().unwrap() - 4.94).abs() < 0.005);
    // rms of a sine error alone is amplitude / sqrt 2
    let rms = c30["rms_error"].as_f64().unwrap();
    assert!((rms - c30["tracking_error"].as_f64().unwrap() / 2f64.sqrt()).abs() < 1e-12);
    let chosen = &doc["chosen"];
    assert_eq!(chosen["amplitude_rule"], 31);
    assert!(chosen["noise_rule"].is_null());
    assert!(chosen["residual_rule"].is_null());
    // the ramp model removes most of the lag
    let o = mimu(&[
        "horizon",
        "--rate",
        "200",
        "--freq",
        "0.5",
        "--amplitude",
        "45",
        "--order",
        "2",
        "--max-horizon",
        "40",
        "--json",
        "-",
    ]);
    let r30 = candidate(&json_of(&o), 30).clone();
    assert!((r30["tracking_error"].as_f64().unwrap() - 0.75).abs() < 0.01);
}

#[test]
fn noise_and_residual_rules_from_a_calibration_and_data() {
    let dir = tmp("rules");
    let calib = dir.join("calib.toml");
    // N_opt / fs = sqrt(3) ARW / RRW = 0.2 s -> 40 samples
    let rrw = 3f64.sqrt() * 0.01 / 0.2;
    write_calib(&calib, rrw);
    let sine = [
        "--profile",
        "sine:0.5:45",
        "--duration",
        "30",
        "--seed",
        "9",
    ];
    let data = simulate_paper(&dir, "sine.csv", &sine);
    let json = dir.join("h.json");
    let plot = dir.join("h.svg");
    let o = mimu(&[
        "horizon",
        "--rate",
        "200",
        "--calib",
        calib.to_str().unwrap(),
        "--freq",
        "0.5",
        "--amplitude",
        "45",
        "--data",
        data.to_str().unwrap(),
        "--max-horizon",
        "80",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
    ]);
    ok(&o);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("noise rule (S): N = "), "{table}");
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let noise_n = doc["chosen"]["noise_rule"].as_f64().unwrap();
    let closed = doc["noise_rule_closed_form_k1"].as_f64().unwrap();
    assert!((closed - 40.0).abs() < 0.5, "{closed}");
    assert!((noise_n - closed).abs() <= 1.0, "{noise_n} vs {closed}");
    // noise std = sqrt(NPG R_t): fused ARW 0.005 -> R_t = 0.005^2 * 200
    let c10 = candidate(&doc, 10);
    let want = (0.005f64.powi(2) * 200.0 / 10.0).sqrt();
    assert!((c10["noise_std"].as_f64().unwrap() - want).abs() < 1e-9);
    // on a 45 deg/s sine the residual rule wants a short horizon: the lag dominates
    let res = doc["chosen"]["residual_rule"].as_u64().unwrap();
    assert!(res < 10, "{res}");
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("horizon N"));
    check_figure(&svg, &doc["chosen"]);
}

/// The horizons of `chosen` (the JSON's), each once, with the names of the rules that chose
/// it (as the figure groups them).
fn horizons(chosen: &Value) -> Vec<(String, u64)> {
    let mut out: Vec<(String, u64)> = Vec::new();
    for rule in ["amplitude", "noise", "residual"] {
        if let Some(n) = chosen[format!("{rule}_rule")].as_u64() {
            match out.iter_mut().find(|h| h.1 == n) {
                Some(h) => h.0.push_str(&format!(", {rule} rule")),
                None => out.push((format!("{rule} rule"), n)),
            }
        }
    }
    out
}

/// What can be checked of the figure without looking at it: every curve and rule is named in
/// its text, each legend lies outside (below) the data of its panel, and the rules' labels in
/// the budget panel stand above every curve.
fn check_figure(svg: &str, chosen: &Value) {
    let texts = svg::texts(svg);
    // the curves: polylines of 10 points or more (grid lines, ticks, legend swatches and the
    // rules' vertical lines have 2, the dashes of the total a few), on the left panel (the
    // sine, 400 samples) or the right (the budget, 79 horizons)
    let curves: Vec<Vec<(f64, f64)>> = svg::polylines(svg)
        .into_iter()
        .filter(|p| p.len() >= 10)
        .collect();
    let half = 700.0;
    let (left, right): (Vec<_>, Vec<_>) = curves.iter().partition(|c| c[0].0 < half);
    let hs = horizons(chosen);
    assert!(hs.len() >= 2, "{chosen}");
    // the input and one output per horizon; tracking and noise (the total is dashed)
    assert_eq!(left.len(), 1 + hs.len());
    assert_eq!(right.len(), 2);
    let data_left = svg::bbox(left.iter().flat_map(|c| c.iter()));
    let data_right = svg::bbox(right.iter().flat_map(|c| c.iter()));
    let mut left_labels = vec!["input".to_string()];
    left_labels.extend(hs.iter().map(|(r, n)| format!("UFIR K = 1, N = {n} ({r})")));
    let mut right_labels: Vec<String> = [
        "tracking error RMS (amplitude / sqrt 2)",
        "output noise sqrt(NPG R_t)",
        "predicted total RMS error",
    ]
    .map(String::from)
    .to_vec();
    right_labels.extend(hs.iter().map(|(r, n)| format!("{r}: N = {n}")));
    for (labels, data) in [(&left_labels, data_left), (&right_labels, data_right)] {
        for l in labels {
            let found: Vec<&svg::Text> = texts.iter().filter(|t| &t.text == l).collect();
            assert!(!found.is_empty(), "no text {l:?} in the figure");
            // the legend entry: below the data of its panel, not over it
            assert!(
                found.iter().any(|t| t.y > data.3 + 10.0),
                "{l:?} at {found:?} is not below the data {data:?}"
            );
            for t in &found {
                assert!(
                    t.y > data.3 + 10.0 || t.y + 14.0 < data.1,
                    "{l:?} at {t:?} on the data {data:?}"
                );
            }
        }
    }
    // each rule's label in the budget panel: above the highest curve
    for (r, n) in &hs {
        let label = format!("{r}: N = {n}");
        let above: Vec<&svg::Text> = texts
            .iter()
            .filter(|t| t.text == label && t.x > half && t.y + 14.0 < data_right.1)
            .collect();
        assert_eq!(above.len(), 1, "{label:?}: {:?}", data_right);
    }
}

#[test]
fn noise_from_a_static_log_is_the_fused_allan_arw() {
    let dir = tmp("static");
    let log = simulate_paper(&dir, "static.csv", &["--duration", "200", "--seed", "2"]);
    let o = mimu(&[
        "horizon",
        "--rate",
        "200",
        "--static",
        log.to_str().unwrap(),
        "--max-horizon",
        "50",
        "--json",
        "-",
    ]);
    let doc = json_of(&o);
    // the preset's Table 1 ARWs fused by inverse variance, (sum_i ARW_i^-2)^-1/2, deg/sqrt(s)
    let arw = doc["noise"]["fused_arw_deg_per_sqrt_s"].as_array().unwrap();
    for (a, want) in arw.iter().zip([0.0051314, 0.0051575, 0.0051243]) {
        let a = a.as_f64().unwrap();
        assert!((a / want - 1.0).abs() < 0.1, "{a} vs {want}");
    }
    assert!(doc["chosen"]["amplitude_rule"].is_null());
}

#[test]
fn errors_name_the_problem() {
    let o = mimu(&["horizon", "--rate", "-5"]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--rate"));
    let dir = tmp("errors");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "rate_hz = 200.0\ngyro_unit = \"deg/s\"\n[[imu]]\nindex = 0\nbias = [0, 0]\n",
    )
    .unwrap();
    let o = mimu(&["horizon", "--rate", "200", "--calib", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.toml"));
    let o = mimu(&["horizon", "--rate", "200", "--data", bad.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--motion-log needs"));
}
