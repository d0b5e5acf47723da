//! The paper's experiments on the simulated paper array: each function simulates, calibrates or
//! fuses, analyses, and returns its numbers next to the theory and the paper's.
use std::collections::BTreeMap;

use crate::error::{Error, Result};
use mimu_allan::{Deviation, Options, Phase, TauGrid, analyze_many, deviation_at, fit::TermUnits};
use mimu_core::calib::SensorCalib;
use mimu_core::chain::FusionChain;
use mimu_core::frame::Rotation;
use mimu_core::ufir::{PolyConfig, PolyUfir};
use mimu_sim::config::{PAPER_TABLE1_ARW_DEG_PER_SQRT_S, PAPER_TABLE1_RRW_DEG_PER_S_PER_SQRT_S};
use mimu_sim::{ArrayConfig, ArraySimulator, Block, ProfileSpec};
use serde::Serialize;

use super::paper;
use super::theory::{
    fit_sine, inverse_variance, mean_std, moving_average_allan_factor, moving_average_delay_s,
    moving_average_gain,
};

/// Axis names.
pub const AXES: [&str; 3] = ["x", "y", "z"];
/// Sensors in the paper's array.
pub const N_IMUS: usize = 4;
/// Filter capacity of the fusion chains (largest horizon used is 40).
const CAP: usize = 64;
/// The paper's horizon.
pub const PAPER_HORIZON: usize = 30;

/// Durations and rates of every experiment.
#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    /// Seed given by the user.
    pub seed: u64,
    /// `--quick`.
    pub quick: bool,
    /// Table 1 static run, s (paper: 24 h).
    pub table1_duration_s: f64,
    /// Table 1 sample rate, Hz (paper: 100 Hz).
    pub table1_rate_hz: f64,
    /// Table 4/5 static run, s (paper: 2 h), at the preset's 200 Hz.
    pub static_duration_s: f64,
    /// Each turntable run, s (paper: 5 min).
    pub turntable_duration_s: f64,
    /// The 0.5 Hz sine run, s.
    pub sine_duration_s: f64,
    /// Simulator threads (results do not depend on it).
    #[serde(skip)]
    pub threads: usize,
}

impl Plan {
    /// The paper's durations, or short ones for `--quick`.
    pub fn new(seed: u64, quick: bool, threads: usize) -> Plan {
        if quick {
            Plan {
                seed,
                quick,
                table1_duration_s: 4.0 * 3600.0,
                table1_rate_hz: 100.0,
                static_duration_s: 1800.0,
                turntable_duration_s: 60.0,
                sine_duration_s: 30.0,
                threads,
            }
        } else {
            Plan {
                seed,
                quick,
                table1_duration_s: 24.0 * 3600.0,
                table1_rate_hz: 100.0,
                static_duration_s: 2.0 * 3600.0,
                turntable_duration_s: 300.0,
                sine_duration_s: 60.0,
                threads,
            }
        }
    }

    /// An independent seed for experiment `id`.
    fn seed_for(&self, id: u64) -> u64 {
        mimu_sim::rng::stream_key(self.seed, id)
    }
}

/// An Allan deviation curve for the figures.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Label (`Gx1`, `fused x`, ...).
    pub label: String,
    /// tau, s.
    pub tau_s: Vec<f64>,
    /// Overlapping Allan deviation, deg/s.
    pub dev: Vec<f64>,
    /// Lower 68.3 % bound.
    pub lo: Vec<f64>,
    /// Upper 68.3 % bound.
    pub hi: Vec<f64>,
}

fn curve_of(label: String, a: &mimu_allan::Analysis) -> Curve {
    let pts = a
        .curve(Deviation::Oadev)
        .map(|c| c.points.clone())
        .unwrap_or_default();
    Curve {
        label,
        tau_s: pts.iter().map(|p| p.tau_s).collect(),
        dev: pts.iter().map(|p| p.dev).collect(),
        lo: pts.iter().map(|p| p.ci_low).collect(),
        hi: pts.iter().map(|p| p.ci_high).collect(),
    }
}

fn allan_options() -> Options {
    Options {
        deviations: vec![Deviation::Oadev],
        taus: TauGrid::PerDecade(10),
        confidence: 0.683,
    }
}

/// Runs a simulation to the end, handing each block to `f`.
fn simulate(
    cfg: &ArrayConfig,
    profile: &ProfileSpec,
    duration_s: f64,
    seed: u64,
    threads: usize,
    mut f: impl FnMut(&Block),
) -> Result<u64> {
    let mut sim = ArraySimulator::new(cfg, profile, duration_s, seed)?;
    let mut block = Block::default();
    while sim.fill_block(&mut block, 8192, threads)? > 0 {
        f(&block);
    }
    Ok((0..sim.imu_count()).map(|i| sim.saturated_samples(i)).sum())
}

