//! `mimu horizon`: what each UFIR horizon N costs and buys, and three ways to choose it
//! (`mimu_core::horizon`, DESIGN.md "Choosing the horizon N_opt"). Thin over the core.
//!
//! Noise statistics come from a calibration (fused `R_t` from the ARWs, fused RRW from the RRWs
//! with the same inverse-variance weights) or from a static log (the Allan deviation of the
//! fused static rate, read by the paper's slope lines). Figures are per axis and then combined as
//! the RMS over the three axes. Everything is in deg/s.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_core::horizon::{
    Candidate, Scenario, allan_minimum_tau_s, amplitude_rule, candidate, noise_optimum_k1,
    noise_rule, residual_rule,
};
use mimu_core::ufir::PolyConfig;
use serde_json::{Value, json};

use super::paths::{Named, check_outputs, some};
use mimu::horizon_noise::{Noise, from_calib, from_static, fuse_series, load};

/// Arguments of `mimu horizon`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Sample rate of the filter, Hz.
    #[arg(long)]
    pub rate: f64,
    /// Calibration (TOML) giving the noise: ARW per IMU and axis, RRW if present.
    #[arg(long, conflicts_with = "static_log")]
    pub calib: Option<PathBuf>,
    /// A static log giving the noise instead: Allan deviation of its fused rate.
    #[arg(long = "static", value_name = "LOG")]
    pub static_log: Option<PathBuf>,
    /// Frequency F of the expected input sine, Hz.
    #[arg(long, requires = "amplitude")]
    pub freq: Option<f64>,
    /// Amplitude A of the expected input sine, deg/s.
    #[arg(long, requires = "freq")]
    pub amplitude: Option<f64>,
    /// The amplitude rule's bound on the attenuation at F, percent.
    #[arg(long, default_value_t = 1.0)]
    pub max_attenuation: f64,
    /// A dynamic log for the data-driven residual rule (fused with the calibration's or the
    /// static log's biases and weights).
    #[arg(long)]
    pub data: Option<PathBuf>,
    /// K, the number of states of the UFIR model (1 = random walk, 2 = ramp, 3).
    #[arg(long, default_value_t = 1)]
    pub order: usize,
    /// Shortest horizon in the table (default K + 1).
    #[arg(long)]
    pub min_horizon: Option<usize>,
    /// Longest horizon in the table, samples.
    #[arg(long, default_value_t = 200)]
    pub max_horizon: usize,
    /// Write the table and the choices as JSON to this file, `-` for stdout (then no table).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write a figure in the style of the paper's Fig 5 (SVG or PNG by extension).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, |x| json!(x))
}

fn fmt(v: Option<f64>, prec: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.prec$}"))
}

