//! The report of an Allan analysis of named channels: each channel's deviations and noise
//! terms (the weighted fit and the paper's slope lines, eqs 23-26), as the JSON document, the
//! text table and the Kalibr `imu.yaml` of `mimu allan`, and the series of its plot.
use std::fmt::Write as _;
use std::path::Path;

use mimu_allan::fit::{self, NoiseTerms, Term, TermUnits};
use mimu_allan::input::Channel;
use mimu_allan::{Analysis, DataKind, Deviation, Options, Phase, TauGrid, analyze_many_threads};
use serde_json::{Value, json};

use crate::error::{Error, Result};
use crate::plot::allan::AllanSeries;

/// Analyses `channels` (each with its unit resolved and its rate) with `options`; `data` says
/// whether they are rates or phases. The OADEV of rate data also gets both noise-term fits
/// ([`fit::weighted_fit`], [`fit::slope_lines`]; on a log too short for one, every term of it
/// absent with the reason and the method's `note`).
/// Runs on [`mimu_allan::threads::default_threads`] threads ([`analyze_threads`]).
pub fn analyze(
    channels: Vec<(Channel, String, f64)>,
    data: DataKind,
    options: &Options,
) -> Result<Vec<ChannelResult>> {
    analyze_threads(
        channels,
        data,
        options,
        mimu_allan::threads::default_threads(),
    )
}

/// [`analyze`] on up to `threads` threads (channels side by side, and the taus of one channel
/// spread over the threads a channel gets: [`mimu_allan::analyze_many_threads`]); the result
/// is the same on any number of threads.
pub fn analyze_threads(
    channels: Vec<(Channel, String, f64)>,
    data: DataKind,
    options: &Options,
    threads: usize,
) -> Result<Vec<ChannelResult>> {
    let mut names = Vec::new();
    let mut phases = Vec::new();
    for (ch, unit, rate_hz) in channels {
        let samples = ch.samples.len();
        let phase = Phase::new(ch.samples, data, rate_hz)
            .map_err(|e| Error::from(e).context(format!("channel '{}'", ch.name)))?;
        names.push((ch.name, unit, samples));
        phases.push(phase);
    }
    let analyses = analyze_many_threads(&phases, options, threads);
    drop(phases);
    let mut results = Vec::new();
    for ((name, unit, samples), a) in names.into_iter().zip(analyses) {
        let analysis = a.map_err(|e| Error::from(e).context(format!("channel '{name}'")))?;
        let units = TermUnits::for_rate_unit(&unit);
        let (fit, slope) = match analysis.curve(Deviation::Oadev) {
            Some(c) if data == DataKind::Rate => (
                Some(fit::weighted_fit(&c.points, options.confidence, &units)),
                Some(fit::slope_lines(&c.points, &units)),
            ),
            _ => (None, None),
        };
        results.push(ChannelResult {
            name,
            unit,
            samples,
            analysis,
            fit,
            slope,
        });
    }
    Ok(results)
}

/// The OADEV series of the results, for [`crate::plot::allan::plot_allan`].
pub fn oadev_series(results: &[ChannelResult]) -> Vec<AllanSeries> {
    results
        .iter()
        .filter_map(|r| {
            let c = r.analysis.curve(Deviation::Oadev)?;
            let term = |t: &Term| t.value.map(|v| (v, t.unit.clone()));
            Some(AllanSeries {
                label: r.name.clone(),
                unit: r.unit.clone(),
                points: c
                    .points
                    .iter()
                    .map(|p| (p.tau_s, p.dev, p.ci_low, p.ci_high))
                    .collect(),
                arw: r.fit.as_ref().and_then(|f| term(&f.arw)),
                rrw: r.fit.as_ref().and_then(|f| term(&f.rrw)),
                bias: r.fit.as_ref().and_then(|f| term(&f.bias_instability)),
                // the taus the fit used (it leaves out those a sensor's filter bends), else
                // every point of the curve it was given
                fit_taus_s: r.fit.as_ref().and_then(|f| match &f.fit_range {
                    Some(range) => Some((range.tau_min_s, range.tau_max_s)),
                    None => {
                        let t = c.points.iter().map(|p| p.tau_s);
                        Some((t.clone().reduce(f64::min)?, t.reduce(f64::max)?))
                    }
                }),
            })
        })
        .collect()
}

