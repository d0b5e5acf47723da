//! Acceptance: every Stable32 / NIST SP 1065 table in tests/data/stable32 for the
//! deviations mimu implements, from phase input and from the same data as rate input:
//! values to 5e-5 relative, term counts exact, 68.3 % bounds to 1e-3 where the tables have them.
use std::path::PathBuf;

use mimu_allan::{Deviation, Options, Phase, TauGrid, analyze};

fn reference() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/stable32")
}

fn numbers(path: &PathBuf) -> Vec<f64> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(|l| l.parse::<f64>().unwrap_or_else(|e| panic!("{l}: {e}")))
        .collect()
}

struct Row {
    m: u64,
    n: u64,
    alpha: i32,
    lo: f64,
    sigma: f64,
    hi: f64,
}

fn table(name: &str) -> Vec<Row> {
    let path = reference().join("phasedat").join(name);
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|c| c.parse().unwrap()).collect();
            Row {
                m: v[0] as u64,
                n: v[2] as u64,
                alpha: v[3] as i32,
                lo: v[4],
                sigma: v[5],
                hi: v[6],
            }
        })
        .collect()
}

fn phase_dat() -> Vec<f64> {
    numbers(&reference().join("phasedat/PHASE.DAT"))
}

/// The same data as rates: y[i] = x[i+1] - x[i] (tau0 = 1 s).
fn phase_dat_as_rate() -> Vec<f64> {
    let x = phase_dat();
    x.windows(2).map(|w| w[1] - w[0]).collect()
}

fn check(dev: Deviation, file: &str, rate_input: bool) {
    let rows = table(file);
    let taus: Vec<f64> = rows.iter().map(|r| r.m as f64).collect();
    let phase = if rate_input {
        Phase::from_rate(phase_dat_as_rate(), 1.0).unwrap()
    } else {
        Phase::from_phase(phase_dat(), 1.0).unwrap()
    };
    let opts = Options {
        deviations: vec![dev],
        taus: TauGrid::Explicit(taus),
        confidence: 0.683,
    };
    let a = analyze(&phase, &opts).unwrap();
    let pts = &a.curves[0].points;
    assert_eq!(pts.len(), rows.len(), "{file}");
    for (p, r) in pts.iter().zip(&rows) {
        let what = format!("{file} (rate input {rate_input}) m={}", r.m);
        assert_eq!(p.m, r.m, "{what}");
        assert_eq!(p.n, r.n, "{what}: n");
        let rel = (p.dev - r.sigma).abs() / r.sigma;
        assert!(
            rel < 5e-5,
            "{what}: dev {} vs {} ({rel:.1e})",
            p.dev,
            r.sigma
        );
        if r.lo > 0.0 {
            assert_eq!(p.alpha, r.alpha, "{what}: noise type");
            let lo = (p.ci_low - r.lo).abs() / r.lo;
            let hi = (p.ci_high - r.hi).abs() / r.hi;
            assert!(
                lo < 1e-3 && hi < 1e-3,
                "{what}: bounds {} {} vs {} {}",
                p.ci_low,
                p.ci_high,
                r.lo,
                r.hi
            );
        }
    }
}

macro_rules! tables {
    ($($name:ident: $dev:expr, $file:expr;)*) => {$(
        #[test]
        fn $name() {
            check($dev, $file, false);
            check($dev, $file, true);
        }
    )*};
}

tables! {
    adev_all: Deviation::Adev, "phase_dat_adev.txt";
    adev_octave: Deviation::Adev, "phase_dat_adev_octave.txt";
    oadev_all: Deviation::Oadev, "phase_dat_oadev.txt";
    oadev_octave: Deviation::Oadev, "phase_dat_oadev_octave.txt";
    mdev_all: Deviation::Mdev, "phase_dat_mdev.txt";
    mdev_octave: Deviation::Mdev, "phase_dat_mdev_octave.txt";
    tdev_all: Deviation::Tdev, "phase_dat_tdev.txt";
    tdev_octave: Deviation::Tdev, "phase_dat_tdev_octave.txt";
    hdev_all: Deviation::Hdev, "phase_dat_hdev.txt";
    hdev_octave: Deviation::Hdev, "phase_dat_hdev_octave.txt";
    ohdev_all: Deviation::Ohdev, "phase_dat_ohdev.txt";
    ohdev_octave: Deviation::Ohdev, "phase_dat_ohdev_octave.txt";
    totdev_all: Deviation::Totdev, "phase_dat_totdev.txt";
    totdev_octave: Deviation::Totdev, "phase_dat_totdev_octave.txt";
}

/// The octave grid reproduces Stable32's own tau list (stop ratios included).
#[test]
fn octave_grid_is_stable32s() {
    let phase = Phase::from_phase(phase_dat(), 1.0).unwrap();
    for (dev, file) in [
        (Deviation::Adev, "phase_dat_adev_octave.txt"),
        (Deviation::Oadev, "phase_dat_oadev_octave.txt"),
        (Deviation::Hdev, "phase_dat_hdev_octave.txt"),
        (Deviation::Totdev, "phase_dat_totdev_octave.txt"),
    ] {
        let opts = Options {
            deviations: vec![dev],
            taus: TauGrid::Octave,
            confidence: 0.683,
        };
        let a = analyze(&phase, &opts).unwrap();
        let ms: Vec<u64> = a.curves[0].points.iter().map(|p| p.m).collect();
        let want: Vec<u64> = table(file).iter().map(|r| r.m).collect();
        assert_eq!(ms, want, "{file}");
    }
}

/// NBS14, 1000 points of fractional frequency (NIST SP 1065 p. 108), regenerated and read.
#[test]
fn nbs14_1000_point_set() {
    let file = numbers(&reference().join("nbs14/nbs14_1000_freq.txt"));
    let mut x = 1_234_567_890u64;
    let generated: Vec<f64> = (0..1000)
        .map(|_| {
            let y = x as f64 / 2_147_483_647.0;
            x = (16807 * x) % 2_147_483_647;
            y
        })
        .collect();
    assert_eq!(file.len(), 1000);
    for (a, b) in file.iter().zip(&generated) {
        assert!((a - b).abs() < 1e-12);
    }
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(reference().join("nbs14/nbs14_expected.json")).unwrap(),
    )
    .unwrap();
    let set = &json["nbs14_1000"];
    for (dev, key) in [
        (Deviation::Adev, "ADEV"),
        (Deviation::Oadev, "OADEV"),
        (Deviation::Mdev, "MDEV"),
        (Deviation::Tdev, "TDEV"),
        (Deviation::Hdev, "HDEV"),
        (Deviation::Ohdev, "OHDEV"),
        (Deviation::Totdev, "TOTDEV"),
    ] {
        let taus: Vec<f64> = set[key]["taus"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let want: Vec<f64> = set[key]["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let phase = Phase::from_rate(generated.clone(), 1.0).unwrap();
        let opts = Options {
            deviations: vec![dev],
            taus: TauGrid::Explicit(taus.clone()),
            confidence: 0.683,
        };
        let a = analyze(&phase, &opts).unwrap();
        for (p, w) in a.curves[0].points.iter().zip(&want) {
            let rel = (p.dev - w).abs() / w;
            assert!(
                rel < 5e-5,
                "{key} tau {}: {} vs {w} ({rel:.1e})",
                p.tau_s,
                p.dev
            );
        }
        assert_eq!(a.curves[0].points.len(), want.len(), "{key}");
    }
}