/// One row of Table 1: a sensor axis, injected against recovered.
#[derive(Debug, Clone, Serialize)]
pub struct Table1Row {
    /// Sensor, 1-based.
    pub sensor: usize,
    /// Axis.
    pub axis: &'static str,
    /// Injected ARW (the paper's Table 1), deg/sqrt(s).
    pub injected_arw: f64,
    /// Injected ARW with the quantization noise added: `sqrt(N^2 + LSB^2 / (12 fs))`.
    pub expected_arw: f64,
    /// ARW from the paper's slope line at tau = 1 s.
    pub arw_slope: Option<f64>,
    /// Its 68.3 % interval.
    pub arw_slope_ci: [Option<f64>; 2],
    /// ARW from the weighted least-squares fit of the IEEE 952 model.
    pub arw_fit: Option<f64>,
    /// Injected RRW (the paper's Table 1), deg/s/sqrt(s).
    pub injected_rrw: f64,
    /// RRW from the paper's slope line at tau = 3 s.
    pub rrw_slope: Option<f64>,
    /// Its 68.3 % interval.
    pub rrw_slope_ci: [Option<f64>; 2],
    /// RRW from the weighted fit.
    pub rrw_fit: Option<f64>,
    /// Why the slope-line RRW is missing, if it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rrw_slope_reason: Option<String>,
}

/// Table 1 and the curves of sensor 1 (Fig 2).
#[derive(Debug, Clone, Serialize)]
pub struct Table1 {
    /// Rows, sensor-major.
    pub rows: Vec<Table1Row>,
    /// Allan curves of sensor 1's three axes.
    #[serde(skip)]
    pub fig2: Vec<Curve>,
    /// Saturated samples in the run.
    pub saturated_samples: u64,
}

/// Table 1: a long static run at 100 Hz, every channel through the Allan analysis.
pub fn table1(plan: &Plan, base: &ArrayConfig, mut progress: impl FnMut(&str)) -> Result<Table1> {
    let mut cfg = base.clone();
    cfg.rate_hz = plan.table1_rate_hz;
    let frames = (plan.table1_duration_s * cfg.rate_hz).round() as usize;
    let units = TermUnits::for_rate_unit("deg/s");
    let lsb = cfg.digitizer.lsb_dps();
    let mut rows = Vec::new();
    let mut fig2 = Vec::new();
    let mut saturated = 0;
    // One sensor per pass keeps three channels in memory instead of twelve; the counter-based
    // generator gives the same samples on every pass.
    for i in 0..N_IMUS {
        progress(&format!(
            "Table 1: static {:.0} h, sensor {}",
            plan.table1_duration_s / 3600.0,
            i + 1
        ));
        let mut cols: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(frames + 1));
        saturated += simulate(
            &cfg,
            &ProfileSpec::Static,
            plan.table1_duration_s,
            plan.seed_for(1),
            plan.threads,
            |b| {
                for f in 0..b.len() {
                    let g = b.gyro(f, i);
                    for a in 0..3 {
                        cols[a].push(g[a]);
                    }
                }
            },
        )?;
        let phases = cols
            .into_iter()
            .map(|c| Phase::from_rate(c, cfg.rate_hz))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| Error::from(e).context("Table 1 phase"))?;
        let analyses = analyze_many(&phases, &allan_options());
        for (a, an) in analyses.into_iter().enumerate() {
            let an =
                an.map_err(|e| Error::from(e).context(format!("Allan analysis of Gx{}", i + 1)))?;
            let pts = &an
                .curve(Deviation::Oadev)
                .ok_or_else(|| Error::invalid("no OADEV curve"))?
                .points;
            let slope = mimu_allan::fit::slope_lines(pts, &units);
            let fit = mimu_allan::fit::weighted_fit(pts, 0.683, &units);
            let injected_arw = PAPER_TABLE1_ARW_DEG_PER_SQRT_S[i][a];
            rows.push(Table1Row {
                sensor: i + 1,
                axis: AXES[a],
                injected_arw,
                expected_arw: (injected_arw.powi(2) + lsb * lsb / (12.0 * cfg.rate_hz)).sqrt(),
                arw_slope: slope.arw.value,
                arw_slope_ci: [slope.arw.ci_low, slope.arw.ci_high],
                arw_fit: fit.arw.value,
                injected_rrw: PAPER_TABLE1_RRW_DEG_PER_S_PER_SQRT_S[i][a],
                rrw_slope: slope.rrw.value,
                rrw_slope_ci: [slope.rrw.ci_low, slope.rrw.ci_high],
                rrw_fit: fit.rrw.value,
                rrw_slope_reason: slope.rrw.reason.clone(),
            });
            if i == 0 {
                fig2.push(curve_of(format!("G{}1", AXES[a]), &an));
            }
        }
    }
    Ok(Table1 {
        rows,
        fig2,
        saturated_samples: saturated,
    })
}

/// Bias and noise of each sensor, as `mimu calibrate` would write them.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// Bias per sensor and axis (mean of the static run), deg/s.
    pub bias_dps: [[f64; 3]; N_IMUS],
    /// ARW per sensor and axis (Table 1's slope-line value), deg/sqrt(s).
    pub arw_deg_per_sqrt_s: [[f64; 3]; N_IMUS],
}

impl Calibration {
    fn sensor_calib(&self, i: usize, rate_hz: f64) -> SensorCalib<f64> {
        SensorCalib {
            bias_dps: self.bias_dps[i],
            variance_dps2: self.arw_deg_per_sqrt_s[i]
                .map(|n| mimu_core::calib::sample_variance_from_arw(n, rate_hz)),
            rotation: Rotation::identity(),
        }
    }

    fn chain(
        &self,
        sensors: &[usize],
        horizon: usize,
        rate_hz: f64,
    ) -> Result<FusionChain<f64, N_IMUS, CAP>> {
        let calib: Vec<SensorCalib<f64>> = sensors
            .iter()
            .map(|&i| self.sensor_calib(i, rate_hz))
            .collect();
        FusionChain::new(
            &calib,
            PolyConfig {
                order: 1,
                horizon,
                shift: 0,
            },
        )
        .map_err(|e| Error::invalid(format!("fusion chain: {e}")))
    }
}

