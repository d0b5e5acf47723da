//! How `mimu allan` reads the logs that are not its own CSV: mimu-io's formats, and single-IMU
//! streams with nanosecond stamps taken sample by sample.
use std::path::Path;

use anyhow::bail;
use mimu_allan::input::{Channel, Table, rate_contradicts};
use mimu_io::per_imu::{PerImuCsv, SampleStream};

/// Intervals longer than this many median intervals are gaps (mimu-io's own gap bound for its
/// grid is 2.5 periods).
const GAP_PERIODS: f64 = 2.5;
/// Intervals longer than this many median intervals are counted and reported as likely missed
/// samples (shorter ones are stamp jitter).
const MISSED_PERIODS: f64 = 1.5;

/// What to do with a gap in a stamped log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OnGap {
    /// Refuse the log, naming the gap.
    Error,
    /// Analyse the longest stretch without a gap, and say which it is.
    Longest,
}

/// Reads one single-IMU stream with nanosecond stamps (a ROS-style `t,gx,gy,gz[,ax,ay,az]` or
/// EuRoC CSV, or an MCAP IMU topic; rad/s and m/s^2) sample by sample, as they are: putting them on a grid would interpolate,
/// and interpolation lowers white noise, so the ARW would read low.
///
/// A gap is an interval over 2.5 median intervals: an error, or with [`OnGap::Longest`] the
/// longest stretch between gaps is kept (with a note). The rate is the mean rate of the
/// samples kept (or `rate_hz`, which must agree with it within 1 %). Intervals over 1.5 median
/// intervals (likely missed samples) are counted in a note.
pub(super) fn read_stream(
    path: &Path,
    prefix: Option<&str>,
    mut stream: Box<dyn SampleStream>,
    rate_hz: Option<f64>,
    on_gap: OnGap,
) -> anyhow::Result<Table> {
    let path_owned = match prefix {
        Some(p) => std::path::PathBuf::from(format!("{} ({p})", path.display())),
        None => path.to_path_buf(),
    };
    let path = path_owned.as_path();
    let accel = stream.has_accel();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); if accel { 6 } else { 3 }];
    let mut stamps: Vec<i64> = Vec::new();
    while let Some(s) = stream.next_sample()? {
        stamps.push(s.t_ns);
        for a in 0..3 {
            cols[a].push(s.gyro[a]);
            if accel {
                cols[3 + a].push(s.accel[a]);
            }
        }
    }
    let n = stamps.len();
    if n < 3 {
        bail!("{}: {n} sample(s): too short for any tau", path.display());
    }
    let mut sorted: Vec<i64> = stamps.windows(2).map(|w| w[1] - w[0]).collect();
    let mid = sorted.len() / 2;
    let median = *sorted.select_nth_unstable(mid).1 as f64;
    drop(sorted);
    let at_s = |k: usize| (stamps[k] - stamps[0]) as f64 * 1e-9;
    // gaps end at these sample indices
    let gaps: Vec<usize> = (1..n)
        .filter(|&k| (stamps[k] - stamps[k - 1]) as f64 > GAP_PERIODS * median)
        .collect();
    let (lo, hi) = if gaps.is_empty() {
        (0, n)
    } else {
        let describe = |k: usize| {
            format!(
                "{:.4} s ({:.1} median intervals) after sample {} (t = {:.6} s from the start)",
                (stamps[k] - stamps[k - 1]) as f64 * 1e-9,
                (stamps[k] - stamps[k - 1]) as f64 / median,
                k,
                at_s(k - 1)
            )
        };
        if on_gap == OnGap::Error {
            let widest = gaps
                .iter()
                .copied()
                .max_by_key(|&k| stamps[k] - stamps[k - 1])
                .unwrap_or(gaps[0]);
            bail!(
                "{}: {} gap(s), the widest {}: Allan deviations need a continuous log (--on-gap longest analyses the longest stretch between gaps)",
                path.display(),
                gaps.len(),
                describe(widest)
            );
        }
        let bounds: Vec<usize> = std::iter::once(0)
            .chain(gaps.iter().copied())
            .chain(std::iter::once(n))
            .collect();
        let (lo, hi) = bounds
            .windows(2)
            .map(|w| (w[0], w[1]))
            .max_by_key(|(a, b)| b - a)
            .unwrap_or((0, n));
        eprintln!(
            "note: {}: {} gap(s) (the first {}); analysing the longest stretch without one: samples {}..{} ({} samples, t = {:.3} .. {:.3} s from the start)",
            path.display(),
            gaps.len(),
            describe(gaps[0]),
            lo + 1,
            hi,
            hi - lo,
            at_s(lo),
            at_s(hi - 1)
        );
        (lo, hi)
    };
    if hi - lo < 3 {
        bail!(
            "{}: the longest stretch without a gap has {} samples",
            path.display(),
            hi - lo
        );
    }
    let from_stamps = (hi - lo - 1) as f64 / ((stamps[hi - 1] - stamps[lo]) as f64 * 1e-9);
    let rate = match rate_hz {
        Some(r) if rate_contradicts(r, from_stamps) => bail!(
            "{}: --rate {r} Hz contradicts the time stamps ({from_stamps:.6} Hz over {} samples)",
            path.display(),
            hi - lo
        ),
        Some(r) => r,
        None => from_stamps,
    };
    let missed = (lo + 1..hi)
        .filter(|&k| (stamps[k] - stamps[k - 1]) as f64 > MISSED_PERIODS * median)
        .count();
    if missed > 0 {
        eprintln!(
            "note: {}: {missed} of {} intervals exceed {MISSED_PERIODS} median intervals (missed samples or stamp jitter); the samples are analysed as evenly spaced at {rate:.4} Hz",
            path.display(),
            hi - lo - 1
        );
    }
    let names = ["gx", "gy", "gz", "ax", "ay", "az"];
    let channels = cols
        .into_iter()
        .enumerate()
        .map(|(k, mut samples)| {
            samples.truncate(hi);
            samples.drain(..lo);
            Channel {
                name: match prefix {
                    Some(p) => format!("{p}_{}", names[k]),
                    None => names[k].to_string(),
                },
                unit: Some(if k < 3 { "rad/s" } else { "m/s^2" }.to_string()),
                samples,
            }
        })
        .collect();
    Ok(Table {
        channels,
        rate_hz: rate,
    })
}