/// Runs `mimu horizon`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let inputs: Vec<Named> = [
        some("--calib", &args.calib),
        some("--static", &args.static_log),
        some("--data", &args.data),
    ]
    .into_iter()
    .flatten()
    .collect();
    let outputs: Vec<Named> = [some("--json", &args.json), some("--plot", &args.plot)]
        .into_iter()
        .flatten()
        .collect();
    check_outputs(&inputs, &outputs)?;
    if !(args.rate.is_finite() && args.rate > 0.0) {
        bail!("--rate {} Hz must be positive", args.rate);
    }
    if !(1..=3).contains(&args.order) {
        bail!("--order {} must be 1, 2 or 3", args.order);
    }
    let min_n = args
        .min_horizon
        .unwrap_or(args.order + 1)
        .max(args.order + 1);
    if args.max_horizon < min_n {
        bail!(
            "--max-horizon {} is below the shortest horizon {min_n}",
            args.max_horizon
        );
    }
    if let Some(f) = args.freq
        && !(f.is_finite() && f > 0.0 && f < args.rate / 2.0)
    {
        bail!("--freq {f} Hz must be in (0, rate/2)");
    }
    let noise = match (&args.calib, &args.static_log) {
        (Some(c), _) => Some(from_calib(c, args.rate)?),
        (None, Some(s)) => Some(from_static(s, args.rate)?),
        (None, None) => None,
    };
    let mean3 = |v: [f64; 3]| v.iter().sum::<f64>() / 3.0;
    let scenario = Scenario {
        rate_hz: args.rate,
        freq_hz: args.freq,
        amplitude_dps: args.amplitude.unwrap_or(0.0),
        fused_variance_dps2: noise.as_ref().map(|n| mean3(n.sigma_v2)),
        walk_variance_dps2: noise.as_ref().and_then(|n| n.sigma_w2.map(mean3)),
    };
    let horizons: Vec<usize> = (min_n..=args.max_horizon).collect();
    let cands: Vec<Candidate> = horizons
        .iter()
        .map(|&n| {
            candidate(
                &PolyConfig {
                    order: args.order,
                    horizon: n,
                    shift: 0,
                },
                &scenario,
            )
        })
        .collect::<Result<_, _>>()
        .map_err(|e| anyhow::anyhow!("{e}"))?;

    let amp = amplitude_rule(&cands, args.max_attenuation);
    let noise_n = match (&scenario.fused_variance_dps2, &scenario.walk_variance_dps2) {
        (Some(v), Some(w)) => noise_rule(&cands, *v, *w),
        _ => None,
    };
    let closed = (args.order == 1)
        .then(|| {
            scenario
                .fused_variance_dps2
                .zip(scenario.walk_variance_dps2)
        })
        .flatten()
        .map(|(v, w)| noise_optimum_k1(v, w));
    let allan_tau = noise.as_ref().and_then(|n| {
        n.rrw.map(|r| {
            (0..3)
                .map(|a| allan_minimum_tau_s(n.arw[a], r[a]))
                .collect::<Vec<_>>()
        })
    });
    let residual = match (&args.data, &noise) {
        (Some(path), Some(nz)) => {
            let log = load(path)?;
            if nz.fuse.bias.len() != log.imu_count {
                bail!(
                    "{}: {} IMUs, but the noise source has {}",
                    path.display(),
                    log.imu_count,
                    nz.fuse.bias.len()
                );
            }
            let fused = fuse_series(&log, &nz.fuse);
            let ch: Vec<(&[f64], f64)> = (0..3).map(|a| (&fused[a][..], nz.sigma_v2[a])).collect();
            residual_rule(&ch, args.order, &horizons).map_err(|e| anyhow::anyhow!("{e}"))?
        }
        (Some(_), None) => bail!("--data needs --calib or --static for sigma_v^2 (R_t)"),
        _ => None,
    };

    let why_amp = match (args.freq, amp) {
        (None, _) => "not applicable: needs --freq and --amplitude".to_string(),
        (Some(f), Some(_)) => format!(
            "largest N whose amplitude error |attenuation| at {f} Hz stays within {} % (every shorter one does too)",
            args.max_attenuation
        ),
        (Some(_), None) => format!(
            "no horizon keeps the attenuation within {} %",
            args.max_attenuation
        ),
    };
    let why_noise = match (&noise, noise_n) {
        (None, _) => "not applicable: needs --calib or --static".to_string(),
        (Some(_), None) => "not applicable: no rate random walk (RRW) known, so nothing balances the white noise and the longest horizon always wins".to_string(),
        (Some(_), Some(n)) => format!(
            "minimum of sigma_v^2 NPG(N) + sigma_w^2 sum c_l^2 (sigma_v = ARW sqrt(fs), sigma_w = RRW / sqrt(fs)){}{}",
            if n == args.max_horizon { " at the table's edge (raise --max-horizon)" } else { "" },
            match (closed, &allan_tau) {
                (Some(c), Some(t)) => format!(
                    "; K = 1 closed form sqrt(3 sigma_v^2/sigma_w^2 + 1/2) = {c:.1}, the Allan minimum tau = sqrt(3) ARW/RRW = {:.3} / {:.3} / {:.3} s (x/y/z)",
                    t[0], t[1], t[2]
                ),
                _ => String::new(),
            }
        ),
    };
    let why_res = match (&args.data, residual) {
        (None, _) => "not applicable: needs --data".to_string(),
        (Some(p), Some((_, m))) => format!(
            "minimum over N of V^2(N) - sigma_v^2 + 2 sigma_v^2 NPG(N) on the fused {} (summed MSE estimate {m:.4e} (deg/s)^2 over x/y/z)",
            p.display()
        ),
        (Some(_), None) => format!(
            "not applicable: --data is shorter than N = {}",
            args.max_horizon
        ),
    };

    let candidates_json: Vec<Value> = cands
        .iter()
        .map(|c| {
            json!({
                "horizon": c.horizon,
                "attenuation_pct": opt(c.attenuation_pct),
                "lag_ms": c.lag_ms,
                "tracking_error": opt(c.tracking_error_dps),
                "noise_std": opt(c.noise_std_dps),
                "rms_error": opt(c.rms_error_dps),
                "npg": c.npg,
            })
        })
        .collect();
    let doc = json!({
        "rate_hz": args.rate,
        "order": args.order,
        "freq_hz": opt(args.freq),
        "amplitude_dps": opt(args.amplitude),
        "max_attenuation_pct": args.max_attenuation,
        "units": {
            "attenuation_pct": "%", "lag_ms": "ms", "tracking_error": "deg/s (amplitude)",
            "noise_std": "deg/s (RMS over axes)", "rms_error": "deg/s (RMS over axes)"
        },
        "noise": noise.as_ref().map(|n| json!({
            "source": n.source,
            "fused_arw_deg_per_sqrt_s": n.arw,
            "fused_rrw_dps_per_sqrt_s": n.rrw,
            "sigma_v2_dps2": n.sigma_v2,
            "sigma_w2_dps2": n.sigma_w2,
        })),
        "candidates": candidates_json,
        "chosen": {
            "amplitude_rule": amp,
            "noise_rule": noise_n,
            "residual_rule": residual.map(|r| r.0),
        },
        "explanation": {
            "amplitude_rule": why_amp,
            "noise_rule": why_noise,
            "residual_rule": why_res,
        },
        "noise_rule_closed_form_k1": opt(closed),
        "allan_minimum_tau_s": allan_tau,
    });

    if let Some(p) = &args.plot {
        mimu::plot::horizon::write(
            p,
            &mimu::plot::horizon::HorizonFigure {
                rate_hz: args.rate,
                order: args.order,
                freq_hz: args.freq,
                amplitude_dps: args.amplitude.unwrap_or(0.0),
                candidates: cands.clone(),
                chosen: [
                    ("amplitude rule", amp),
                    ("noise rule", noise_n),
                    ("residual rule", residual.map(|r| r.0)),
                ],
            },
        )?;
    }

    let to_stdout = args.json.as_deref().is_some_and(|p| p.as_os_str() == "-");
    if let Some(p) = &args.json
        && !to_stdout
    {
        std::fs::write(p, serde_json::to_string_pretty(&doc)? + "\n")
            .with_context(|| p.display().to_string())?;
    }
    let mut out = std::io::stdout().lock();
    let r = if to_stdout {
        writeln!(out, "{}", serde_json::to_string_pretty(&doc)?)
    } else {
        print_table(
            &mut out,
            &args,
            &cands,
            noise.as_ref(),
            [amp, noise_n, residual.map(|r| r.0)],
            [&why_amp, &why_noise, &why_res],
        )
    };
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(ExitCode::SUCCESS),
        r => {
            r?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn print_table(
    out: &mut impl Write,
    args: &Args,
    cands: &[Candidate],
    noise: Option<&Noise>,
    chosen: [Option<usize>; 3],
    why: [&str; 3],
) -> std::io::Result<()> {
    writeln!(
        out,
        "UFIR horizons, K = {} at {} Hz{}",
        args.order,
        args.rate,
        match (args.freq, args.amplitude) {
            (Some(f), Some(a)) => format!(", input {a} deg/s at {f} Hz"),
            _ => String::new(),
        }
    )?;
    if let Some(n) = noise {
        writeln!(
            out,
            "noise from {}: fused ARW {:.5} / {:.5} / {:.5} deg/sqrt(s) (x/y/z), fused RRW {}",
            n.source,
            n.arw[0],
            n.arw[1],
            n.arw[2],
            n.rrw.map_or("unknown".into(), |r| format!(
                "{:.3e} / {:.3e} / {:.3e} deg/s/sqrt(s)",
                r[0], r[1], r[2]
            ))
        )?;
    }
    writeln!(
        out,
        "{:>5} {:>12} {:>9} {:>16} {:>13} {:>13}",
        "N", "attenuation", "lag", "tracking error", "noise std", "RMS error"
    )?;
    writeln!(
        out,
        "{:>5} {:>12} {:>9} {:>16} {:>13} {:>13}",
        "", "[%]", "[ms]", "[deg/s ampl.]", "[deg/s]", "[deg/s]"
    )?;
    for c in cands {
        let mark: String = ["A", "S", "R"]
            .iter()
            .zip(chosen)
            .filter(|(_, n)| *n == Some(c.horizon))
            .map(|(m, _)| *m)
            .collect();
        writeln!(
            out,
            "{:>5} {:>12} {:>9.2} {:>16} {:>13} {:>13} {}",
            c.horizon,
            fmt(c.attenuation_pct, 4),
            c.lag_ms,
            fmt(c.tracking_error_dps, 4),
            fmt(c.noise_std_dps, 5),
            fmt(c.rms_error_dps, 5),
            mark
        )?;
    }
    for ((name, n), w) in ["amplitude rule (A)", "noise rule (S)", "residual rule (R)"]
        .iter()
        .zip(chosen)
        .zip(why)
    {
        writeln!(
            out,
            "{name}: {} - {w}",
            n.map_or("null".into(), |n| format!("N = {n}"))
        )?;
    }
    Ok(())
}