/// One axis of Table 4.
#[derive(Debug, Clone, Serialize)]
pub struct Table4Axis {
    /// ARW of each sensor, sigma(1 s) (eq 25), deg/sqrt(s).
    pub sensors: [f64; N_IMUS],
    /// ARW of the fused output after both layers (MMSE + UFIR, K = 1, N = 30).
    pub fused: f64,
    /// Inverse-variance prediction from the sensors' ARW, times the exact factor by which the
    /// 30-sample average lowers sigma(1 s) of white noise.
    pub predicted_fused: f64,
    /// The paper's fused ARW.
    pub paper_fused: f64,
    /// Unit of every ARW here.
    pub unit: &'static str,
    /// ARW after layer 1 only.
    pub fused_layer1: f64,
    /// Inverse-variance prediction for layer 1: `(sum ARW_i^-2)^(-1/2)`.
    pub predicted_layer1: f64,
    /// Improvement factors sensor ARW / fused ARW.
    pub improvement: [f64; N_IMUS],
    /// The paper's sensor ARWs.
    pub paper_sensors: [f64; N_IMUS],
    /// The paper's improvement factors.
    pub paper_improvement: [f64; N_IMUS],
}

/// One subset of Table 5.
#[derive(Debug, Clone, Serialize)]
pub struct Table5Row {
    /// The sensors, 1-based.
    pub sensors: Vec<usize>,
    /// Fused ARW (both layers) per axis, deg/sqrt(s).
    pub fused: [f64; 3],
    /// Prediction per axis (inverse variance x moving-average factor).
    pub predicted: [f64; 3],
    /// The paper's values.
    pub paper: [f64; 3],
}

/// Tables 4-5 and Fig 8.
#[derive(Debug, Clone, Serialize)]
pub struct StaticRun {
    /// Table 4 by axis.
    pub table4: BTreeMap<&'static str, Table4Axis>,
    /// Table 5.
    pub table5: Vec<Table5Row>,
    /// The moving-average factor on sigma(1 s) used in the predictions.
    pub moving_average_allan_factor: f64,
    /// The calibration (bias from this run, ARW from Table 1) used by every fusion.
    pub calibration: Calibration,
    /// Curves: per axis, four sensors then the fused output.
    #[serde(skip)]
    pub fig8: Vec<Vec<Curve>>,
}

fn sigma_at_1s(series: Vec<f64>, rate_hz: f64) -> Result<(f64, Phase)> {
    let p = Phase::from_rate(series, rate_hz).map_err(|e| Error::from(e).context("phase"))?;
    let (d, _) = deviation_at(
        p.samples(),
        p.tau0_s(),
        Deviation::Oadev,
        rate_hz.round() as u64,
    );
    Ok((d, p))
}

