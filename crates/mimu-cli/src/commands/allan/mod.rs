//! `mimu allan`: Allan-family deviations with confidence intervals and the IEEE 952 noise terms
//! of every channel of a log, as a table, JSON, a root Allan variance plot and a Kalibr imu.yaml.
//! A thin layer over `mimu_allan`.
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu_allan::fit::{self, NoiseTerms, Term, TermUnits};
use mimu_allan::input::{Channel, pick_named};
use mimu_allan::{Analysis, DataKind, Deviation, Options, Phase, TauGrid, analyze_many};
use serde_json::{Value, json};

use super::paths::{Named, check_outputs, some};
use mimu::plot::allan::{AllanSeries, plot_allan};

use mimu::allan_input::{
    OnGap, is_framed_binary, read_csv, read_log, read_stream, stamped_streams,
};

/// Arguments of `mimu allan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Plain text with one number per line (needs --rate), or a CSV with a header: column `t`
    /// (seconds) gives the rate, every other column is a channel (`gx[deg/s]` names its unit).
    /// Logs with nanosecond stamps (ROS-style `t,gx,..` or EuRoC per-IMU CSV; ROS 2 MCAP, ROS 2
    /// bag directory or .db3, ROS 1 bag: one stream per IMU topic) are read sample by sample,
    /// each stream at the mean rate of its stamps; the mimu binary log and OpenShoe packets
    /// through mimu-io. One channel per axis.
    pub input: PathBuf,
    /// The IMU topics of a ROS log (MCAP, ROS 2 or ROS 1 bag) to analyse, in this order; repeat
    /// it or give a comma list [default: every sensor_msgs/Imu topic].
    #[arg(long = "topic", value_name = "TOPIC", value_delimiter = ',')]
    pub topic: Vec<String>,
    /// What the samples are: `rate` (angular rate, fractional frequency; `freq` is the same)
    /// or `phase` (angle, time error).
    #[arg(long, default_value = "rate", value_parser = parse_kind)]
    pub data: DataKind,
    /// Sample rate, Hz (required for plain text; checked against a `t` column).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Tau grid: octave, decade, all (m = 1..N/2, O(N^2): short logs), per-decade:K, or seconds t1,t2,...;
    /// tau is rounded to m = round(tau * rate) and the m used is reported.
    #[arg(long, default_value = "per-decade:20", value_parser = parse_taus)]
    pub taus: TauGrid,
    /// Deviations, comma-separated: oadev, adev, mdev, hdev, ohdev, tdev, totdev.
    #[arg(long, default_value = "oadev", value_parser = parse_devs)]
    pub dev: DevList,
    /// Confidence level of the bounds.
    #[arg(long, default_value_t = mimu_allan::DEFAULT_CONFIDENCE)]
    pub ci: f64,
    /// Channels to analyse, comma-separated column names, in that order [default: every column
    /// but `t` and sample counters].
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Unit of the samples when the header does not state it (rate data: deg/s, rad/s, m/s^2,
    /// g; phase data: deg, rad) [default: deg/s for rate, deg for phase]. Either one unit for
    /// every channel, or NAME=UNIT pairs, comma-separated, where NAME may end in `*` to match a
    /// prefix: `gyr_*=deg/s,acc_*=m/s^2`.
    #[arg(long, value_parser = parse_units)]
    pub unit: Option<UnitMap>,
    /// A gap in a log with time stamps (ROS-style or EuRoC CSV: an interval over 2.5 median
    /// intervals): `error`, or analyse the `longest` stretch without one.
    #[arg(long, value_parser = parse_on_gap, default_value = "error")]
    pub on_gap: OnGap,
    /// Unit of a CSV's time column (s, ms, us, ns), overriding the header. Without it the unit
    /// is the header's (`t [ns]`, `t_ns`, `(s)`, a units row), else decided from the values of
    /// the column: a fraction means s, whole numbers above 1e15 ns.
    #[arg(long, value_name = "UNIT")]
    pub time_unit: Option<mimu_io::table::units::TimeUnit>,
    /// Write the results as JSON to PATH (`-` for stdout, which then replaces the table).
    #[arg(long, value_name = "PATH")]
    pub json: Option<PathBuf>,
    /// Write the root Allan variance plot (OADEV of every channel), .svg or .png.
    #[arg(long, value_name = "PATH")]
    pub plot: Option<PathBuf>,
    /// Write a Kalibr imu.yaml (noise densities and random walks in Kalibr's units).
    #[arg(long, value_name = "PATH")]
    pub kalibr: Option<PathBuf>,
}