/// A single-IMU stream and the prefix of its channel names (none when it is the log's only one).
pub(super) type NamedStream = (Option<String>, Box<dyn SampleStream>);

/// The single-IMU streams of a log with nanosecond stamps, each with the channel-name prefix it
/// gets (none when there is one stream): a ROS-style or EuRoC per-IMU CSV stamped in ns (see
/// [`first_stamp_is_whole`]), or the IMU topics of a ROS log (MCAP, ROS 2 bag, ROS 1 bag):
/// every one, or those of `topics`. `None` for any other input (where `topics` must be empty).
pub(super) fn stamped_streams(
    path: &Path,
    topics: &[String],
) -> anyhow::Result<Option<Vec<NamedStream>>> {
    use mimu_io::Format;
    let format = mimu_io::detect(path);
    let streams: Vec<Box<dyn SampleStream>> = match format {
        Ok(Format::Mcap) => mimu_io::mcap_imu::open_topics(path, topics)?,
        Ok(Format::Ros2Bag) => mimu_io::ros2_bag::open_topics(path, topics)?,
        Ok(Format::Ros1Bag) => mimu_io::ros1_bag::open_topics(path, topics)?,
        // a directory that is not a bag: the same one-line error as the other commands
        Err(e) if path.is_dir() => return Err(e.into()),
        Ok(other) if !topics.is_empty() => bail!(
            "{}: --topic is for ROS logs (MCAP, ROS 2 or ROS 1 bag); this is a {other}",
            path.display()
        ),
        Err(_) if !topics.is_empty() => bail!(
            "{}: --topic is for ROS logs (MCAP, ROS 2 or ROS 1 bag)",
            path.display()
        ),
        Ok(Format::RosCsv | Format::Euroc) if first_stamp_is_whole(path) => {
            vec![Box::new(PerImuCsv::open(path)?)]
        }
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

/// True when the first data row of a per-IMU CSV in mimu-io's ROS or EuRoC layout
/// (`t,gx,gy,gz[,ax,ay,az]`) has a whole number of nanoseconds as its stamp (no `.` or
/// exponent). The same header with `t` in seconds is this command's own CSV.
fn first_stamp_is_whole(path: &Path) -> bool {
    use std::io::BufRead as _;
    let Ok(f) = std::fs::File::open(path) else {
        return false;
    };
    let mut header_seen = false;
    for line in std::io::BufReader::new(f).lines().map_while(Result::ok) {
        let l = line.trim();
        if l.is_empty() || (l.starts_with('#') && header_seen) {
            continue;
        }
        if !header_seen {
            header_seen = true;
            continue;
        }
        let t = l.split(',').next().unwrap_or("").trim();
        return !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
    }
    false
}

pub(super) fn is_other_format(e: &mimu_allan::AllanError) -> bool {
    matches!(e, mimu_allan::AllanError::Input { reason, .. }
        if reason.contains("not UTF-8") || reason.contains("needs a header row"))
}

/// Reads the other log formats of mimu-io (the binary mimu log and OpenShoe packets, whose IMUs
/// share one clock; the stamped streams go through [`read_stream`]) into one channel per IMU
/// axis: `imu0_gx` .. and `imu0_ax` .. when there are accelerometers. A log with gaps beyond the
/// reader's gap bound is refused: Allan deviations need a continuous record.
pub(super) fn read_log(
    path: &Path,
    rate_hz: Option<f64>,
) -> anyhow::Result<mimu_allan::input::Table> {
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
            bail!(
                "{}: IMU {} has a gap at t = {} s: Allan deviations need a continuous log",
                path.display(),
                meta.imu_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| i.to_string()),
                frame.t_s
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
            t_first = frame.t_s;
        }
        t_last = frame.t_s;
        count += 1;
    }
    let rate = match (rate_hz, meta.nominal_rate_hz) {
        (Some(r), _) => r,
        (None, Some(r)) => r,
        (None, None) if count >= 2 && t_last > t_first => (count - 1) as f64 / (t_last - t_first),
        _ => bail!("{}: the log states no rate: give --rate HZ", path.display()),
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
            samples,
        });
    }
    Ok(mimu_allan::input::Table {
        channels,
        rate_hz: rate,
    })
}
