//! One run of every experiment (`mimu reproduce`): the tables and figures of [`super::experiments`],
//! the acceptance checks against the theory, and the folder they are written to:
//! `report.md`, `results.json` and the figures (SVG). The same seed gives the same bytes in every
//! file, whatever the number of threads: the simulator's random numbers are counter-based and
//! nothing time- or thread-dependent is written.
use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::experiments::{self, AXES, Fig5Row, Plan, StaticRun, Table1, TurntableRow};
use super::{figures, report};
use crate::error::{Error, Result};

/// Acceptance tolerance: fused ARW against the inverse-variance prediction.
pub const ARW_TOLERANCE: f64 = 0.05;
/// Acceptance tolerance: Fig 5 attenuation against the moving-average gain, percentage points.
pub const ATTENUATION_TOLERANCE_PP: f64 = 0.02;

#[derive(Serialize)]
struct Table2Row {
    rate_dps: f64,
    sensors: [f64; experiments::N_IMUS],
    paper: [f64; experiments::N_IMUS],
    unit: &'static str,
}

#[derive(Serialize)]
struct Check {
    what: String,
    passed: bool,
}

#[derive(Serialize)]
struct Results<'a> {
    mimu_version: &'static str,
    plan: &'a Plan,
    checks: Vec<Check>,
    table1: &'a Table1,
    table2: Vec<Table2Row>,
    table3: &'a [TurntableRow],
    table4: &'a BTreeMap<&'static str, experiments::Table4Axis>,
    table5: &'a [experiments::Table5Row],
    moving_average_allan_factor: f64,
    calibration: &'a experiments::Calibration,
    fig5: &'a [Fig5Row],
    correlation: &'a [experiments::CorrelationRow],
    digitisation: &'a experiments::Digitisation,
}

/// Steps [`run`] reports through its `step` callback (one per experiment stage).
pub const STEPS: u64 = 4 + 1 + 5 + 2 + 6 + 1 + 3 + 1 + 1;

/// A measured value of a Table 4 row and its prediction.
type MeasuredPredicted = fn(&experiments::Table4Axis) -> (f64, f64);

/// The acceptance checks of the issue, from the results.
pub fn checks(st: &StaticRun, fig5: &[Fig5Row]) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    // (what, predicted by) per layer: the measured ARW within ARW_TOLERANCE of the theory
    let layers: [(&str, &str, MeasuredPredicted); 2] = [
        ("fused", "the inverse-variance prediction", |t| {
            (t.fused, t.predicted_fused)
        }),
        ("layer-1 (MMSE)", "(sum ARW_i^-2)^-1/2", |t| {
            (t.fused_layer1, t.predicted_layer1)
        }),
    ];
    for (what, theory, values) in layers {
        for a in AXES {
            let (measured, predicted) = values(&st.table4[a]);
            let e = measured / predicted - 1.0;
            out.push((
                format!(
                    "{what} ARW on {a} ({measured:.5} deg/sqrt(s)) within {:.0} % of {theory} ({predicted:.5}): {:+.2} %",
                    100.0 * ARW_TOLERANCE,
                    100.0 * e
                ),
                e.abs() <= ARW_TOLERANCE,
            ));
        }
    }
    for r in fig5 {
        let d = r.attenuation_pct - r.theory_pct;
        out.push((
            format!(
                "Fig 5 attenuation at N = {} ({:.4} %) within {} pp of the moving-average gain ({:.4} %): {:+.4} pp",
                r.horizon, r.attenuation_pct, ATTENUATION_TOLERANCE_PP, r.theory_pct, d
            ),
            d.abs() <= ATTENUATION_TOLERANCE_PP,
        ));
    }
    out
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| mimu_io::Error::io(path, e).into())
}