/// Tables 4-5 and Fig 8: a 2 h static run at 200 Hz, fused by every subset.
pub fn static_run(
    plan: &Plan,
    cfg: &ArrayConfig,
    table1: &Table1,
    mut progress: impl FnMut(&str),
) -> Result<StaticRun> {
    let fs = cfg.rate_hz;
    progress(&format!(
        "Tables 4-5: static {:.1} h",
        plan.static_duration_s / 3600.0
    ));
    let frames = (plan.static_duration_s * fs).round() as usize;
    let mut raw: Vec<Vec<[f64; 3]>> = (0..N_IMUS).map(|_| Vec::with_capacity(frames)).collect();
    simulate(
        cfg,
        &ProfileSpec::Static,
        plan.static_duration_s,
        plan.seed_for(2),
        plan.threads,
        |b| {
            for f in 0..b.len() {
                for (i, r) in raw.iter_mut().enumerate() {
                    r.push(b.gyro(f, i));
                }
            }
        },
    )?;
    let mut arw = [[0.0; 3]; N_IMUS];
    for row in &table1.rows {
        let a = AXES.iter().position(|x| *x == row.axis).unwrap_or(0);
        // The paper's R_i = ARW_i^2 from the 24 h run; the sample std stands in if the slope
        // line could not be read.
        arw[row.sensor - 1][a] = row.arw_slope.unwrap_or(row.expected_arw);
    }
    let mut bias = [[0.0; 3]; N_IMUS];
    for i in 0..N_IMUS {
        for a in 0..3 {
            bias[i][a] = raw[i].iter().map(|v| v[a]).sum::<f64>() / raw[i].len() as f64;
        }
    }
    let calibration = Calibration {
        bias_dps: bias,
        arw_deg_per_sqrt_s: arw,
    };
    // Sensors' ARW and curves.
    progress("Tables 4-5: Allan analysis of the sensors");
    let mut sensor_arw = [[0.0; 3]; N_IMUS];
    let mut sensor_phases = Vec::new();
    for i in 0..N_IMUS {
        for a in 0..3 {
            let (d, p) = sigma_at_1s(raw[i].iter().map(|v| v[a]).collect(), fs)?;
            sensor_arw[i][a] = d;
            sensor_phases.push(p);
        }
    }
    let skip = 64; // filter warm-up
    let factor = moving_average_allan_factor(PAPER_HORIZON, fs.round() as usize);
    let mut table5 = Vec::new();
    let mut full_fused_phases = Vec::new();
    let mut layer1 = [0.0; 3];
    for (s, subset) in paper::TABLE5_SUBSETS.iter().enumerate() {
        progress(&format!("Tables 4-5: fusing sensors {subset:?}"));
        let idx: Vec<usize> = subset.iter().map(|k| k - 1).collect();
        let mut chain = calibration.chain(&idx, PAPER_HORIZON, fs)?;
        let full = idx.len() == N_IMUS;
        let mut out: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(frames));
        let mut l1: [Vec<f64>; 3] =
            std::array::from_fn(|_| Vec::with_capacity(if full { frames } else { 0 }));
        let mut rates = vec![[0.0; 3]; idx.len()];
        let valid = vec![[true; 3]; idx.len()];
        for f in 0..frames {
            for (k, &i) in idx.iter().enumerate() {
                rates[k] = raw[i][f];
            }
            let o = chain
                .process_frame(&rates, &valid)
                .map_err(|e| Error::invalid(format!("fusion: {e}")))?;
            if f >= skip {
                for a in 0..3 {
                    out[a].push(o.rate_dps[a]);
                    if full {
                        l1[a].push(o.fused.rate[a]);
                    }
                }
            }
        }
        let mut fused = [0.0; 3];
        let mut predicted = [0.0; 3];
        for a in 0..3 {
            let (d, p) = sigma_at_1s(std::mem::take(&mut out[a]), fs)?;
            fused[a] = d;
            predicted[a] =
                inverse_variance(&idx.iter().map(|&i| sensor_arw[i][a]).collect::<Vec<_>>())
                    * factor;
            if full {
                full_fused_phases.push(p);
                layer1[a] = sigma_at_1s(std::mem::take(&mut l1[a]), fs)?.0;
            }
        }
        table5.push(Table5Row {
            sensors: subset.to_vec(),
            fused,
            predicted,
            paper: paper::TABLE5_ARW[s],
        });
    }
    drop(raw);
    let full = table5
        .last()
        .ok_or_else(|| Error::invalid("no full set"))?
        .clone();
    let mut table4 = BTreeMap::new();
    for a in 0..3 {
        let sensors: [f64; N_IMUS] = std::array::from_fn(|i| sensor_arw[i][a]);
        let pred_l1 = inverse_variance(&sensors);
        table4.insert(
            AXES[a],
            Table4Axis {
                sensors,
                fused: full.fused[a],
                predicted_fused: pred_l1 * factor,
                paper_fused: paper::TABLE4_FUSED_ARW[a],
                unit: "deg/sqrt(s)",
                fused_layer1: layer1[a],
                predicted_layer1: pred_l1,
                improvement: sensors.map(|s| s / full.fused[a]),
                paper_sensors: paper::TABLE4_SENSOR_ARW[a],
                paper_improvement: paper::TABLE4_IMPROVEMENT[a],
            },
        );
    }
    progress("Fig 8: Allan curves");
    let mut phases = sensor_phases;
    phases.extend(full_fused_phases);
    let analyses = analyze_many(&phases, &allan_options());
    let mut fig8 = vec![Vec::new(); 3];
    for (k, an) in analyses.iter().enumerate() {
        let an = an
            .as_ref()
            .map_err(|e| Error::invalid(format!("Allan analysis: {e}")))?;
        if k < 3 * N_IMUS {
            let (i, a) = (k / 3, k % 3);
            fig8[a].push(curve_of(format!("G{}{}", AXES[a], i + 1), an));
        } else {
            let a = k - 3 * N_IMUS;
            fig8[a].push(curve_of(
                format!("fused {} (N = {PAPER_HORIZON})", AXES[a]),
                an,
            ));
        }
    }
    Ok(StaticRun {
        table4,
        table5,
        moving_average_allan_factor: factor,
        calibration,
        fig8,
    })
}

/// One turntable rate of Tables 2-3.
#[derive(Debug, Clone, Serialize)]
pub struct TurntableRow {
    /// Turntable rate, deg/s (about z).
    pub rate_dps: f64,
    /// Std of each sensor's z rate, deg/s (Table 2).
    pub sensor_sigma: [f64; N_IMUS],
    /// The paper's Table 2 row.
    pub paper_sensor_sigma: [f64; N_IMUS],
    /// Mean of the four sensors' std, deg/s.
    pub sigma_m: f64,
    /// The paper's sigma_m.
    pub paper_sigma_m: f64,
    /// Std of the fused z rate (both layers) for each horizon N, deg/s.
    pub fused_sigma: BTreeMap<String, f64>,
    /// Prediction `(sum sigma_i^-2)^(-1/2) / sqrt(N)` (K = 1 noise power gain 1/N).
    pub predicted_fused_sigma: BTreeMap<String, f64>,
    /// The paper's Table 3 row (`null` where the text is garbled).
    pub paper_fused_sigma: Option<BTreeMap<String, f64>>,
    /// Mean fused z rate at N = 30 minus the turntable rate, deg/s.
    pub fused_mean_error_dps: f64,
    /// Saturated samples.
    pub saturated_samples: u64,
}

/// A decimated time series for Figs 6-7.
#[derive(Debug, Clone)]
pub struct Trace {
    /// Turntable rate, deg/s.
    pub rate_dps: f64,
    /// Times, s.
    pub t_s: Vec<f64>,
    /// Each sensor's z rate, bias-corrected, deg/s.
    pub sensors: Vec<Vec<f64>>,
    /// The fused z rate (N = 30), deg/s.
    pub fused: Vec<f64>,
}

