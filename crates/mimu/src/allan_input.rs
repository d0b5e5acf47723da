//! How the Allan analysis reads the logs that are not its own CSV: mimu-io's formats, and single-IMU
//! streams with nanosecond stamps taken sample by sample.
use std::path::Path;

use mimu_allan::input::{Channel, Table, rate_contradicts};
use mimu_io::per_imu::SampleStream;

use crate::error::{Result, fail};

/// Intervals longer than this many median intervals are gaps (mimu-io's own gap bound for its
/// grid is 2.5 periods).
const GAP_PERIODS: f64 = 2.5;
/// Intervals longer than this many median intervals are counted and reported as likely missed
/// samples (shorter ones are stamp jitter).
const MISSED_PERIODS: f64 = 1.5;

/// What to do with a gap in a stamped log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnGap {
    /// Refuse the log, naming the gap.
    Error,
    /// Analyse the longest stretch without a gap, and say which it is.
    Longest,
}

/// Gaps and likely missed samples of a stamped series, found as it is read (memory: the gaps,
/// not the stamps). The median interval is that of the first 1024 intervals.
struct GapTracker {
    n: usize,
    first_ns: i64,
    prev_ns: i64,
    probe: Vec<Interval>,
    median_ns: Option<i64>,
    gaps: Vec<Interval>,
    missed: Vec<usize>,
}

/// The interval ending at sample `k` (0-based), from `prev_ns` to `t_ns`, on line `line`.
#[derive(Debug, Clone, Copy)]
struct Interval {
    k: usize,
    prev_ns: i64,
    t_ns: i64,
    line: u64,
}

impl Interval {
    fn ns(&self) -> i64 {
        self.t_ns - self.prev_ns
    }
}

const MEDIAN_PROBE: usize = 1024;

impl GapTracker {
    fn new() -> Self {
        GapTracker {
            n: 0,
            first_ns: 0,
            prev_ns: 0,
            probe: Vec::new(),
            median_ns: None,
            gaps: Vec::new(),
            missed: Vec::new(),
        }
    }

    fn add(&mut self, t_ns: i64, line: u64) {
        if self.n == 0 {
            self.first_ns = t_ns;
        } else {
            let iv = Interval {
                k: self.n,
                prev_ns: self.prev_ns,
                t_ns,
                line,
            };
            match self.median_ns {
                Some(m) => self.classify(iv, m),
                None => {
                    self.probe.push(iv);
                    if self.probe.len() == MEDIAN_PROBE {
                        self.settle();
                    }
                }
            }
        }
        self.prev_ns = t_ns;
        self.n += 1;
    }

    fn classify(&mut self, iv: Interval, median: i64) {
        let d = iv.ns() as f64;
        if d > GAP_PERIODS * median as f64 {
            self.gaps.push(iv);
        } else if d > MISSED_PERIODS * median as f64 {
            self.missed.push(iv.k);
        }
    }

    fn settle(&mut self) {
        if self.median_ns.is_some() || self.probe.is_empty() {
            return;
        }
        let mut d: Vec<i64> = self.probe.iter().map(Interval::ns).collect();
        let mid = d.len() / 2;
        let m = *d.select_nth_unstable(mid).1;
        self.median_ns = Some(m);
        for iv in std::mem::take(&mut self.probe) {
            self.classify(iv, m);
        }
    }
}

/// Where a stamped series is analysed: the samples `[lo, hi)` and their rate.
struct Stretch {
    lo: usize,
    hi: usize,
    rate_hz: f64,
}

