//! `mimu reproduce`: re-runs the paper's experiments (Tables 1-5, Figs 2, 5-8) on the simulated
//! paper array and writes `report.md`, `results.json` and the figures (SVG) into one folder.
//!
//! The same seed gives the same bytes in every file, whatever the number of threads: the
//! simulator's random numbers are counter-based and nothing time- or thread-dependent is written.
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use mimu::reproduce::experiments::{self, AXES, Fig5Row, Plan, StaticRun, Table1, TurntableRow};
use mimu::reproduce::{figures, report};

/// Arguments of `mimu reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output folder (created if missing).
    #[arg(long, default_value = "mimu-reproduce")]
    pub out: PathBuf,
    /// Seed of the simulation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Short runs (under a minute on two cores) instead of the paper's durations.
    #[arg(long)]
    pub quick: bool,
    /// Simulator threads (the results do not depend on it); default: all cores.
    #[arg(long)]
    pub threads: Option<usize>,
}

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

struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    fn new(steps: u64) -> Progress {
        if !std::io::stderr().is_terminal() {
            return Progress(None);
        }
        let pb = indicatif::ProgressBar::new(steps);
        pb.set_style(
            indicatif::ProgressStyle::with_template("{elapsed_precise} {bar:30} {pos}/{len} {msg}")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Progress(Some(pb))
    }

    fn step(&self, msg: &str) {
        match &self.0 {
            Some(pb) => {
                pb.inc(1);
                pb.set_message(msg.to_string());
            }
            None => eprintln!("mimu reproduce: {msg}"),
        }
    }
}

/// The acceptance checks of the issue, from the results.
fn checks(st: &StaticRun, fig5: &[Fig5Row]) -> Vec<(String, bool)> {
    let mut out = Vec::new();
    for a in AXES {
        let t = &st.table4[a];
        let e = t.fused / t.predicted_fused - 1.0;
        out.push((
            format!(
                "fused ARW on {a} ({:.5} deg/sqrt(s)) within {:.0} % of the inverse-variance prediction ({:.5}): {:+.2} %",
                t.fused,
                100.0 * ARW_TOLERANCE,
                t.predicted_fused,
                100.0 * e
            ),
            e.abs() <= ARW_TOLERANCE,
        ));
    }
    for a in AXES {
        let t = &st.table4[a];
        let e = t.fused_layer1 / t.predicted_layer1 - 1.0;
        out.push((
            format!(
                "layer-1 (MMSE) ARW on {a} ({:.5} deg/sqrt(s)) within {:.0} % of (sum ARW_i^-2)^-1/2 ({:.5}): {:+.2} %",
                t.fused_layer1,
                100.0 * ARW_TOLERANCE,
                t.predicted_layer1,
                100.0 * e
            ),
            e.abs() <= ARW_TOLERANCE,
        ));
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

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> anyhow::Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("cannot write {}", path.display()))
}

/// Runs `mimu reproduce`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let threads = args
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let plan = Plan::new(args.seed, args.quick, threads);
    let cfg = mimu_sim::ArrayConfig::paper();
    let progress = Progress::new(4 + 1 + 5 + 2 + 6 + 1 + 3 + 1 + 1);
    let step = |m: &str| progress.step(m);

    let t1 = experiments::table1(&plan, &cfg, step)?;
    let st = experiments::static_run(&plan, &cfg, &t1, step)?;
    let (tt, traces) = experiments::turntable(&plan, &cfg, &st.calibration, step)?;
    let (f5, sine_trace) = experiments::sine(&plan, &cfg, &st.calibration, step)?;
    let corr = experiments::correlation(&plan, &cfg, &st.calibration, step)?;
    let digit = experiments::digitisation(&plan, &cfg, step)?;
    step("writing the report and figures");

    let checks = checks(&st, &f5);
    let results = Results {
        mimu_version: env!("CARGO_PKG_VERSION"),
        plan: &plan,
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
    let out = &args.out;
    write(
        &out.join("results.json"),
        serde_json::to_string_pretty(&results)? + "\n",
    )?;
    let md = report::render(&report::Inputs {
        plan: &plan,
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
    let fig2: Vec<mimu::plot::allan::AllanSeries> = t1
        .rows
        .iter()
        .filter(|r| r.sensor == 1)
        .zip(&t1.fig2)
        .map(|(r, c)| mimu::plot::allan::AllanSeries {
            label: c.label.clone(),
            unit: "deg/s".into(),
            points: (0..c.tau_s.len())
                .map(|k| (c.tau_s[k], c.dev[k], c.lo[k], c.hi[k]))
                .collect(),
            arw: r.arw_slope.map(|v| (v, "deg/sqrt(s)".to_string())),
            rrw: r.rrw_slope.map(|v| (v, "deg/s/sqrt(s)".to_string())),
            bias: None,
        })
        .collect();
    mimu::plot::allan::plot_allan(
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
    if let Some(pb) = &progress.0 {
        pb.finish_and_clear();
    }
    let failed = checks.iter().filter(|c| !c.1).count();
    eprintln!("report: {}", out.join("report.md").display());
    eprintln!(
        "results: {} (figures beside it)",
        out.join("results.json").display()
    );
    if failed > 0 {
        eprintln!("error: {failed} acceptance check(s) failed, see the report");
        return Ok(ExitCode::from(1));
    }
    eprintln!("all {} acceptance checks passed", checks.len());
    Ok(ExitCode::SUCCESS)
}