/// The deviations asked for, in order.
#[derive(Debug, Clone)]
pub struct DevList(pub Vec<Deviation>);

/// `--unit`: one unit for every channel, or units by channel name (a trailing `*` matches a
/// prefix).
#[derive(Debug, Clone, PartialEq)]
pub enum UnitMap {
    /// The same unit for every channel whose header states none.
    All(String),
    /// `(pattern, unit)` pairs.
    ByName(Vec<(String, String)>),
}

fn parse_units(s: &str) -> Result<UnitMap, String> {
    if !s.contains('=') {
        return Ok(UnitMap::All(s.trim().to_string()));
    }
    let mut pairs = Vec::new();
    for item in s.split(',') {
        let (name, unit) = item
            .split_once('=')
            .ok_or_else(|| format!("'{item}' is not NAME=UNIT"))?;
        let (name, unit) = (name.trim(), unit.trim());
        if name.is_empty() || unit.is_empty() {
            return Err(format!("'{item}' is not NAME=UNIT"));
        }
        pairs.push((name.to_string(), unit.to_string()));
    }
    Ok(UnitMap::ByName(pairs))
}

fn pattern_matches(pattern: &str, name: &str) -> bool {
    match pattern.strip_suffix('*') {
        Some(prefix) => name.starts_with(prefix),
        None => name == pattern,
    }
}

impl UnitMap {
    /// The unit `--unit` gives channel `name`, if any.
    fn unit_for(&self, name: &str) -> Option<&str> {
        match self {
            UnitMap::All(u) => Some(u),
            UnitMap::ByName(pairs) => pairs
                .iter()
                .find(|(p, _)| pattern_matches(p, name))
                .map(|(_, u)| u.as_str()),
        }
    }

    /// Every NAME=UNIT pattern must match a channel, so that a typo is not ignored.
    fn check_used(&self, names: &[&str]) -> anyhow::Result<()> {
        if let UnitMap::ByName(pairs) = self {
            for (p, _) in pairs {
                if !names.iter().any(|n| pattern_matches(p, n)) {
                    bail!(
                        "--unit {p}=...: no channel matches '{p}' (there are: {})",
                        names.join(", ")
                    );
                }
            }
        }
        Ok(())
    }
}

fn parse_on_gap(s: &str) -> Result<OnGap, String> {
    match s {
        "error" => Ok(OnGap::Error),
        "longest" => Ok(OnGap::Longest),
        other => Err(format!("`{other}` is not error or longest")),
    }
}

fn parse_kind(s: &str) -> Result<DataKind, String> {
    match s.trim().to_ascii_lowercase().as_str() {
        "rate" | "freq" | "frequency" => Ok(DataKind::Rate),
        "phase" | "angle" => Ok(DataKind::Phase),
        other => Err(format!("'{other}' is not rate, freq or phase")),
    }
}

fn parse_taus(s: &str) -> Result<TauGrid, String> {
    TauGrid::parse(s).ok_or_else(|| {
        format!(
            "'{s}' is not octave, decade, all, per-decade:K or a list of positive taus in seconds"
        )
    })
}

fn parse_devs(s: &str) -> Result<DevList, String> {
    let mut v = Vec::new();
    for name in s.split(',') {
        let d = Deviation::from_name(name).ok_or_else(|| {
            format!(
                "'{}' is not one of oadev, adev, mdev, hdev, ohdev, tdev, totdev",
                name.trim()
            )
        })?;
        if !v.contains(&d) {
            v.push(d);
        }
    }
    Ok(DevList(v))
}

/// What a channel measures, from its unit.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// Angular rate; factor to rad/s.
    Gyro(f64),
    /// Specific force; factor to m/s^2.
    Accel(f64),
    Other,
}

fn kind_of(unit: &str) -> Kind {
    match unit.trim().to_ascii_lowercase().replace(' ', "").as_str() {
        "deg/s" | "dps" | "°/s" => Kind::Gyro(std::f64::consts::PI / 180.0),
        "rad/s" => Kind::Gyro(1.0),
        "m/s^2" | "m/s2" | "m/s/s" => Kind::Accel(1.0),
        "g" => Kind::Accel(9.80665),
        _ => Kind::Other,
    }
}

/// One analysed channel.
struct ChannelResult {
    name: String,
    unit: String,
    samples: usize,
    analysis: Analysis,
    fit: Option<NoiseTerms>,
    slope: Option<NoiseTerms>,
}

/// Difference terms above which `--taus all` gets a note on its cost (about 20 s on one core
/// of the benchmark machine at 0.2 ns per term).
const ALL_TAUS_NOTE_TERMS: f64 = 1e11;