/// Applies the gap rule to a stamped series: a gap (an interval over 2.5 median intervals) is
/// an error naming it (file line when known), or with [`OnGap::Longest`] the longest stretch
/// between gaps is kept (with a note). The rate is the mean rate of the samples kept, from
/// integer stamps (or `rate_hz`, which must agree with it within 1 %). Intervals over 1.5
/// median intervals (likely missed samples) are counted in a note.
fn stretch(
    path: &Path,
    mut g: GapTracker,
    rate_hz: Option<f64>,
    on_gap: OnGap,
    notes: &mut Vec<String>,
) -> Result<Stretch> {
    g.settle();
    let n = g.n;
    if n < 3 {
        fail!("{}: {n} sample(s): too short for any tau", path.display());
    }
    let median = g.median_ns.unwrap_or(1).max(1) as f64;
    let from_start = |t_ns: i64| (t_ns - g.first_ns) as f64 * 1e-9;
    let describe = |iv: &Interval| {
        let at = if iv.line > 0 {
            format!("line {}, ", iv.line)
        } else {
            String::new()
        };
        format!(
            "{at}{:.4} s ({:.1} median intervals) after sample {} (t = {:.6} s from the start)",
            iv.ns() as f64 * 1e-9,
            iv.ns() as f64 / median,
            iv.k,
            from_start(iv.prev_ns)
        )
    };
    let (lo, hi, t_lo, t_hi) = if g.gaps.is_empty() {
        (0, n, g.first_ns, g.prev_ns)
    } else {
        if on_gap == OnGap::Error {
            let widest = g.gaps.iter().max_by_key(|iv| iv.ns()).unwrap_or(&g.gaps[0]);
            let at = if widest.line > 0 {
                format!("{}:line {}: a gap", path.display(), widest.line)
            } else {
                format!("{}: a gap", path.display())
            };
            fail!(
                "{at}: {} gap(s), the widest {}: Allan deviations need a continuous log (--on-gap longest analyses the longest stretch between gaps)",
                g.gaps.len(),
                describe(widest)
            );
        }
        // stretches between gaps: [start sample, end sample), start stamp, end stamp
        let mut best = (0usize, 0usize, 0i64, 0i64);
        let (mut start, mut t_start) = (0usize, g.first_ns);
        for iv in g.gaps.iter().chain(std::iter::once(&Interval {
            k: n,
            prev_ns: g.prev_ns,
            t_ns: g.prev_ns,
            line: 0,
        })) {
            if iv.k - start > best.1 - best.0 {
                best = (start, iv.k, t_start, iv.prev_ns);
            }
            start = iv.k;
            t_start = iv.t_ns;
        }
        let (lo, hi, t_lo, t_hi) = best;
        notes.push(format!(
            "{}: {} gap(s) (the first {}); analysing the longest stretch without one: samples {}..{} ({} samples, t = {:.3} .. {:.3} s from the start)",
            path.display(),
            g.gaps.len(),
            describe(&g.gaps[0]),
            lo + 1,
            hi,
            hi - lo,
            from_start(t_lo),
            from_start(t_hi)
        ));
        (lo, hi, t_lo, t_hi)
    };
    if hi - lo < 3 {
        fail!(
            "{}: the longest stretch without a gap has {} samples",
            path.display(),
            hi - lo
        );
    }
    let from_stamps = (hi - lo - 1) as f64 * 1e9 / (t_hi - t_lo) as f64;
    let rate = match rate_hz {
        Some(r) if rate_contradicts(r, from_stamps) => fail!(
            "{}: --rate {r} Hz contradicts the time stamps ({from_stamps:.6} Hz over {} samples)",
            path.display(),
            hi - lo
        ),
        Some(r) => r,
        None => from_stamps,
    };
    let missed = g.missed.iter().filter(|&&k| k > lo && k < hi).count();
    if missed > 0 {
        notes.push(format!(
            "{}: {missed} of {} intervals exceed {MISSED_PERIODS} median intervals (missed samples or stamp jitter); the samples are analysed as evenly spaced at {rate:.4} Hz",
            path.display(),
            hi - lo - 1
        ));
    }
    Ok(Stretch {
        lo,
        hi,
        rate_hz: rate,
    })
}

/// Channels of `cols` cut to the stretch `s`.
fn cut(cols: Vec<Channel>, s: &Stretch) -> Vec<Channel> {
    cols.into_iter()
        .map(|mut c| {
            c.samples.truncate(s.hi);
            c.samples.drain(..s.lo);
            c
        })
        .collect()
}

/// Reads one single-IMU stream with nanosecond stamps (an MCAP IMU topic; rad/s and m/s^2)
/// sample by sample, as they are: putting them on a grid would interpolate, and interpolation
/// lowers white noise, so the ARW would read low. Gaps and the rate as in `stretch`.
pub fn read_stream(
    path: &Path,
    prefix: Option<&str>,
    mut stream: Box<dyn SampleStream>,
    rate_hz: Option<f64>,
    on_gap: OnGap,
    notes: &mut Vec<String>,
) -> Result<Table> {
    let path_owned = match prefix {
        Some(p) => std::path::PathBuf::from(format!("{} ({p})", path.display())),
        None => path.to_path_buf(),
    };
    let path = path_owned.as_path();
    let accel = stream.has_accel();
    let gyro_unit = stream.gyro_unit().to_string();
    let names = ["gx", "gy", "gz", "ax", "ay", "az"];
    let mut cols: Vec<Channel> = (0..if accel { 6 } else { 3 })
        .map(|k| Channel {
            name: match prefix {
                Some(p) => format!("{p}_{}", names[k]),
                None => names[k].to_string(),
            },
            unit: Some(if k < 3 {
                gyro_unit.clone()
            } else {
                "m/s^2".into()
            }),
            assumed_unit: None,
            samples: Vec::new(),
        })
        .collect();
    let mut gaps = GapTracker::new();
    while let Some(s) = stream.next_sample()? {
        gaps.add(s.t_ns, 0);
        for a in 0..3 {
            cols[a].samples.push(s.gyro[a]);
            if accel {
                cols[3 + a].samples.push(s.accel[a]);
            }
        }
    }
    let s = stretch(path, gaps, rate_hz, on_gap, notes)?;
    Ok(Table {
        channels: cut(cols, &s),
        rate_hz: s.rate_hz,
    })
}