/// What a channel measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Angular rate; factor to rad/s.
    Gyro(f64),
    /// Specific force; factor to m/s^2.
    Accel(f64),
    /// Anything else.
    Other,
}

/// What a channel measures, from its unit.
pub fn kind_of(unit: &str) -> Kind {
    match unit.trim().to_ascii_lowercase().replace(' ', "").as_str() {
        "deg/s" | "dps" | "°/s" => Kind::Gyro(std::f64::consts::PI / 180.0),
        "rad/s" => Kind::Gyro(1.0),
        "m/s^2" | "m/s2" | "m/s/s" => Kind::Accel(1.0),
        "g" => Kind::Accel(9.80665),
        _ => Kind::Other,
    }
}

/// One analysed channel.
pub struct ChannelResult {
    /// Channel name.
    pub name: String,
    /// Unit of the samples (rate data) or of the phase.
    pub unit: String,
    /// Samples analysed.
    pub samples: usize,
    /// The deviations.
    pub analysis: Analysis,
    /// The weighted fit of the noise terms (rate data, OADEV).
    pub fit: Option<NoiseTerms>,
    /// The paper's slope lines (rate data, OADEV).
    pub slope: Option<NoiseTerms>,
}

/// What the report says about the run.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The input's name.
    pub input: String,
    /// Rate or phase data.
    pub data: DataKind,
    /// The tau grid asked for.
    pub taus: TauGrid,
    /// The confidence level of the bounds.
    pub ci: f64,
}

/// The file name of a path (for titles).
pub fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// One noise term as JSON: `{"value", "unit", "ci_low", "ci_high", "tau_s"}` and `"reason"`
/// when there is one (values `null` where there are none).
pub fn term_json(t: &Term) -> Value {
    let mut v = json!({
        "value": t.value, "unit": t.unit, "ci_low": t.ci_low, "ci_high": t.ci_high, "tau_s": t.tau_s,
    });
    if let Some(r) = &t.reason {
        v["reason"] = json!(r);
    }
    v
}

/// The five noise terms of one method as JSON: `{"method", "arw", "bias_instability", "rrw",
/// "quantization", "rate_ramp"}`, each a [`term_json`], `note` when one reason covers every
/// term (a log too short for the method: [`NoiseTerms::note`]), and for the weighted fit
/// `fit_range` ([`mimu_allan::fit::FitRange`]: `tau_min_s`, `tau_max_s`, `points_used`,
/// `left_out` (each `tau_s` and `reason`), `reduced_chi2`, `short_end_chi2`,
/// `filter_attenuation`, `model_holds`, `notes`).
pub fn terms_json(n: &NoiseTerms) -> Value {
    let mut v = json!({
        "method": n.method,
        "arw": term_json(&n.arw),
        "bias_instability": term_json(&n.bias_instability),
        "rrw": term_json(&n.rrw),
        "quantization": term_json(&n.quantization),
        "rate_ramp": term_json(&n.rate_ramp),
    });
    if let Some(range) = &n.fit_range {
        v["fit_range"] = serde_json::to_value(range).unwrap_or(Value::Null);
    }
    if let Some(note) = &n.note {
        v["note"] = json!(note);
    }
    v
}

/// The text lines saying which taus the weighted fit used, which it left out and why, and how
/// well the model describes them.
fn fit_range_text(s: &mut String, range: &fit::FitRange) {
    let _ = writeln!(
        s,
        "  fit used {} taus, {} .. {} s (chi2/E[chi2] {:.2}{}); left out {}",
        range.points_used,
        fmt_tau(range.tau_min_s),
        fmt_tau(range.tau_max_s),
        range.reduced_chi2,
        if range.model_holds {
            ""
        } else {
            ", the model does not describe the curve within its scatter"
        },
        range.left_out.len()
    );
    if let Some(a) = range.filter_attenuation {
        let _ = writeln!(
            s,
            "    low-pass attenuation: sigma^2 lowered by {a:.4e} / tau^2 (a filter before the output)"
        );
    }
    const SHOWN: usize = 12;
    for l in range.left_out.iter().take(SHOWN) {
        let _ = writeln!(s, "    left out tau = {} s: {}", fmt_tau(l.tau_s), l.reason);
    }
    if range.left_out.len() > SHOWN {
        let _ = writeln!(
            s,
            "    ... and {} more (all in --json)",
            range.left_out.len() - SHOWN
        );
    }
    for n in &range.notes {
        let _ = writeln!(s, "    note: {n}");
    }
}

