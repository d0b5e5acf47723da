//! `mimu allan`: Allan-family deviations with confidence intervals and the IEEE 952 noise terms
//! of every channel of a log, as a table, JSON, a root Allan variance plot and a Kalibr imu.yaml.
//! A thin layer over `mimu_allan`.
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, bail};
use mimu::allan_kalibr::{KalibrLayout, kalibr_files};
use mimu::allan_report::{Settings, analyze, file_name, oadev_series, table_text, to_json};
use mimu::plot::allan::plot_allan;
use mimu_allan::{DataKind, Deviation, Options, TauGrid};

use super::paths::{Named, Staged, check_outputs, some};

use crate::messages::message;
use mimu::allan_channels::{self, ChannelRequest, UnitMap};
use mimu::allan_input::OnGap;
use mimu::allan_motion;

/// Arguments of `mimu allan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Plain text with one number per line (needs --rate), or a CSV with a header: column `t`
    /// (seconds) gives the rate, every other column is a channel (`gx[deg/s]` names its unit).
    /// Logs with nanosecond stamps (ROS-style `t,gx,..` or EuRoC per-IMU CSV; ROS 2 MCAP, ROS 2
    /// bag directory or .db3, ROS 1 bag: one stream per IMU topic) are read sample by sample,
    /// each stream at the mean rate of its stamps; the mimu binary log and OpenShoe packets
    /// through mimu-io. One channel per axis. A NumPy .npy array (1-D, or 2-D with one column
    /// per channel; needs --rate) has channels named by column index: --columns 0,2.
    pub input: PathBuf,
    /// The IMU topics of a ROS log (MCAP, ROS 2 or ROS 1 bag) to analyse, in this order; repeat
    /// it or give a comma list [default: every sensor_msgs/Imu topic].
    #[arg(long = "topic", value_name = "TOPIC", value_delimiter = ',')]
    pub topic: Vec<String>,
    /// What the samples are: `rate` (angular rate, fractional frequency; `freq` is the same)
    /// or `phase` (angle, time error).
    #[arg(long, default_value = "rate", value_parser = parse_kind)]
    pub data: DataKind,
    /// Sample rate, Hz (required for plain text; checked against a `t` column; `--rate-hz` is
    /// an alias, as in every command).
    #[arg(long = "rate", visible_alias = "rate-hz")]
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
    /// Channels to analyse, comma-separated column names (column indices for a .npy array), in
    /// that order [default: every column but `t` and sample counters].
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Unit of the samples when the header does not state it (rate data: deg/s, rad/s, m/s^2,
    /// g; phase data: deg, rad) [default: deg/s for rate, deg for phase]. Either one unit for
    /// every channel, or NAME=UNIT pairs, comma-separated, where NAME may end in `*` to match a
    /// prefix: `gyr_*=deg/s,acc_*=m/s^2`.
    #[arg(long)]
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
    /// Write a Kalibr imu.yaml (noise densities and random walks in Kalibr's units): PATH
    /// for a log of one IMU, one `STEM-IMU.EXT` beside PATH per IMU for several (see
    /// --kalibr-layout), each with the rate of its IMU's channels as `update_rate`. These
    /// files, --json and --plot are all written or none.
    #[arg(long, value_name = "PATH")]
    pub kalibr: Option<PathBuf>,
    /// `files`: one imu.yaml per IMU; `chain`: one file in Kalibr's chain layout (imu0:,
    /// imu1:, ...).
    #[arg(long, value_parser = parse_layout, default_value = "files", requires = "kalibr")]
    pub kalibr_layout: KalibrLayout,
    /// Write --kalibr even when an IMU moves. Without it a log that is not at rest throughout
    /// (moving-variance test of every gyroscope and accelerometer axis) is refused for
    /// --kalibr, since its noise model would describe the motion; the table, JSON and plot
    /// are written either way, with a warning.
    #[arg(long, requires = "kalibr")]
    pub allow_motion: bool,
}

fn parse_layout(s: &str) -> Result<KalibrLayout, String> {
    match s {
        "files" => Ok(KalibrLayout::Files),
        "chain" => Ok(KalibrLayout::Chain),
        other => Err(format!("`{other}` is not files or chain")),
    }
}