/// Runs `mimu allan`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let outputs: Vec<Named> = [
        some("--json", &args.json),
        some("--plot", &args.plot),
        some("--kalibr", &args.kalibr),
    ]
    .into_iter()
    .flatten()
    .collect();
    check_outputs(&[Named::new("INPUT", &args.input)], &outputs)?;
    if !(args.ci > 0.0 && args.ci < 1.0) {
        bail!("--ci {} must be between 0 and 1", args.ci);
    }
    if let Some(r) = args.rate
        && !(r.is_finite() && r > 0.0)
    {
        bail!("--rate {r} Hz must be a positive number");
    }
    let columns = args.columns.as_deref();
    // the CSV reader applies --columns itself (and parses no other column); the log readers
    // read every channel, so the pick comes after them
    let mut notes = Vec::new();
    let (tables, picked) = match stamped_streams(&args.input, &args.topic)? {
        // single-IMU streams with ns stamps, each at its own rate
        Some(streams) => (
            streams
                .into_iter()
                .map(|(prefix, s)| {
                    read_stream(
                        &args.input,
                        prefix.as_deref(),
                        s,
                        args.rate,
                        args.on_gap,
                        &mut notes,
                    )
                })
                .collect::<mimu::Result<Vec<_>>>()?,
            false,
        ),
        None if is_framed_binary(&args.input) => (vec![read_log(&args.input, args.rate)?], false),
        None => (
            vec![read_csv(
                &args.input,
                args.rate,
                columns,
                args.time_unit,
                args.on_gap,
                &mut notes,
            )?],
            true,
        ),
    };
    for note in &notes {
        eprintln!("note: {note}");
    }
    let kalibr_rate_hz = tables[0].rate_hz;
    let mut channels: Vec<(Channel, f64)> = tables
        .into_iter()
        .flat_map(|t| {
            let r = t.rate_hz;
            t.channels.into_iter().map(move |c| (c, r))
        })
        .collect();
    if let Some(names) = columns {
        if !picked {
            channels = pick_named(channels, names, |(c, _)| &c.name)
                .map_err(|e| anyhow::anyhow!("{}: {e}", args.input.display()))?;
        }
    } else if channels.len() > 1 {
        // a sample counter (n_samples, index, ...) is not a measurement
        let (counters, measured): (Vec<_>, Vec<_>) =
            channels.into_iter().partition(|(c, _)| c.counts_samples());
        if measured.is_empty() {
            bail!(
                "{}: every column counts samples (0, 1, 2, ...): nothing to analyse",
                args.input.display()
            );
        }
        for (c, _) in &counters {
            eprintln!(
                "note: {}: column '{}' counts samples ({}, {}, {}, ...), so it is not analysed; --columns chooses the columns",
                args.input.display(),
                c.name,
                c.samples[0],
                c.samples[1],
                c.samples[2]
            );
        }
        channels = measured;
    }
    if let Some(map) = &args.unit {
        let names: Vec<&str> = channels.iter().map(|(c, _)| c.name.as_str()).collect();
        map.check_used(&names)?;
    }
    let mut names = Vec::new();
    let mut phases = Vec::new();
    let mut assumed = Vec::new();
    for (ch, rate_hz) in channels {
        let default_unit = if args.data == DataKind::Rate {
            "deg/s"
        } else {
            "deg"
        };
        let given = args.unit.as_ref().and_then(|m| m.unit_for(&ch.name));
        if let (Some(header), Some(UnitMap::ByName(_)), Some(given)) = (&ch.unit, &args.unit, given)
            && header != given
        {
            bail!(
                "{}: column '{}' is in {header} by its header, but --unit says {given}",
                args.input.display(),
                ch.name
            );
        }
        let unit = match (&ch.unit, given, &ch.assumed_unit) {
            (Some(u), _, _) => u.clone(),
            (None, Some(g), _) => g.to_string(),
            (None, None, Some(a)) => {
                assumed.push(format!("'{}' in {a}", ch.name));
                a.clone()
            }
            (None, None, None) => default_unit.to_string(),
        };
        let samples = ch.samples.len();
        let phase = Phase::new(ch.samples, args.data, rate_hz)
            .with_context(|| format!("{}: channel '{}'", args.input.display(), ch.name))?;
        names.push((ch.name, unit, samples));
        phases.push(phase);
    }
    if !assumed.is_empty() {
        eprintln!(
            "note: {}: the header states no unit for {}: assumed for this layout (--unit NAME=UNIT sets it)",
            args.input.display(),
            assumed.join(", ")
        );
    }
    let opts = Options {
        deviations: args.dev.0.clone(),
        taus: args.taus.clone(),
        confidence: args.ci,
    };
    if args.taus == TauGrid::All {
        // every m up to N/2: about N^2/4 terms per channel and deviation
        let terms: f64 = phases
            .iter()
            .map(|p| (p.len() as f64).powi(2) / 4.0)
            .sum::<f64>()
            * opts.deviations.len() as f64;
        if terms > ALL_TAUS_NOTE_TERMS {
            eprintln!(
                "note: --taus all on {} sample(s) per channel is about {terms:.1e} difference terms (N^2/4 per channel and deviation), minutes or more; per-decade:K covers the same range in a fraction of a second",
                phases.first().map_or(0, |p| p.len())
            );
        }
    }
    let analyses = analyze_many(&phases, &opts);
    drop(phases);
    let mut results = Vec::new();
    for ((name, unit, samples), a) in names.into_iter().zip(analyses) {
        let analysis = a.with_context(|| format!("{}: channel '{name}'", args.input.display()))?;
        let units = TermUnits::for_rate_unit(&unit);
        let (fit, slope) = match analysis.curve(Deviation::Oadev) {
            Some(c) if args.data == DataKind::Rate => (
                Some(fit::weighted_fit(&c.points, args.ci, &units)),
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
    let json_to_stdout = args.json.as_deref().is_some_and(|p| p == Path::new("-"));
    if let Some(path) = &args.json {
        let doc = to_json(&results, &args);
        let text = serde_json::to_string_pretty(&doc)?;
        if json_to_stdout {
            let mut out = std::io::stdout().lock();
            writeln!(out, "{text}")?;
        } else {
            std::fs::write(path, text + "\n")
                .with_context(|| format!("writing {}", path.display()))?;
        }
    }
    if !json_to_stdout {
        let mut out = std::io::stdout().lock();
        out.write_all(table_text(&results, &args).as_bytes())?;
    }
    if let Some(path) = &args.plot {
        let series: Vec<AllanSeries> = results
            .iter()
            .filter_map(|r| {
                let c = r.analysis.curve(Deviation::Oadev)?;
                Some(AllanSeries {
                    label: r.name.clone(),
                    unit: r.unit.clone(),
                    points: c
                        .points
                        .iter()
                        .map(|p| (p.tau_s, p.dev, p.ci_low, p.ci_high))
                        .collect(),
                    arw: r
                        .fit
                        .as_ref()
                        .and_then(|f| f.arw.value.map(|v| (v, f.arw.unit.clone()))),
                    rrw: r
                        .fit
                        .as_ref()
                        .and_then(|f| f.rrw.value.map(|v| (v, f.rrw.unit.clone()))),
                    bias: r.fit.as_ref().and_then(|f| {
                        f.bias_instability
                            .value
                            .map(|v| (v, f.bias_instability.unit.clone()))
                    }),
                })
            })
            .collect();
        if series.is_empty() {
            bail!("--plot draws OADEV: add oadev to --dev");
        }
        let title = format!("Root Allan variance (OADEV), {}", file_name(&args.input));
        plot_allan(path, &title, args.ci, &series)?;
    }
    if let Some(path) = &args.kalibr {
        let text = kalibr_yaml(&results, kalibr_rate_hz, &args.input)?;
        std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(ExitCode::SUCCESS)
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(
        || p.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}

fn grid_name(g: &TauGrid) -> String {
    match g {
        TauGrid::Octave => "octave".into(),
        TauGrid::Decade => "decade".into(),
        TauGrid::All => "all".into(),
        TauGrid::PerDecade(k) => format!("per-decade:{k}"),
        TauGrid::Explicit(t) => t
            .iter()
            .map(|v| v.to_string())
            .collect::<Vec<_>>()
            .join(","),
    }
}

fn term_json(t: &Term) -> Value {
    let mut v = json!({
        "value": t.value, "unit": t.unit, "ci_low": t.ci_low, "ci_high": t.ci_high, "tau_s": t.tau_s,
    });
    if let Some(r) = &t.reason {
        v["reason"] = json!(r);
    }
    v
}

fn terms_json(n: &NoiseTerms) -> Value {
    json!({
        "method": n.method,
        "arw": term_json(&n.arw),
        "bias_instability": term_json(&n.bias_instability),
        "rrw": term_json(&n.rrw),
        "quantization": term_json(&n.quantization),
        "rate_ramp": term_json(&n.rate_ramp),
    })
}

fn to_json(results: &[ChannelResult], args: &Args) -> Value {
    let channels: Vec<Value> = results
        .iter()
        .map(|r| {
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
                    let reason = if args.data == DataKind::Phase {
                        "noise terms are defined for rate data (--data rate)"
                    } else {
                        "noise terms need oadev in --dev"
                    };
                    ch["noise"] = json!({"reason": reason});
                }
            }
            ch
        })
        .collect();
    json!({
        "input": args.input.display().to_string(),
        "data": if args.data == DataKind::Rate { "rate" } else { "phase" },
        "taus": grid_name(&args.taus),
        "confidence": args.ci,
        "channels": channels,
    })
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

fn table_text(results: &[ChannelResult], args: &Args) -> String {
    let mut s = String::new();
    for r in results {
        let _ = writeln!(
            s,
            "channel {} [{}]: {} samples at {} Hz, {} data, confidence {}",
            r.name,
            r.unit,
            r.samples,
            r.analysis.rate_hz,
            if args.data == DataKind::Rate {
                "rate"
            } else {
                "phase"
            },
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
            let _ = writeln!(
                s,
                "  noise terms (continuous; weighted fit | paper's slope lines):"
            );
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
                for t in [a, b] {
                    if let Some(reason) = &t.reason {
                        let _ = writeln!(
                            s,
                            "      {} ({}): {reason}",
                            label,
                            if std::ptr::eq(t, a) { "fit" } else { "slope" }
                        );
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
        s.push('\n');
    }
    s
}

fn kalibr_yaml(results: &[ChannelResult], rate_hz: f64, input: &Path) -> anyhow::Result<String> {
    let mut gyro: Vec<(String, f64, Option<f64>)> = Vec::new();
    let mut acc: Vec<(String, f64, Option<f64>)> = Vec::new();
    for r in results {
        let Some(f) = &r.fit else { continue };
        let (list, k) = match kind_of(&r.unit) {
            Kind::Gyro(k) => (&mut gyro, k),
            Kind::Accel(k) => (&mut acc, k),
            Kind::Other => continue,
        };
        let Some(n) = f.arw.value else {
            bail!(
                "channel '{}': no angle/velocity random walk ({}), cannot write the Kalibr noise density; a Kalibr model needs a static log, and --columns leaves a channel out",
                r.name,
                f.arw.reason.as_deref().unwrap_or("the fit gives none")
            );
        };
        list.push((r.name.clone(), n * k, f.rrw.value.map(|v| v * k)));
    }
    if gyro.is_empty() && acc.is_empty() {
        bail!(
            "--kalibr needs gyro (deg/s, rad/s) or accelerometer (m/s^2, g) channels from rate data with oadev"
        );
    }
    let mut y = String::new();
    let _ = writeln!(
        y,
        "# Kalibr IMU noise model, written by `mimu allan` from {}",
        input.display()
    );
    let _ = writeln!(
        y,
        "# Continuous-time values (Kalibr's convention), the largest over the axes;"
    );
    let _ = writeln!(
        y,
        "# the discrete per-sample sigmas are density*sqrt(rate) and random_walk/sqrt(rate)."
    );
    let _ = writeln!(
        y,
        "# Kalibr recommends inflating these for real, non-static data."
    );
    for (kind, list, u_n, u_k) in [
        ("gyroscope", &gyro, "rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)"),
        ("accelerometer", &acc, "m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)"),
    ] {
        for (name, n, k) in list.iter() {
            let _ = writeln!(
                y,
                "#   {name}: {kind}_noise_density {n:.6e} {u_n}, {kind}_random_walk {} {u_k}",
                fmt_opt(*k)
            );
        }
    }
    for (kind, list, u_n, u_k) in [
        ("gyroscope", &gyro, "rad/s/sqrt(Hz)", "rad/s^2/sqrt(Hz)"),
        ("accelerometer", &acc, "m/s^2/sqrt(Hz)", "m/s^3/sqrt(Hz)"),
    ] {
        if list.is_empty() {
            continue;
        }
        let n = list.iter().map(|e| e.1).fold(0.0, f64::max);
        let _ = writeln!(y, "{kind}_noise_density: {n:.6e}  # {u_n}");
        if list.iter().all(|e| e.2.is_some()) {
            let k = list.iter().filter_map(|e| e.2).fold(0.0, f64::max);
            let _ = writeln!(y, "{kind}_random_walk: {k:.6e}  # {u_k}");
        } else {
            bail!(
                "no rate random walk visible in some {kind} channel (log too short?): cannot write {kind}_random_walk"
            );
        }
    }
    let _ = writeln!(y, "rostopic: /imu0");
    let _ = writeln!(y, "update_rate: {rate_hz}  # Hz");
    Ok(y)
}