/// One channel's object of the `mimu allan --json` document: `name`, `unit`, `rate_hz`,
/// `samples`, `deviations` (per deviation the points `m, tau_s, dev, n, ci_low, ci_high, alpha,
/// edf, noise_id`), and for rate data with OADEV `noise` and `noise_slope_lines` ([`terms_json`])
/// and `discrete` (the per-sample white-noise sigma ARW sqrt(fs) and bias-walk step RRW /
/// sqrt(fs)); otherwise `noise` holds only the reason there are none.
pub fn channel_json(r: &ChannelResult, data: DataKind) -> Value {
    let mut devs = serde_json::Map::new();
    for c in &r.analysis.curves {
        let pts: Vec<Value> = c
            .points
            .iter()
            .map(|p| {
                json!({"m": p.m, "tau_s": p.tau_s, "dev": p.dev, "n": p.n, "ci_low": p.ci_low,
                       "ci_high": p.ci_high, "alpha": p.alpha, "edf": p.edf, "noise_id": p.noise_id})
            })
            .collect();
        devs.insert(c.deviation.name().to_string(), Value::Array(pts));
    }
    let mut ch = json!({
        "name": r.name,
        "unit": r.unit,
        "rate_hz": r.analysis.rate_hz,
        "samples": r.samples,
        "deviations": devs,
    });
    match (&r.fit, &r.slope) {
        (Some(f), Some(s)) => {
            ch["noise"] = terms_json(f);
            ch["noise_slope_lines"] = terms_json(s);
            let (w, b) = (f.arw.value, f.rrw.value);
            let rate = r.analysis.rate_hz;
            ch["discrete"] = json!({
                "white_noise_sigma": {"value": w.map(|v| fit::discrete(v, 0.0, rate).0), "unit": r.unit,
                    "note": "per-sample standard deviation of the white rate noise = ARW * sqrt(rate_hz)"},
                "bias_walk_sigma": {"value": b.map(|v| fit::discrete(0.0, v, rate).1), "unit": r.unit,
                    "note": "per-sample step of the bias random walk = RRW / sqrt(rate_hz)"},
            });
        }
        _ => {
            let reason = if data == DataKind::Phase {
                "noise terms are defined for rate data (--data rate)"
            } else {
                "noise terms need oadev in --dev"
            };
            ch["noise"] = json!({"reason": reason});
        }
    }
    ch
}

/// The results as the JSON document of `mimu allan --json`: `input`, `data`, `taus`,
/// `confidence` and `channels` (each a [`channel_json`]).
pub fn to_json(results: &[ChannelResult], args: &Settings) -> Value {
    let channels: Vec<Value> = results.iter().map(|r| channel_json(r, args.data)).collect();
    json!({
        "input": args.input,
        "data": data_name(args.data),
        "taus": args.taus.name(),
        "confidence": args.ci,
        "channels": channels,
    })
}

/// `rate` or `phase`, as the JSON document and the table say.
pub fn data_name(data: DataKind) -> &'static str {
    match data {
        DataKind::Rate => "rate",
        DataKind::Phase => "phase",
    }
}

fn fmt_tau(t: f64) -> String {
    if (1e-3..1e7).contains(&t) {
        format!("{t:.4}")
    } else {
        format!("{t:.6e}")
    }
}

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.4e}"))
}