/// The deviations asked for, in order.
#[derive(Debug, Clone)]
pub struct DevList(pub Vec<Deviation>);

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
    let opts = Options {
        deviations: args.dev.0.clone(),
        taus: args.taus.clone(),
        confidence: args.ci,
    };
    let loaded = allan_channels::load(&ChannelRequest {
        input: args.input.clone(),
        topics: args.topic.clone(),
        data: args.data,
        rate_hz: args.rate,
        columns: args.columns.clone(),
        unit: args.unit.clone(),
        on_gap: args.on_gap,
        time_unit: args.time_unit,
    })?;
    for note in loaded.notes.iter().chain(
        allan_channels::all_taus_cost_note(
            &loaded.channels,
            args.data,
            &args.taus,
            opts.deviations.len(),
        )
        .iter(),
    ) {
        message!("note: {note}");
    }
    let motion = allan_motion::check(&loaded.channels, args.data);
    let moving: Vec<&allan_motion::ImuMotion> = motion.iter().filter(|m| m.moving()).collect();
    for m in &moving {
        message!("warning: {}: {}", args.input.display(), m.sentence());
    }
    if args.kalibr.is_some() && !args.allow_motion && !moving.is_empty() {
        bail!(
            "--kalibr: {}: {} of {} IMUs not at rest ({}): a Kalibr noise model needs a log at \
             rest; nothing written (--allow-motion writes it anyway)",
            args.input.display(),
            moving.len(),
            motion.len(),
            moving
                .iter()
                .map(|m| format!(
                    "{}: {} of {} windows moving",
                    m.imu,
                    m.moving_windows(),
                    m.windows
                ))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let results = analyze(loaded.channels, args.data, &opts)
        .with_context(|| args.input.display().to_string())?;
    let settings = Settings {
        input: args.input.display().to_string(),
        data: args.data,
        taus: args.taus.clone(),
        ci: args.ci,
    };
    // Every output's content first, then every path checked, then all written or none.
    let json_to_stdout = args.json.as_deref().is_some_and(|p| p == Path::new("-"));
    let json = match &args.json {
        Some(_) => {
            let mut doc = to_json(&results, &settings);
            doc["motion"] = allan_motion::to_json(&motion);
            Some(serde_json::to_string_pretty(&doc)? + "\n")
        }
        None => None,
    };
    let series = match &args.plot {
        Some(_) => {
            let series = oadev_series(&results);
            if series.is_empty() {
                bail!("--plot draws OADEV: add oadev to --dev");
            }
            series
        }
        None => Vec::new(),
    };
    let kalibr = match &args.kalibr {
        Some(path) => kalibr_files(&results, &args.input, path, args.kalibr_layout)?,
        None => Vec::new(),
    };
    let mut named: Vec<Named> = [some("--json", &args.json), some("--plot", &args.plot)]
        .into_iter()
        .flatten()
        .collect();
    named.extend(kalibr.iter().map(|(p, _)| Named::new("--kalibr", p)));
    check_outputs(&[Named::new("INPUT", &args.input)], &named)?;
    let mut staged = Staged::new();
    if let (Some(path), Some(text)) = (&args.json, &json)
        && !json_to_stdout
    {
        staged.write(path, text)?;
    }
    if let Some(path) = &args.plot {
        let title = format!("Root Allan variance (OADEV), {}", file_name(&args.input));
        let temp = staged.path_for(path)?;
        plot_allan(&temp, &title, args.ci, &series)
            .with_context(|| format!("--plot {}", path.display()))?;
    }
    for (path, text) in &kalibr {
        staged.write(path, text)?;
    }
    staged.commit()?;
    for (p, _) in &kalibr {
        message!("wrote Kalibr noise model {}", p.display());
    }
    let mut out = std::io::stdout().lock();
    match (&json, json_to_stdout) {
        (Some(text), true) => out.write_all(text.as_bytes())?,
        _ => out.write_all(table_text(&results, &settings).as_bytes())?,
    }
    Ok(ExitCode::SUCCESS)
}
