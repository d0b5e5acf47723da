//! Several single-IMU streams that share stamps (a lock-step array, one topic per IMU) joined
//! frame by frame as they are: no grid, no interpolation, every message kept.
//!
//! The streams share stamps when, over their first 1024 samples, at least 99 % of every
//! stream's stamps have a partner in the first stream within the tolerance (default
//! [`DEFAULT_SYNC_TOLERANCE`] of the median interval). Then each frame is the earliest pending
//! stamp `t`; every stream whose next stamp is within `[t, t + tolerance]` gives its sample to
//! the frame, the others are invalid there (a dropped message is never invented). Streams that
//! do not share stamps go to [`crate::grid::GridReader`].
use std::collections::VecDeque;

use crate::error::Result;
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::per_imu::{ImuSample, SampleStream};
use crate::stream_stats::StreamStats;

/// Default tolerance, as a fraction of the median sample interval, within which the stamps of
/// the IMUs of one frame count as the same.
pub const DEFAULT_SYNC_TOLERANCE: f64 = 0.05;
/// Samples per stream looked at to decide whether the streams share stamps.
const PROBE: usize = 1024;

struct Lane {
    stream: Box<dyn SampleStream>,
    buffered: VecDeque<ImuSample>,
    ended: bool,
    factor: f64,
    tally: StreamStats,
}

impl Lane {
    fn head(&mut self) -> Result<Option<&ImuSample>> {
        if self.buffered.is_empty() && !self.ended {
            match self.stream.next_sample()? {
                Some(s) => {
                    self.tally.add(s.t_ns);
                    self.buffered.push_back(s);
                }
                None => self.ended = true,
            }
        }
        Ok(self.buffered.front())
    }
}

/// Reads up to 1024 samples of each stream (kept for reading) and returns their stamps.
pub(crate) fn probe(streams: &mut [Box<dyn SampleStream>]) -> Result<Vec<Vec<ImuSample>>> {
    let mut out = Vec::new();
    for s in streams.iter_mut() {
        let mut v = Vec::new();
        while v.len() < PROBE {
            match s.next_sample()? {
                Some(x) => v.push(x),
                None => break,
            }
        }
        out.push(v);
    }
    Ok(out)
}

/// The median interval [ns] of the first probe with at least two samples.
pub(crate) fn median_interval_ns(probes: &[Vec<ImuSample>]) -> Option<i64> {
    let p = probes.iter().find(|p| p.len() >= 2)?;
    let mut d: Vec<i64> = p.windows(2).map(|w| w[1].t_ns - w[0].t_ns).collect();
    let mid = d.len() / 2;
    Some(*d.select_nth_unstable(mid).1)
}

/// Whether every probe's stamps match the first probe's within `tol_ns` (99 % of them).
pub(crate) fn share_stamps(probes: &[Vec<ImuSample>], tol_ns: i64) -> bool {
    let Some(first) = probes.first() else {
        return false;
    };
    if probes.len() < 2 || first.is_empty() {
        return false;
    }
    probes[1..].iter().all(|p| {
        if p.is_empty() {
            return false;
        }
        let (mut i, mut matched) = (0, 0usize);
        for s in p {
            while i < first.len() && first[i].t_ns < s.t_ns - tol_ns {
                i += 1;
            }
            if i < first.len() && (first[i].t_ns - s.t_ns).abs() <= tol_ns {
                matched += 1;
            }
        }
        // the shorter probe bounds the count: a stream may start later or end sooner
        let n = p.len().min(first.len());
        matched as f64 >= 0.99 * n as f64
    })
}

/// A [`FrameReader`] over streams that share stamps.
pub struct MergeReader {
    lanes: Vec<Lane>,
    meta: LogMeta,
    tol_ns: i64,
    stats: ReadStats,
    /// largest spread of stamps within one frame [ns]
    max_spread_ns: i64,
}