/// The results as the text table of `mimu allan`.
pub fn table_text(results: &[ChannelResult], args: &Settings) -> String {
    let mut s = String::new();
    for r in results {
        let _ = writeln!(
            s,
            "channel {} [{}]: {} samples at {} Hz, {} data, confidence {}",
            r.name,
            r.unit,
            r.samples,
            r.analysis.rate_hz,
            data_name(args.data),
            args.ci
        );
        for c in &r.analysis.curves {
            let tdev = c.deviation == Deviation::Tdev;
            let dev_unit = match (args.data, tdev) {
                (DataKind::Rate, false) => r.unit.clone(),
                (DataKind::Rate, true) => TermUnits::for_rate_unit(&r.unit).quantization,
                (DataKind::Phase, false) => format!("{}/s", r.unit),
                (DataKind::Phase, true) => r.unit.clone(),
            };
            let _ = writeln!(s, "  {} [{}]", c.deviation.name(), dev_unit);
            let _ = writeln!(
                s,
                "  {:>10} {:>12} {:>10} {:>5} {:>12} {:>12} {:>12}",
                "m", "tau [s]", "n", "alpha", "ci_low", "dev", "ci_high"
            );
            for p in &c.points {
                let _ = writeln!(
                    s,
                    "  {:>10} {:>12} {:>10} {:>5} {:>12.5e} {:>12.5e} {:>12.5e}",
                    p.m,
                    fmt_tau(p.tau_s),
                    p.n,
                    p.alpha,
                    p.ci_low,
                    p.dev,
                    p.ci_high
                );
            }
        }
        if let (Some(f), Some(sl)) = (&r.fit, &r.slope) {
            noise_text(&mut s, r, f, sl);
        }
        s.push('\n');
    }
    s
}

/// The noise-term lines of one channel's table: the weighted fit and the slope lines side by
/// side, each absent term with its reason; when both methods gave no term for one reason each
/// (a log too short), only their notes.
fn noise_text(s: &mut String, r: &ChannelResult, f: &NoiseTerms, sl: &NoiseTerms) {
    if let (Some(nf), Some(ns)) = (&f.note, &sl.note) {
        let _ = writeln!(s, "  noise terms: none (the deviations above stand)");
        let _ = writeln!(s, "    note (fit): {nf}");
        let _ = writeln!(s, "    note (slope): {ns}");
        return;
    }
    let _ = writeln!(
        s,
        "  noise terms (continuous; weighted fit | paper's slope lines):"
    );
    for (tag, n) in [("fit", f), ("slope", sl)] {
        if let Some(note) = &n.note {
            let _ = writeln!(s, "    note ({tag}): {note}");
        }
    }
    if let Some(range) = &f.fit_range {
        fit_range_text(s, range);
    }
    for (label, a, b) in [
        ("ARW N", &f.arw, &sl.arw),
        (
            "bias instability B",
            &f.bias_instability,
            &sl.bias_instability,
        ),
        ("RRW K", &f.rrw, &sl.rrw),
        ("quantization Q", &f.quantization, &sl.quantization),
        ("rate ramp R", &f.rate_ramp, &sl.rate_ramp),
    ] {
        let one = |t: &Term| match t.value {
            Some(v) => format!(
                "{} [{}, {}]",
                fmt_opt(Some(v)),
                fmt_opt(t.ci_low),
                fmt_opt(t.ci_high)
            ),
            None => "n/a".to_string(),
        };
        let _ = writeln!(
            s,
            "    {label:<19} {:<38} | {:<38} {}",
            one(a),
            one(b),
            a.unit
        );
        for (t, n, tag) in [(a, f, "fit"), (b, sl, "slope")] {
            // a reason the method's note already gave is not repeated per term
            if let Some(reason) = t.reason.as_ref().filter(|r| n.note.as_ref() != Some(*r)) {
                let _ = writeln!(s, "      {label} ({tag}): {reason}");
            }
        }
    }
    if let Kind::Gyro(to_rad) = kind_of(&r.unit) {
        if let Some(n) = f.arw.value {
            let _ = writeln!(
                s,
                "    ARW = {:.4e} deg/sqrt(h) = {:.4e} rad/s/sqrt(Hz); per-sample white sigma {:.4e} {}",
                n * to_rad.to_degrees() * 60.0,
                n * to_rad,
                fit::discrete(n, 0.0, r.analysis.rate_hz).0,
                r.unit
            );
        }
        if let Some(b) = f.bias_instability.value {
            let _ = writeln!(s, "    B = {:.4e} deg/h", b * to_rad.to_degrees() * 3600.0);
        }
        if let Some(k) = f.rrw.value {
            let _ = writeln!(
                s,
                "    RRW = {:.4e} rad/s^2/sqrt(Hz); per-sample bias-walk step {:.4e} {}",
                k * to_rad,
                fit::discrete(0.0, k, r.analysis.rate_hz).1,
                r.unit
            );
        }
    }
}