/// Reads a text log through mimu-io's one table reader: a CSV from any tool (separator, BOM,
/// quotes, units in the header or a units row; see `mimu_io::table`), or plain numbers one per
/// line. Every column but the time is a channel (`columns` picks and orders them; the others
/// are not parsed). With a time column, its integer-ns stamps give the rate and the gaps (as in
/// `stretch`); without one, `rate_hz` is needed. A gyro or accelerometer column without a
/// unit gets the unit mimu-io assumes for the file's layout, with a note.
pub fn read_csv(
    path: &Path,
    rate_hz: Option<f64>,
    columns: Option<&[String]>,
    time_unit: Option<mimu_io::table::units::TimeUnit>,
    on_gap: OnGap,
    notes: &mut Vec<String>,
) -> Result<Table> {
    use mimu_io::table::names::{Quantity, Role};
    use mimu_io::table::{TableOptions, TableReader, TimeSource};
    let mut t = TableReader::open(
        path,
        &TableOptions {
            time_unit,
            time_as_text: false,
            ..TableOptions::default()
        },
    )?;
    let header: Vec<mimu_io::table::Column> = t.columns().to_vec();
    let is_time = |c: &mimu_io::table::Column| matches!(c.role, Role::Time(_));
    let wanted: Vec<usize> = match columns {
        Some(names) => {
            let mut v = Vec::new();
            for want in names {
                match header.iter().position(|c| &c.name == want) {
                    Some(k) => v.push(k),
                    None => fail!(
                        "{}:line {}: no column '{want}' (the header has: {})",
                        path.display(),
                        t.header_line(),
                        header
                            .iter()
                            .map(|c| c.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                }
            }
            v
        }
        None => (0..header.len())
            .filter(|&k| !is_time(&header[k]))
            .collect(),
    };
    if wanted.is_empty() {
        fail!("{}: no channel columns besides the time", path.display());
    }
    let assumed = mimu_io::csv_array::assumed_gyro_unit(&header, t.setting("gyro_unit"));
    let mut cols: Vec<Channel> = wanted
        .iter()
        .map(|&k| {
            let c = &header[k];
            let unit = c
                .unit
                .map(|u| u.to_string())
                .or_else(|| c.unit_text.clone());
            let assumed_unit = match (&unit, c.role) {
                (None, Role::Channel { quantity, .. }) => Some(match quantity {
                    Quantity::Gyro => assumed.to_string(),
                    Quantity::Accel => "m/s^2".to_string(),
                }),
                _ => None,
            };
            Channel {
                name: c.name.clone(),
                unit,
                assumed_unit,
                samples: Vec::new(),
            }
        })
        .collect();
    let stamped = !matches!(t.time_source(), TimeSource::None);
    let mut gaps = GapTracker::new();
    // blocks of rows parsed on every core, handed over in file order
    t.read_blocks(&wanted, 0, |block| {
        for (&ns, &line) in block.t_ns.iter().zip(&block.lines) {
            gaps.add(ns, line);
        }
        for (c, v) in cols.iter_mut().zip(&block.values) {
            c.samples.extend_from_slice(v);
        }
        Ok(())
    })?;
    if !stamped {
        let Some(rate) = rate_hz else {
            fail!(
                "{}: {}",
                path.display(),
                if t.is_plain() {
                    "plain text needs --rate HZ"
                } else {
                    "no time column: give --rate HZ"
                }
            );
        };
        if cols[0].samples.is_empty() {
            fail!("{}: no data rows", path.display());
        }
        return Ok(Table {
            channels: cols,
            rate_hz: rate,
        });
    }
    let s = stretch(path, gaps, rate_hz, on_gap, notes)?;
    Ok(Table {
        channels: cut(cols, &s),
        rate_hz: s.rate_hz,
    })
}

/// A single-IMU stream and the prefix of its channel names (none when it is the log's only one).
pub type NamedStream = (Option<String>, Box<dyn SampleStream>);

/// The single-IMU streams of a log with nanosecond stamps, each with the channel-name prefix it
/// gets (none when there is one stream): the IMU topics of a ROS log (MCAP, ROS 2 bag, ROS 1
/// bag), every one or those of `topics` (CSVs are read by [`read_csv`]). `None` for any other input (where `topics` must be empty).
pub fn stamped_streams(path: &Path, topics: &[String]) -> Result<Option<Vec<NamedStream>>> {
    use mimu_io::Format;
    let format = mimu_io::detect(path);
    let streams: Vec<Box<dyn SampleStream>> = match format {
        Ok(Format::Mcap) => mimu_io::mcap_imu::open_topics(path, topics)?,
        Ok(Format::Ros2Bag) => mimu_io::ros2_bag::open_topics(path, topics)?,
        Ok(Format::Ros1Bag) => mimu_io::ros1_bag::open_topics(path, topics)?,
        // a directory that is not a bag: the same one-line error as the other commands
        Err(e) if path.is_dir() => return Err(e.into()),
        Ok(other) if !topics.is_empty() => fail!(
            "{}: --topic is for ROS logs (MCAP, ROS 2 or ROS 1 bag); this is a {other}",
            path.display()
        ),
        Err(_) if !topics.is_empty() => fail!(
            "{}: --topic is for ROS logs (MCAP, ROS 2 or ROS 1 bag)",
            path.display()
        ),
        _ => return Ok(None),
    };
    let one = streams.len() == 1;
    Ok(Some(
        streams
            .into_iter()
            .map(|s| {
                let prefix = (!one).then(|| s.name().trim_matches('/').replace('/', "_"));
                (prefix, s)
            })
            .collect(),
    ))
}

/// True for the binary log formats of mimu-io whose IMUs share one clock (read by
/// [`read_log`]).
pub fn is_framed_binary(path: &Path) -> bool {
    matches!(
        mimu_io::detect(path),
        Ok(mimu_io::Format::MimuLog | mimu_io::Format::OpenShoe)
    )
}

/// Reads the other log formats of mimu-io (the binary mimu log and OpenShoe packets, whose IMUs
/// share one clock; the stamped streams go through [`read_stream`]) into one channel per IMU
/// axis: `imu0_gx` .. and `imu0_ax` .. when there are accelerometers. A log with gaps beyond the
/// reader's gap bound is refused: Allan deviations need a continuous record.
pub fn read_log(path: &Path, rate_hz: Option<f64>) -> Result<mimu_allan::input::Table> {
    let options = mimu_io::ReadOptions {
        rate_hz,
        ..Default::default()
    };
    let mut reader = mimu_io::open_log(&[path.to_path_buf()], &options)?;
    let meta = reader.meta().clone();
    let mut frame = mimu_io::Frame::for_meta(&meta);
    let n_imu = meta.imu_count;
    let accel = meta.accel_unit;
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); n_imu * if accel.is_some() { 6 } else { 3 }];
    let (mut t_first, mut t_last, mut count) = (0.0, 0.0, 0u64);
    while reader.next_frame(&mut frame)? {
        if let Some(i) = frame.valid.iter().position(|v| !v) {
            fail!(
                "{}: IMU {} has a gap at t = {} s: Allan deviations need a continuous log",
                path.display(),
                meta.imu_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| i.to_string()),
                frame.t_s()
            );
        }
        for i in 0..n_imu {
            for a in 0..3 {
                cols[i * 3 + a].push(frame.gyro[i][a]);
                if accel.is_some() {
                    cols[n_imu * 3 + i * 3 + a].push(frame.accel[i][a]);
                }
            }
        }
        if count == 0 {
            t_first = frame.t_s();
        }
        t_last = frame.t_s();
        count += 1;
    }
    let rate = match (rate_hz, meta.nominal_rate_hz) {
        (Some(r), _) => r,
        (None, Some(r)) => r,
        (None, None) if count >= 2 && t_last > t_first => (count - 1) as f64 / (t_last - t_first),
        _ => fail!("{}: the log states no rate: give --rate HZ", path.display()),
    };
    let mut channels = Vec::new();
    for (k, samples) in cols.into_iter().enumerate() {
        let (i, a, is_acc) = if k < n_imu * 3 {
            (k / 3, k % 3, false)
        } else {
            ((k - n_imu * 3) / 3, k % 3, true)
        };
        let imu = meta
            .imu_names
            .get(i)
            .cloned()
            .unwrap_or_else(|| format!("imu{i}"));
        let axis = ["x", "y", "z"][a];
        let (name, unit) = match (is_acc, accel) {
            (true, Some(u)) => (format!("{imu}_a{axis}"), u.to_string()),
            _ => (format!("{imu}_g{axis}"), meta.gyro_unit.to_string()),
        };
        channels.push(mimu_allan::input::Channel {
            name,
            unit: Some(unit),
            assumed_unit: None,
            samples,
        });
    }
    Ok(mimu_allan::input::Table {
        channels,
        rate_hz: rate,
    })
}