/// Tables 2-3 and Figs 6-7: 5 min at each turntable rate, fused for N = 10..40.
pub fn turntable(
    plan: &Plan,
    cfg: &ArrayConfig,
    calib: &Calibration,
    mut progress: impl FnMut(&str),
) -> Result<(Vec<TurntableRow>, Vec<Trace>)> {
    let fs = cfg.rate_hz;
    let mut rows = Vec::new();
    let mut traces = Vec::new();
    for (r, &rate) in paper::TURNTABLE_RATES_DPS.iter().enumerate() {
        progress(&format!("Tables 2-3: turntable {rate} deg/s"));
        let frames = (plan.turntable_duration_s * fs).round() as usize;
        let mut raw: Vec<[[f64; 3]; N_IMUS]> = Vec::with_capacity(frames);
        let profile = ProfileSpec::ConstantRate {
            rate_dps: [0.0, 0.0, rate],
        };
        let saturated = simulate(
            cfg,
            &profile,
            plan.turntable_duration_s,
            plan.seed_for(10 + r as u64),
            plan.threads,
            |b| {
                for f in 0..b.len() {
                    raw.push(std::array::from_fn(|i| b.gyro(f, i)));
                }
            },
        )?;
        let sensor_sigma: [f64; N_IMUS] =
            std::array::from_fn(|i| mean_std(&raw.iter().map(|v| v[i][2]).collect::<Vec<_>>()).1);
        let sigma_m = sensor_sigma.iter().sum::<f64>() / N_IMUS as f64;
        let sigma_l1 = inverse_variance(&sensor_sigma);
        let mut fused_sigma = BTreeMap::new();
        let mut predicted = BTreeMap::new();
        let mut fused_mean_error_dps = 0.0;
        let all: Vec<usize> = (0..N_IMUS).collect();
        let step = (frames / 3000).max(1);
        let mut trace = Trace {
            rate_dps: rate,
            t_s: Vec::new(),
            sensors: vec![Vec::new(); N_IMUS],
            fused: Vec::new(),
        };
        for &n in &paper::TABLE3_HORIZONS {
            let mut chain = calib.chain(&all, n, fs)?;
            let mut z = Vec::with_capacity(frames);
            for (f, v) in raw.iter().enumerate() {
                let o = chain
                    .process_frame(v, &[[true; 3]; N_IMUS])
                    .map_err(|e| Error::invalid(format!("fusion: {e}")))?;
                if f + 1 >= n {
                    z.push(o.rate_dps[2]);
                }
                if n == PAPER_HORIZON && f % step == 0 && f + 1 >= n {
                    trace.t_s.push(f as f64 / fs);
                    trace.fused.push(o.rate_dps[2]);
                    for i in 0..N_IMUS {
                        trace.sensors[i].push(v[i][2] - calib.bias_dps[i][2]);
                    }
                }
            }
            let (mean, std) = mean_std(&z);
            if n == PAPER_HORIZON {
                fused_mean_error_dps = mean - rate;
            }
            fused_sigma.insert(n.to_string(), std);
            predicted.insert(n.to_string(), sigma_l1 / (n as f64).sqrt());
        }
        rows.push(TurntableRow {
            rate_dps: rate,
            sensor_sigma,
            paper_sensor_sigma: paper::TABLE2_SENSOR_STD_DPS[r],
            sigma_m,
            paper_sigma_m: paper::TABLE3_SIGMA_M_DPS[r],
            fused_sigma,
            predicted_fused_sigma: predicted,
            paper_fused_sigma: paper::TABLE3_FUSED_STD_DPS[r].map(|v| {
                paper::TABLE3_HORIZONS
                    .iter()
                    .zip(v)
                    .map(|(n, s)| (n.to_string(), s))
                    .collect()
            }),
            fused_mean_error_dps,
            saturated_samples: saturated,
        });
        traces.push(trace);
    }
    Ok((rows, traces))
}

/// One horizon of Fig 5.
#[derive(Debug, Clone, Serialize)]
pub struct Fig5Row {
    /// Horizon N.
    pub horizon: usize,
    /// Amplitude attenuation of the simulated array through both layers, %.
    pub attenuation_pct: f64,
    /// The moving-average gain's attenuation `100 (1 - |sin(pi f N/fs) / (N sin(pi f/fs))|)`, %.
    pub theory_pct: f64,
    /// Attenuation of the exact sine through the filter alone (what the paper did), %.
    pub filter_only_pct: f64,
    /// Output amplitude, deg/s.
    pub amplitude_dps: f64,
    /// Lag of the output behind the true rate, ms.
    pub lag_ms: f64,
    /// The moving average's group delay (N - 1) / (2 fs), ms.
    pub theory_lag_ms: f64,
    /// Amplitude of the error sinusoid (output - truth) at 0.5 Hz, deg/s.
    pub tracking_error_dps: f64,
    /// RMS of output - truth over the run, noise included, deg/s.
    pub rms_error_dps: f64,
    /// The paper's attenuation, %, where it gives one.
    pub paper_pct: Option<f64>,
}

/// A window of Fig 5's signals.
#[derive(Debug, Clone)]
pub struct SineTrace {
    /// Times, s.
    pub t_s: Vec<f64>,
    /// True rate, deg/s.
    pub truth: Vec<f64>,
    /// Fused output per horizon, deg/s.
    pub outputs: Vec<(usize, Vec<f64>)>,
}

