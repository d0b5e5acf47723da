//! What `info`, `calibrate`, `fuse`, `convert` and `plot` share: which log to open, how, a
//! progress bar, and the reader's counts printed with units.
use std::io::IsTerminal;
use std::path::PathBuf;

use crate::messages::message;
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use mimu_io::{FrameReader, GyroUnit, ReadOptions, ReadStats};

/// Which log to read and how.
#[derive(Debug, Clone, clap::Args)]
pub struct LogArgs {
    /// The log: mimu array CSV, imucal CSV, ROS-style or EuRoC CSV, ROS 2 MCAP, ROS 2 bag (its
    /// directory with metadata.yaml and .db3 or .mcap files, or one .db3), ROS 1 bag (.bag),
    /// OpenShoe packets or mimu binary log (detected from the content). Omit it and give --imu per
    /// IMU instead.
    pub log: Option<PathBuf>,
    /// One file per IMU of one array (ROS-style `t,gx,gy,gz,ax,ay,az` or EuRoC), in IMU order;
    /// repeat once per IMU. They are put on a common time grid.
    #[arg(long = "imu", value_name = "FILE")]
    pub imu: Vec<PathBuf>,
    /// Gyro unit of the log, overriding what it states (deg/s or rad/s).
    #[arg(long, value_parser = parse_unit)]
    pub gyro_unit: Option<GyroUnit>,
    /// Sample rate, Hz: needed for logs indexed by sample number; the grid rate of per-IMU logs
    /// (default: measured). `--rate` as in every command (`--rate-hz` is an alias).
    #[arg(long = "rate", visible_alias = "rate-hz")]
    pub rate_hz: Option<f64>,
    /// Largest gap between two samples of one IMU that is interpolated across on the grid, ms
    /// (default 2.5 grid periods); beyond it the IMU is invalid there, never invented.
    #[arg(long)]
    pub max_gap_ms: Option<f64>,
    /// Unit of a CSV's time column (s, ms, us, ns), overriding the header. Without it the unit
    /// is the header's (`t [ns]`, `t_ns`, `(s)`, a units row), else decided from the values of
    /// the whole column: a fraction means s, whole numbers above 1e15 ns; `mimu info` says which.
    #[arg(long, value_name = "UNIT")]
    pub time_unit: Option<mimu_io::table::units::TimeUnit>,
    /// IMUs whose stamps agree within this many ms (default: 5 % of the median sample interval)
    /// share stamps: their frames are taken as they are, every message kept, no interpolation.
    /// Otherwise (or with --rate / --max-gap-ms) they are put on a common time grid.
    #[arg(long, value_name = "MS")]
    pub sync_tolerance_ms: Option<f64>,
    /// The IMU topics of a ROS log (MCAP, ROS 2 or ROS 1 bag) to read, one IMU each, in this
    /// order; repeat it or give a comma list [default: every sensor_msgs/Imu topic].
    #[arg(long = "topic", value_name = "TOPIC", value_delimiter = ',')]
    pub topic: Vec<String>,
}

fn parse_unit(s: &str) -> Result<GyroUnit, String> {
    s.parse()
}

impl LogArgs {
    /// The files of the log.
    pub fn paths(&self) -> anyhow::Result<Vec<PathBuf>> {
        let mut paths = Vec::new();
        if let Some(log) = &self.log {
            paths.push(log.clone());
        }
        paths.extend(self.imu.iter().cloned());
        if paths.is_empty() {
            bail!("no log given: pass LOG, or --imu FILE once per IMU");
        }
        if self.log.is_some() && !self.imu.is_empty() {
            bail!("give either LOG or --imu FILE per IMU, not both");
        }
        Ok(paths)
    }