impl MergeReader {
    /// Joins `streams` (IMU `i` is `streams[i]`) whose first samples are `probes` (already read
    /// from them), with a tolerance of `tol_ns`.
    pub(crate) fn new(
        streams: Vec<Box<dyn SampleStream>>,
        probes: Vec<Vec<ImuSample>>,
        format: Format,
        tol_ns: i64,
    ) -> Self {
        let gyro_unit = streams.first().map_or(GyroUnit::RadPerS, |s| s.gyro_unit());
        let has_accel = streams.iter().all(|s| s.has_accel());
        let names: Vec<String> = streams.iter().map(|s| s.name().to_string()).collect();
        let lanes: Vec<Lane> = streams
            .into_iter()
            .zip(probes)
            .map(|(stream, probe)| {
                let mut tally = StreamStats::new(stream.name());
                for s in &probe {
                    tally.add(s.t_ns);
                }
                Lane {
                    factor: stream.gyro_unit().factor_to(gyro_unit),
                    stream,
                    buffered: probe.into(),
                    ended: false,
                    tally,
                }
            })
            .collect();
        let rate = median_rate(&lanes);
        MergeReader {
            meta: LogMeta {
                format,
                imu_count: lanes.len(),
                gyro_unit,
                accel_unit: has_accel.then_some(AccelUnit::MPerS2),
                nominal_rate_hz: rate,
                imu_names: names,
                time_note: Some(format!(
                    "the IMUs share stamps (within {:.3} ms): frames taken as they are, no grid",
                    tol_ns as f64 * 1e-6
                )),
                interpolated: false,
                notes: Vec::new(),
            },
            lanes,
            tol_ns,
            stats: ReadStats::default(),
            max_spread_ns: 0,
        }
    }

    /// The tolerance \[ns\].
    pub fn tolerance_ns(&self) -> i64 {
        self.tol_ns
    }
}

/// The median over lanes of the mean rate of their probes [Hz], from integer stamps.
fn median_rate(lanes: &[Lane]) -> Option<f64> {
    let mut r: Vec<f64> = lanes
        .iter()
        .filter_map(|l| l.tally.mean_rate_hz())
        .collect();
    r.sort_by(f64::total_cmp);
    r.get(r.len() / 2).copied()
}

impl FrameReader for MergeReader {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        let mut t = None;
        for lane in &mut self.lanes {
            if let Some(s) = lane.head()? {
                t = Some(t.map_or(s.t_ns, |m: i64| m.min(s.t_ns)));
            }
        }
        let Some(t) = t else {
            return Ok(false);
        };
        let has_accel = self.meta.has_accel();
        let n = self.lanes.len();
        frame.gyro.resize(n, [0.0; 3]);
        frame.valid.resize(n, false);
        if has_accel {
            frame.accel.resize(n, [0.0; 3]);
        }
        let mut latest = t;
        for (i, lane) in self.lanes.iter_mut().enumerate() {
            match lane.buffered.front() {
                Some(s) if s.t_ns <= t + self.tol_ns => {
                    latest = latest.max(s.t_ns);
                    frame.gyro[i] = s.gyro.map(|v| v * lane.factor);
                    if has_accel {
                        frame.accel[i] = s.accel;
                    }
                    frame.valid[i] = true;
                    lane.buffered.pop_front();
                    self.stats.exact += 1;
                }
                _ => {
                    frame.valid[i] = false;
                    frame.gyro[i] = [0.0; 3];
                    self.stats.invalid += 1;
                }
            }
        }
        self.max_spread_ns = self.max_spread_ns.max(latest - t);
        frame.t_ns = t;
        self.stats.frames += 1;
        Ok(true)
    }

    fn stats(&self) -> ReadStats {
        let mut s = self.stats.clone();
        s.streams = self.lanes.iter().map(|l| l.tally.finished()).collect();
        s.max_stamp_spread_ns = Some(self.max_spread_ns);
        s
    }

    fn bytes_read(&self) -> u64 {
        self.lanes.iter().map(|l| l.stream.bytes_read()).sum()
    }

    fn bytes_total(&self) -> u64 {
        self.lanes.iter().map(|l| l.stream.bytes_total()).sum()
    }
}

/// A stream whose first samples were read ahead (to probe it) and are given back first.
struct Replay {
    ahead: VecDeque<ImuSample>,
    inner: Box<dyn SampleStream>,
}

impl SampleStream for Replay {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn has_accel(&self) -> bool {
        self.inner.has_accel()
    }
    fn gyro_unit(&self) -> GyroUnit {
        self.inner.gyro_unit()
    }
    fn next_sample(&mut self) -> Result<Option<ImuSample>> {
        match self.ahead.pop_front() {
            Some(s) => Ok(Some(s)),
            None => self.inner.next_sample(),
        }
    }
    fn bytes_read(&self) -> u64 {
        self.inner.bytes_read()
    }
    fn bytes_total(&self) -> u64 {
        self.inner.bytes_total()
    }
}