/// Sine frequency of Fig 5, Hz.
pub const SINE_HZ: f64 = 0.5;
/// Sine amplitude of Fig 5, deg/s.
pub const SINE_DPS: f64 = 45.0;

/// Fig 5: a 0.5 Hz, 45 deg/s sine (about z) through the array and both layers, per horizon.
pub fn sine(
    plan: &Plan,
    cfg: &ArrayConfig,
    calib: &Calibration,
    mut progress: impl FnMut(&str),
) -> Result<(Vec<Fig5Row>, SineTrace)> {
    progress("Fig 5: 0.5 Hz, 45 deg/s sine");
    let fs = cfg.rate_hz;
    let profile = ProfileSpec::Sine {
        freq_hz: SINE_HZ,
        amplitude_dps: SINE_DPS,
        axis: [0.0, 0.0, 1.0],
        phase_deg: 0.0,
    };
    let mut raw: Vec<[[f64; 3]; N_IMUS]> = Vec::new();
    let mut truth = Vec::new();
    let mut t_s = Vec::new();
    simulate(
        cfg,
        &profile,
        plan.sine_duration_s,
        plan.seed_for(20),
        plan.threads,
        |b| {
            for f in 0..b.len() {
                raw.push(std::array::from_fn(|i| b.gyro(f, i)));
                truth.push(b.truth_dps[f][2]);
                t_s.push(b.t_s[f]);
            }
        },
    )?;
    // Fit over whole periods after the filters have filled: from 2 s to the end.
    let period_frames = (fs / SINE_HZ).round() as usize;
    let start = period_frames;
    let end = start + (raw.len() - start) / period_frames * period_frames;
    let (a_in, ph_in) = fit_sine(&t_s[start..end], &truth[start..end], SINE_HZ);
    let w = std::f64::consts::TAU * SINE_HZ;
    let (z0, z1) = (10.0 * fs, 14.0 * fs);
    let window = (z0.min(raw.len() as f64) as usize)..(z1.min(raw.len() as f64) as usize);
    let mut trace = SineTrace {
        t_s: t_s[window.clone()].to_vec(),
        truth: truth[window.clone()].to_vec(),
        outputs: Vec::new(),
    };
    let all: Vec<usize> = (0..N_IMUS).collect();
    let mut rows = Vec::new();
    for &n in &paper::FIG5_HORIZONS {
        let mut chain = calib.chain(&all, n, fs)?;
        let mut out = Vec::with_capacity(raw.len());
        for v in &raw {
            out.push(
                chain
                    .process_frame(v, &[[true; 3]; N_IMUS])
                    .map_err(|e| Error::invalid(format!("fusion: {e}")))?
                    .rate_dps[2],
            );
        }
        let (a_out, ph_out) = fit_sine(&t_s[start..end], &out[start..end], SINE_HZ);
        let mut filt = PolyUfir::<f64, CAP>::new(PolyConfig {
            order: 1,
            horizon: n,
            shift: 0,
        })
        .map_err(|e| Error::invalid(format!("filter: {e}")))?;
        let exact: Vec<f64> = t_s
            .iter()
            .map(|t| filt.push(SINE_DPS * (w * t).sin()))
            .collect();
        let (a_f, _) = fit_sine(&t_s[start..end], &exact[start..end], SINE_HZ);
        let err: Vec<f64> = (start..end).map(|k| out[k] - truth[k]).collect();
        let (a_err, _) = fit_sine(&t_s[start..end], &err, SINE_HZ);
        let rms = (err.iter().map(|e| e * e).sum::<f64>() / err.len() as f64).sqrt();
        rows.push(Fig5Row {
            horizon: n,
            attenuation_pct: 100.0 * (1.0 - a_out / a_in),
            theory_pct: 100.0 * (1.0 - moving_average_gain(n, SINE_HZ, fs)),
            filter_only_pct: 100.0 * (1.0 - a_f / SINE_DPS),
            amplitude_dps: a_out,
            lag_ms: 1000.0 * (ph_in - ph_out) / w,
            theory_lag_ms: 1000.0 * moving_average_delay_s(n, fs),
            tracking_error_dps: a_err,
            rms_error_dps: rms,
            paper_pct: paper::fig5_paper_pct(n),
        });
        trace.outputs.push((n, out[window.clone()].to_vec()));
    }
    Ok((rows, trace))
}

/// One correlation level of the extra experiment (not in the paper).
#[derive(Debug, Clone, Serialize)]
pub struct CorrelationRow {
    /// Correlation of the white noise between every pair of sensors.
    pub rho: f64,
    /// Per axis: mean of the four sensors' ARW, deg/sqrt(s).
    pub sensor_mean_arw: [f64; 3],
    /// Per axis: layer-1 ARW with the paper's diagonal (inverse-variance) fuser.
    pub diagonal_fused: [f64; 3],
    /// Per axis: its prediction `sqrt(w^T R w)` with the fuser's weights `w_i ~ 1/ARW_i^2` (from
    /// the calibration) and `R_ij = rho ARW_i ARW_j` (the sensors' ARW in this run).
    pub diagonal_predicted: [f64; 3],
    /// Per axis: layer-1 ARW with the joint (GLS) fuser that knows rho.
    pub gls_fused: [f64; 3],
    /// Per axis: its prediction `sqrt(w^T R w)` with the GLS weights `w ~ R^-1 1` from the
    /// calibration; `(1^T R^-1 1)^(-1/2)` when the calibration is exact.
    pub gls_predicted: [f64; 3],
}