    /// The log's files with the argument that named each (`LOG` or `--imu`), for
    /// [`super::paths::check_outputs`].
    pub fn named(&self) -> Vec<super::paths::Named<'_>> {
        let log = self.log.iter().map(|p| super::paths::Named::new("LOG", p));
        let imus = self
            .imu
            .iter()
            .map(|p| super::paths::Named::new("--imu", p));
        log.chain(imus).collect()
    }

    /// Reader options.
    pub fn options(&self) -> anyhow::Result<ReadOptions> {
        if let Some(r) = self.rate_hz
            && !(r.is_finite() && r > 0.0)
        {
            bail!("--rate {r} Hz must be positive");
        }
        if let Some(g) = self.max_gap_ms
            && !(g.is_finite() && g > 0.0)
        {
            bail!("--max-gap-ms {g} ms must be positive");
        }
        if let Some(g) = self.sync_tolerance_ms
            && !(g.is_finite() && g >= 0.0)
        {
            bail!("--sync-tolerance-ms {g} ms must be zero or positive");
        }
        Ok(ReadOptions {
            gyro_unit: self.gyro_unit,
            rate_hz: self.rate_hz,
            max_gap_s: self.max_gap_ms.map(|g| g * 1e-3),
            time_unit: self.time_unit,
            sync_tolerance_s: self.sync_tolerance_ms.map(|g| g * 1e-3),
            topics: self.topic.clone(),
        })
    }

    /// A short name of the log for messages.
    pub fn display(&self) -> String {
        match (&self.log, self.imu.first()) {
            (Some(log), _) => log.display().to_string(),
            (None, Some(first)) => format!("{} (+{} more)", first.display(), self.imu.len() - 1),
            _ => String::new(),
        }
    }

    /// Opens the log.
    pub fn open(&self) -> anyhow::Result<Box<dyn FrameReader>> {
        let paths = self.paths()?;
        let options = self.options()?;
        Ok(mimu_io::open_log(&paths, &options)?)
    }
}

/// A progress bar over the bytes of a log, on stderr, drawn only when stderr is a terminal.
pub fn progress(reader: &dyn FrameReader, what: &str) -> ProgressBar {
    let total = reader.bytes_total();
    if !std::io::stderr().is_terminal() || total == 0 {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {bytes}/{total_bytes} ({eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message(what.to_string());
    bar
}

/// Prints the reader's counts and warnings to stderr.
pub fn report_stats(stats: &ReadStats) {
    let samples = stats.exact + stats.resampled + stats.invalid;
    if stats.resampled > 0 || stats.dropped > 0 || stats.invalid > 0 {
        message!(
            "grid: {} IMU samples taken as they are, {} resampled (interpolated within the gap bound), \
             {} invalid (beyond the gap bound, not invented), {} input samples dropped; {} of {} grid samples",
            stats.exact,
            stats.resampled,
            stats.invalid,
            stats.dropped,
            samples - stats.invalid,
            samples
        );
    }
    if stats.empty_grid_points > 0 {
        message!(
            "grid: {} grid points where no IMU had a sample within the gap bound were left out",
            stats.empty_grid_points
        );
    }
    if stats.skipped_bytes > 0 || stats.bad_records > 0 {
        message!(
            "binary: {} bytes skipped to resynchronise, {} bad records",
            stats.skipped_bytes,
            stats.bad_records
        );
    }
    for w in &stats.warnings {
        message!("warning: {w}");
    }
    if stats.more_warnings > 0 {
        message!("warning: {} more warnings not shown", stats.more_warnings);
    }
}

/// The window `--from-s`/`--to-s` of `mimu calibrate` and `mimu compare` (seconds after the
/// log's first sample, `[from, to)`), checked on its own: each a time of 0 s or more, the start
/// before the end. Whether it lies within the log is checked once the log is read.
pub fn check_window(from_s: Option<f64>, to_s: Option<f64>) -> anyhow::Result<()> {
    for (name, v) in [("--from-s", from_s), ("--to-s", to_s)] {
        if let Some(v) = v
            && !(v.is_finite() && v >= 0.0)
        {
            bail!("{name} {v} s must be a time of 0 s or more after the log's first sample");
        }
    }
    if let (Some(a), Some(b)) = (from_s, to_s)
        && a >= b
    {
        bail!("--from-s {a} s must be before --to-s {b} s");
    }
    Ok(())
}

/// Loads imucal-style sections (`{"name": {"start": i, "end": j}, ...}`, sample indices) and
/// returns the `[start, end)` ranges of `names` (all sections if `names` is empty).
pub fn sections(
    path: &std::path::Path,
    names: &[String],
) -> anyhow::Result<Vec<mimu::calibrate::Section>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let obj = value
        .as_object()
        .with_context(|| format!("{}: expected an object of sections", path.display()))?;
    let mut out = Vec::new();
    let wanted: Vec<String> = if names.is_empty() {
        obj.keys().cloned().collect()
    } else {
        names.to_vec()
    };
    for name in wanted {
        let s = obj
            .get(&name)
            .with_context(|| format!("{}: no section `{name}`", path.display()))?;
        let get = |k: &str| {
            s.get(k)
                .and_then(serde_json::Value::as_u64)
                .with_context(|| {
                    format!(
                        "{}: section `{name}` needs an integer `{k}`",
                        path.display()
                    )
                })
        };
        let (start, end) = (get("start")?, get("end")?);
        if end <= start {
            bail!(
                "{}: section `{name}` is empty ({start}..{end})",
                path.display()
            );
        }
        out.push(mimu::calibrate::Section { name, start, end });
    }
    Ok(out)
}
