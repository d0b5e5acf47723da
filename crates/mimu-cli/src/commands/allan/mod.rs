//! `mimu allan`: Allan-family deviations with confidence intervals and the IEEE 952 noise terms
//! of every channel of a log, as a table, JSON, a root Allan variance plot and a Kalibr imu.yaml.
//! A thin layer over `mimu_allan`.
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu::allan_report::{
    Settings, analyze, file_name, kalibr_yaml, oadev_series, table_text, to_json,
};
use mimu::plot::allan::plot_allan;
use mimu_allan::input::{Channel, pick_named};
use mimu_allan::{DataKind, Deviation, Options, TauGrid};

use super::paths::{Named, check_outputs, some};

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
    let mut resolved = Vec::new();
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
        resolved.push((ch, unit, rate_hz));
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
        // rate data are integrated to phase: one point more than the samples
        let points = |c: &(Channel, String, f64)| {
            c.0.samples.len() + usize::from(args.data == DataKind::Rate)
        };
        let n = resolved.first().map_or(0, points);
        let terms: f64 = resolved
            .iter()
            .map(|c| (points(c) as f64).powi(2) / 4.0)
            .sum::<f64>()
            * opts.deviations.len() as f64;
        if terms > ALL_TAUS_NOTE_TERMS {
            eprintln!(
                "note: --taus all on {n} sample(s) per channel is about {terms:.1e} difference terms (N^2/4 per channel and deviation), minutes or more; per-decade:K covers the same range in a fraction of a second"
            );
        }
    }
    let results =
        analyze(resolved, args.data, &opts).with_context(|| args.input.display().to_string())?;
    let settings = Settings {
        input: args.input.display().to_string(),
        data: args.data,
        taus: args.taus.clone(),
        ci: args.ci,
    };
    let json_to_stdout = args.json.as_deref().is_some_and(|p| p == Path::new("-"));
    if let Some(path) = &args.json {
        let doc = to_json(&results, &settings);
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
        out.write_all(table_text(&results, &settings).as_bytes())?;
    }
    if let Some(path) = &args.plot {
        let series = oadev_series(&results);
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