/// Correlation levels of the extra experiment.
pub const CORRELATIONS: [f64; 3] = [0.0, 0.2, 0.5];

/// `R_ij = rho s_i s_j` (`R_ii = s_i^2`).
fn equal_correlation(s: &[f64], rho: f64) -> Vec<Vec<f64>> {
    (0..s.len())
        .map(|i| {
            (0..s.len())
                .map(|j| if i == j { 1.0 } else { rho } * s[i] * s[j])
                .collect()
        })
        .collect()
}

/// The fuser's weights: inverse variance `w_i ~ s_i^-2` (diagonal) or GLS `w ~ R^-1 1`.
fn fuser_weights(model: &[f64], rho: f64, gls: bool) -> Vec<f64> {
    let n = model.len();
    let u: Vec<f64> = if gls {
        // R^-1 1 through the core's Cholesky factorisation (R is symmetric positive definite)
        let r = equal_correlation(model, rho);
        let mut l = [[0.0f64; N_IMUS]; N_IMUS];
        for i in 0..n {
            l[i][..n].copy_from_slice(&r[i][..n]);
        }
        let mut u = vec![1.0; n];
        if mimu_core::linalg::cholesky_in_place(&mut l, n) {
            mimu_core::linalg::cholesky_solve(&l, n, &mut u);
        } else {
            u.fill(f64::NAN);
        }
        u
    } else {
        model.iter().map(|v| v.powi(-2)).collect()
    };
    let sum: f64 = u.iter().sum();
    u.iter().map(|v| v / sum).collect()
}

/// The noise level of the weighted sum: `sqrt(w^T R w)`.
fn combined_level(w: &[f64], actual: &[f64], rho: f64) -> f64 {
    let r = equal_correlation(actual, rho);
    let mut v = 0.0;
    for i in 0..w.len() {
        for j in 0..w.len() {
            v += w[i] * w[j] * r[i][j];
        }
    }
    v.sqrt()
}