/// Joins single-IMU streams into frames: as they are when they share stamps (a
/// [`MergeReader`]; also a single stream), else on a common grid ([`crate::grid::GridReader`]).
///
/// `options.sync_tolerance_s` sets the tolerance (default 5 % of the median interval);
/// `options.rate_hz` forces the grid (a rate to resample to), as does `options.max_gap_s`.
pub fn align(
    mut streams: Vec<Box<dyn SampleStream>>,
    format: Format,
    options: &crate::ReadOptions,
) -> Result<Box<dyn FrameReader>> {
    let probes = probe(&mut streams)?;
    if let Some((s, _)) = streams.iter().zip(&probes).find(|(_, p)| p.is_empty()) {
        return Err(crate::Error::content(
            std::path::Path::new(s.name()),
            crate::Location::File,
            crate::Reason::NoData,
        ));
    }
    let median = median_interval_ns(&probes).unwrap_or(0);
    let tol_ns = match options.sync_tolerance_s {
        Some(s) => (s * 1e9).round() as i64,
        None => (DEFAULT_SYNC_TOLERANCE * median as f64).round() as i64,
    };
    let resample = options.rate_hz.is_some() || options.max_gap_s.is_some();
    if !resample && (streams.len() == 1 || share_stamps(&probes, tol_ns)) {
        return Ok(Box::new(MergeReader::new(streams, probes, format, tol_ns)));
    }
    let unit = streams.first().map_or(GyroUnit::RadPerS, |s| s.gyro_unit());
    let replayed: Vec<Box<dyn SampleStream>> = streams
        .into_iter()
        .zip(probes)
        .map(|(inner, p)| {
            Box::new(Replay {
                ahead: p.into(),
                inner,
            }) as Box<dyn SampleStream>
        })
        .collect();
    Ok(Box::new(crate::grid::GridReader::new(
        replayed,
        format,
        unit,
        options.rate_hz,
        options.max_gap_s,
    )?))
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::per_imu::VecStream;

    fn stream(stamps_ns: impl Iterator<Item = i64>, v: f64) -> Box<dyn SampleStream> {
        Box::new(VecStream(
            stamps_ns
                .map(|t| ImuSample {
                    t_ns: t,
                    gyro: [v + t as f64 * 1e-12, 0.0, 0.0],
                    accel: [0.0; 3],
                })
                .collect(),
        ))
    }

    #[test]
    fn keeps_every_message_of_epoch_stamped_lockstep_streams_exactly() {
        let t0 = 1_700_000_000_000_000_000i64;
        let a = (0..4000).map(|k| t0 + k * 5_000_000);
        // b drops message 1234: that frame has b invalid, nothing invented
        let b = (0..4000).filter(|&k| k != 1234).map(|k| t0 + k * 5_000_000);
        let mut streams = vec![stream(a, 1.0), stream(b, 2.0)];
        let probes = probe(&mut streams).unwrap();
        let med = median_interval_ns(&probes).unwrap();
        assert_eq!(med, 5_000_000);
        assert!(share_stamps(&probes, (0.05 * med as f64) as i64));
        let mut r = MergeReader::new(streams, probes, Format::Mcap, 250_000);
        assert_eq!(r.meta().nominal_rate_hz, Some(200.0));
        let mut f = Frame::for_meta(r.meta());
        let mut k = 0;
        while r.next_frame(&mut f).unwrap() {
            assert_eq!(f.t_ns, t0 + k * 5_000_000);
            assert_eq!(f.gyro[0][0], 1.0 + f.t_ns as f64 * 1e-12);
            assert_eq!(f.valid[1], k != 1234);
            k += 1;
        }
        assert_eq!(k, 4000);
        let s = r.stats();
        assert_eq!(s.exact, 7999);
        assert_eq!(s.invalid, 1);
        assert_eq!(s.streams[1].messages, 3999);
        assert_eq!(s.streams[1].max_interval_ns, Some(10_000_000));
    }

    #[test]
    fn unaligned_streams_do_not_share_stamps() {
        let a = (0..500).map(|k| k * 10_000_000);
        let b = (0..500).map(|k| k * 10_000_000 + 3_000_000);
        let mut streams = vec![stream(a, 1.0), stream(b, 2.0)];
        let probes = probe(&mut streams).unwrap();
        assert!(!share_stamps(&probes, 500_000));
    }
}