/// Runs every experiment of `plan` and writes the report, the results and the figures into
/// `out` (which must exist); `step` gets a message per stage ([`STEPS`] in all). Returns the
/// acceptance checks, each as (sentence, passed).
pub fn run(plan: &Plan, out: &Path, mut step: impl FnMut(&str)) -> Result<Vec<(String, bool)>> {
    let cfg = mimu_sim::ArrayConfig::paper();
    let t1 = experiments::table1(plan, &cfg, &mut step)?;
    let st = experiments::static_run(plan, &cfg, &t1, &mut step)?;
    let (tt, traces) = experiments::turntable(plan, &cfg, &st.calibration, &mut step)?;
    let (f5, sine_trace) = experiments::sine(plan, &cfg, &st.calibration, &mut step)?;
    let corr = experiments::correlation(plan, &cfg, &st.calibration, &mut step)?;
    let digit = experiments::digitisation(plan, &cfg, &mut step)?;
    step("writing the report and figures");

    let checks = checks(&st, &f5);
    let results = Results {
        mimu_version: env!("CARGO_PKG_VERSION"),
        plan,
        checks: checks
            .iter()
            .map(|(w, p)| Check {
                what: w.clone(),
                passed: *p,
            })
            .collect(),
        table1: &t1,
        table2: tt
            .iter()
            .map(|r| Table2Row {
                rate_dps: r.rate_dps,
                sensors: r.sensor_sigma,
                paper: r.paper_sensor_sigma,
                unit: "deg/s",
            })
            .collect(),
        table3: &tt,
        table4: &st.table4,
        table5: &st.table5,
        moving_average_allan_factor: st.moving_average_allan_factor,
        calibration: &st.calibration,
        fig5: &f5,
        correlation: &corr,
        digitisation: &digit,
    };
    write(
        &out.join("results.json"),
        serde_json::to_string_pretty(&results).map_err(|e| Error::invalid(e.to_string()))? + "\n",
    )?;
    let md = report::render(&report::Inputs {
        plan,
        table1: &t1,
        static_run: &st,
        turntable: &tt,
        fig5: &f5,
        correlation: &corr,
        digitisation: &digit,
        checks: &checks,
    });
    write(&out.join("report.md"), md)?;

    // Fig 2 through the shared root-Allan-variance plot: the curves of sensor 1 with their
    // slope lines (ARW read at tau = 1 s, RRW at tau = 3 s, eqs 25-26).
    let fig2: Vec<crate::plot::allan::AllanSeries> = t1
        .rows
        .iter()
        .filter(|r| r.sensor == 1)
        .zip(&t1.fig2)
        .map(|(r, c)| crate::plot::allan::AllanSeries {
            label: c.label.clone(),
            unit: "deg/s".into(),
            points: (0..c.tau_s.len())
                .map(|k| (c.tau_s[k], c.dev[k], c.lo[k], c.hi[k]))
                .collect(),
            arw: r.arw_slope.map(|v| (v, "deg/sqrt(s)".to_string())),
            rrw: r.rrw_slope.map(|v| (v, "deg/s/sqrt(s)".to_string())),
            bias: None,
            fit_taus_s: None,
        })
        .collect();
    crate::plot::allan::plot_allan(
        &out.join("fig2_allan_sensor1.svg"),
        &format!(
            "Fig 2: root Allan variance of sensor 1 (simulated {:.0} h static, {} Hz)",
            plan.table1_duration_s / 3600.0,
            plan.table1_rate_hz
        ),
        0.683,
        &fig2,
    )?;
    figures::fig5(&out.join("fig5_sine.svg"), &sine_trace)?;
    figures::turntable(
        &out.join("fig6_turntable.svg"),
        "Fig 6: constant-rate runs at 12, 24, 42 deg/s (z axis)",
        &traces.iter().take(3).collect::<Vec<_>>(),
    )?;
    figures::turntable(
        &out.join("fig7_turntable.svg"),
        "Fig 7: constant-rate runs at 60, 90, 150 deg/s (z axis)",
        &traces.iter().skip(3).collect::<Vec<_>>(),
    )?;
    figures::fig8(
        &out.join("fig8_allan_static.svg"),
        &st.fig8,
        &format!(
            "Fig 8: root Allan variance of the {:.1} h static run, sensors and fused (MMSE + UFIR, N = 30)",
            plan.static_duration_s / 3600.0
        ),
    )?;
    Ok(checks)
}
