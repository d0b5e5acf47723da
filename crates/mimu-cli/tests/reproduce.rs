//! `mimu reproduce --quick` end to end: the acceptance checks pass, results.json has the keys the
//! issue requires, and the same seed gives the same bytes in every file on 1 and 2 threads.
use std::path::{Path, PathBuf};
use std::process::Command;

fn run(out: &Path, threads: &str, seed: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_mimu"))
        .args([
            "reproduce",
            "--quick",
            "--seed",
            seed,
            "--threads",
            threads,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "mimu reproduce failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("report.md"));
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p: PathBuf| {
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn quick_reproduction_passes_its_checks_and_is_byte_identical_across_threads() {
    let base = std::env::temp_dir().join(format!("mimu-reproduce-{}", std::process::id()));
    let (a, b) = (base.join("t1"), base.join("t2"));
    run(&a, "1", "7");
    run(&b, "2", "7");
    let (fa, fb) = (files(&a), files(&b));
    let names: Vec<&str> = fa.iter().map(|f| f.0.as_str()).collect();
    for want in [
        "report.md",
        "results.json",
        "fig2_allan_sensor1.svg",
        "fig5_sine.svg",
        "fig6_turntable.svg",
        "fig7_turntable.svg",
        "fig8_allan_static.svg",
    ] {
        assert!(names.contains(&want), "{want} missing: {names:?}");
    }
    // Fig 5's two panels show the same series: each is named once, in the one key
    let fig5 = std::fs::read_to_string(a.join("fig5_sine.svg")).unwrap();
    for label in [
        "true rate",
        "N = 15",
        "N = 20",
        "N = 25",
        "N = 30",
        "N = 35",
        "N = 40",
    ] {
        let named = fig5.lines().filter(|l| l.trim() == label).count();
        assert_eq!(named, 1, "fig5_sine.svg names `{label}` {named} times");
    }
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x == y, "{} differs between 1 and 2 threads", x.0);
    }

    let r: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("results.json")).unwrap()).unwrap();
    // table4: {"x"|"y"|"z": {"sensors": [4], "fused", "predicted_fused", "paper_fused", "unit"}}
    for axis in ["x", "y", "z"] {
        let t = &r["table4"][axis];
        assert_eq!(t["sensors"].as_array().unwrap().len(), 4);
        assert_eq!(t["unit"], "deg/sqrt(s)");
        let fused = t["fused"].as_f64().unwrap();
        let pred = t["predicted_fused"].as_f64().unwrap();
        assert!(
            (fused / pred - 1.0).abs() < 0.05,
            "{axis}: fused {fused} vs predicted {pred}"
        );
        assert!(t["paper_fused"].as_f64().unwrap() > 0.0);
    }
    // fig5: [{"horizon", "attenuation_pct", "lag_ms", "tracking_error_dps", "paper_pct"}]
    let fig5 = r["fig5"].as_array().unwrap();
    assert_eq!(fig5.len(), 6);
    for row in fig5 {
        let n = row["horizon"].as_u64().unwrap() as f64;
        let x = std::f64::consts::PI * 0.5 / 200.0;
        let gain = ((n * x).sin() / (n * x.sin())).abs();
        let att = row["attenuation_pct"].as_f64().unwrap();
        assert!(
            (att - 100.0 * (1.0 - gain)).abs() < 0.02,
            "N = {n}: {att} %"
        );
        assert!((row["lag_ms"].as_f64().unwrap() - 1000.0 * (n - 1.0) / 400.0).abs() < 1.0);
        assert!(row["tracking_error_dps"].as_f64().unwrap() > 0.0);
        assert!(row.get("paper_pct").is_some());
    }
    assert_eq!(fig5[3]["paper_pct"].as_f64(), Some(0.95));
    assert!(fig5[5]["paper_pct"].is_null());
    // table3: [{"rate_dps", "sigma_m", "fused_sigma": {"10": ..}}]
    let t3 = r["table3"].as_array().unwrap();
    assert_eq!(t3.len(), 6);
    for row in t3 {
        assert!(row["rate_dps"].as_f64().unwrap() > 0.0 && row["sigma_m"].as_f64().unwrap() > 0.0);
        let fs = row["fused_sigma"].as_object().unwrap();
        assert_eq!(fs.len(), 7);
        assert!(fs["10"].as_f64().unwrap() > fs["40"].as_f64().unwrap());
    }
    assert!(
        r["checks"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["passed"] == true)
    );

    // Another seed gives other numbers.
    let c = base.join("s8");
    run(&c, "2", "8");
    assert!(
        std::fs::read(c.join("results.json")).unwrap()
            != std::fs::read(a.join("results.json")).unwrap()
    );
    std::fs::remove_dir_all(&base).ok();
}