/// Beyond the paper: static runs with correlated sensor noise, fused by the paper's diagonal
/// fuser and by the joint (GLS) fuser, against their predictions.
pub fn correlation(
    plan: &Plan,
    cfg: &ArrayConfig,
    calib: &Calibration,
    mut progress: impl FnMut(&str),
) -> Result<Vec<CorrelationRow>> {
    let fs = cfg.rate_hz;
    let duration_s = plan.static_duration_s / 4.0;
    let mut rows = Vec::new();
    for (k, &rho) in CORRELATIONS.iter().enumerate() {
        progress(&format!("correlated sensors: rho = {rho}"));
        let mut c = cfg.clone();
        c.correlation = Some(
            (0..N_IMUS)
                .map(|i| {
                    (0..N_IMUS)
                        .map(|j| if i == j { 1.0 } else { rho })
                        .collect()
                })
                .collect(),
        );
        let mut raw: Vec<[[f64; 3]; N_IMUS]> = Vec::new();
        simulate(
            &c,
            &ProfileSpec::Static,
            duration_s,
            plan.seed_for(30 + k as u64),
            plan.threads,
            |b| {
                for f in 0..b.len() {
                    raw.push(std::array::from_fn(|i| b.gyro(f, i)));
                }
            },
        )?;
        let all: Vec<usize> = (0..N_IMUS).collect();
        let mut diag = calib.chain(&all, PAPER_HORIZON, fs)?;
        let std: Vec<[f64; 3]> = (0..N_IMUS)
            .map(|i| calib.arw_deg_per_sqrt_s[i].map(|n| n * fs.sqrt()))
            .collect();
        let joint = mimu_core::fuse::JointFuser::<f64, N_IMUS>::from_std_correlation(&std, rho)
            .map_err(|e| Error::invalid(format!("joint fuser: {e}")))?;
        let sensors: Vec<SensorCalib<f64>> =
            all.iter().map(|&i| calib.sensor_calib(i, fs)).collect();
        let mut gls = FusionChain::<f64, N_IMUS, CAP>::with_fuser(
            &sensors,
            mimu_core::chain::ChainFuser::Joint(joint),
            PolyConfig {
                order: 1,
                horizon: PAPER_HORIZON,
                shift: 0,
            },
        )
        .map_err(|e| Error::invalid(format!("fusion chain: {e}")))?;
        let mut d_out: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(raw.len()));
        let mut g_out: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(raw.len()));
        let mut s_out: Vec<[Vec<f64>; 3]> = (0..N_IMUS)
            .map(|_| std::array::from_fn(|_| Vec::new()))
            .collect();
        for v in &raw {
            let valid = [[true; 3]; N_IMUS];
            let d = diag
                .process_frame(v, &valid)
                .map_err(|e| Error::invalid(format!("fusion: {e}")))?;
            let g = gls
                .process_frame(v, &valid)
                .map_err(|e| Error::invalid(format!("fusion: {e}")))?;
            for a in 0..3 {
                d_out[a].push(d.fused.rate[a]);
                g_out[a].push(g.fused.rate[a]);
                for i in 0..N_IMUS {
                    s_out[i][a].push(v[i][a]);
                }
            }
        }
        drop(raw);
        let mut row = CorrelationRow {
            rho,
            sensor_mean_arw: [0.0; 3],
            diagonal_fused: [0.0; 3],
            diagonal_predicted: [0.0; 3],
            gls_fused: [0.0; 3],
            gls_predicted: [0.0; 3],
        };
        for a in 0..3 {
            let mut arw = Vec::with_capacity(N_IMUS);
            for s in s_out.iter_mut() {
                arw.push(sigma_at_1s(std::mem::take(&mut s[a]), fs)?.0);
            }
            row.sensor_mean_arw[a] = arw.iter().sum::<f64>() / N_IMUS as f64;
            row.diagonal_fused[a] = sigma_at_1s(std::mem::take(&mut d_out[a]), fs)?.0;
            row.gls_fused[a] = sigma_at_1s(std::mem::take(&mut g_out[a]), fs)?.0;
            let model: Vec<f64> = (0..N_IMUS)
                .map(|i| calib.arw_deg_per_sqrt_s[i][a])
                .collect();
            row.diagonal_predicted[a] =
                combined_level(&fuser_weights(&model, rho, false), &arw, rho);
            row.gls_predicted[a] = combined_level(&fuser_weights(&model, rho, true), &arw, rho);
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Where digitisation shows: saturation on a sine beyond the range, quantization in the noise.
#[derive(Debug, Clone, Serialize)]
pub struct Digitisation {
    /// Peak of the over-range sine (1 Hz, about z), deg/s.
    pub sine_peak_dps: f64,
    /// Largest and smallest reportable rate: `32767 / 16.4` and `-32768 / 16.4`, deg/s.
    pub reportable_dps: [f64; 2],
    /// Fraction of saturated samples per sensor.
    pub saturated_fraction: [f64; N_IMUS],
    /// Expected fraction per sensor: the samples whose true rate (at the sensor's sampling time)
    /// lies beyond the reportable rates, to within half an LSB.
    pub expected_fraction: [f64; N_IMUS],
    /// The continuous-time fraction `1 - (asin(top/A) + asin(-bottom/A)) / pi`.
    pub continuous_fraction: f64,
    /// The LSB, deg/s.
    pub lsb_dps: f64,
    /// Per sensor (z): std of output - true rate on the static-sine part, deg/s.
    pub noise_std_dps: [f64; N_IMUS],
    /// Expected: `sqrt((ARW sqrt(fs))^2 + LSB^2 / 12)`.
    pub expected_noise_std_dps: [f64; N_IMUS],
}

/// Saturation of a 1 Hz sine that peaks beyond the range, and the quantization noise.
pub fn digitisation(
    plan: &Plan,
    cfg: &ArrayConfig,
    mut progress: impl FnMut(&str),
) -> Result<Digitisation> {
    progress("digitisation: over-range sine");
    let peak = 2100.0;
    let d = cfg.digitizer;
    let lsb = d.lsb_dps();
    let top = d.apply(f64::INFINITY).0;
    let bottom = d.apply(f64::NEG_INFINITY).0;
    let profile = ProfileSpec::Sine {
        freq_hz: 1.0,
        amplitude_dps: peak,
        axis: [0.0, 0.0, 1.0],
        phase_deg: 0.0,
    };
    let mut sat = [0u64; N_IMUS];
    let mut beyond = [0u64; N_IMUS];
    let mut frames = 0u64;
    let mut err: Vec<Vec<f64>> = vec![Vec::new(); N_IMUS];
    let duration_s = plan.sine_duration_s;
    simulate(
        cfg,
        &profile,
        duration_s,
        plan.seed_for(40),
        plan.threads,
        |b| {
            for f in 0..b.len() {
                frames += 1;
                let truth = b.truth_dps[f][2];
                for i in 0..N_IMUS {
                    let z = b.gyro(f, i)[2];
                    let w_i = peak * (std::f64::consts::TAU * (b.t_s[f] + cfg.imu[i].skew_s)).sin()
                        + cfg.imu[i].bias_dps[2];
                    if w_i >= top - 0.5 * lsb || w_i <= bottom + 0.5 * lsb {
                        beyond[i] += 1;
                    }
                    if z >= top || z <= bottom {
                        sat[i] += 1;
                    } else if truth.abs() < 1500.0 {
                        // Away from the range, and after removing the truth at the sensor's skewed
                        // sampling time, what is left is the noise.
                        let t = b.t_s[f] + cfg.imu[i].skew_s;
                        let w = peak * (std::f64::consts::TAU * t).sin();
                        err[i].push(z - w - cfg.imu[i].bias_dps[2]);
                    }
                }
            }
        },
    )?;
    let fs = cfg.rate_hz;
    let asin = |r: f64| r.clamp(-1.0, 1.0).asin();
    // Beyond +top for a fraction 1/2 - asin(top/A)/pi of the time, beyond bottom likewise.
    let expected = (0.5 - asin(top / peak) / std::f64::consts::PI)
        + (0.5 - asin(-bottom / peak) / std::f64::consts::PI);
    Ok(Digitisation {
        sine_peak_dps: peak,
        reportable_dps: [top, bottom],
        saturated_fraction: std::array::from_fn(|i| sat[i] as f64 / frames as f64),
        expected_fraction: std::array::from_fn(|i| beyond[i] as f64 / frames as f64),
        continuous_fraction: expected,
        lsb_dps: lsb,
        noise_std_dps: std::array::from_fn(|i| mean_std(&err[i]).1),
        expected_noise_std_dps: std::array::from_fn(|i| {
            ((PAPER_TABLE1_ARW_DEG_PER_SQRT_S[i][2] * fs.sqrt()).powi(2) + lsb * lsb / 12.0).sqrt()
        }),
    })
}
