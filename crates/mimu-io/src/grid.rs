//! Puts several unaligned single-IMU streams on one uniform time grid.
//!
//! Grid: `t_k = t_0 + k / rate_hz`, with `t_0` the latest first stamp of all streams; it ends where
//! the first stream ends, unless another stream goes on for more than 1 s after that: then the
//! stream that ended stopped early (a dead sensor) and is invalid at every later grid point. At
//! each `t_k`, IMU `i` is linearly interpolated between its two samples
//! around `t_k` if they are at most `max_gap_s` apart (`resampled`); a sample exactly on `t_k` is
//! taken as it is (`exact`); otherwise the IMU is marked invalid at `t_k` (`invalid`), never
//! invented. Input samples that never bracket a grid point are counted as `dropped`.
//! Memory is constant: each stream holds two samples (plus up to 1024 while the rate is measured).
use std::collections::VecDeque;

use crate::error::Result;
use crate::frame::{AccelUnit, Format, Frame, FrameReader, GyroUnit, LogMeta, ReadStats};
use crate::per_imu::{ImuSample, SampleStream};
use crate::stream_stats::StreamStats;

/// A stream that ends while another goes on for longer than this \[s\] stopped early: it is
/// marked invalid for the rest of the grid instead of ending it.
const DEAD_AFTER_S: f64 = 1.0;

/// Samples used to measure the rate when none is given.
const RATE_PROBE: usize = 1024;

struct Lane {
    stream: Box<dyn SampleStream>,
    buffered: VecDeque<ImuSample>,
    prev: Option<(ImuSample, bool)>,
    next: Option<ImuSample>,
    ended: bool,
    /// The stream stopped while others went on: invalid for the rest of the grid.
    dead: bool,
    factor: f64,
    tally: StreamStats,
}

impl Lane {
    fn pull(&mut self) -> Result<Option<ImuSample>> {
        if let Some(s) = self.buffered.pop_front() {
            return Ok(Some(s));
        }
        if self.ended {
            return Ok(None);
        }
        let s = self.read()?;
        if s.is_none() {
            self.ended = true;
        }
        Ok(s)
    }

    /// Whether the stream has a sample later than `t_ns` (reading ahead into `buffered`).
    fn reaches(&mut self, t_ns: i64) -> Result<bool> {
        loop {
            let last = self.buffered.back().or(self.next.as_ref()).map(|s| s.t_ns);
            if last.is_some_and(|t| t > t_ns) {
                return Ok(true);
            }
            if self.ended {
                return Ok(false);
            }
            match self.read()? {
                Some(s) => self.buffered.push_back(s),
                None => self.ended = true,
            }
        }
    }

    /// The next sample of the stream, counted and in the grid's gyro unit.
    fn read(&mut self) -> Result<Option<ImuSample>> {
        let mut s = self.stream.next_sample()?;
        if let Some(x) = s.as_mut() {
            self.tally.add(x.t_ns);
            x.gyro = x.gyro.map(|v| v * self.factor);
        }
        Ok(s)
    }
}

/// A [`FrameReader`] over several per-IMU streams put on a common grid.
pub struct GridReader {
    lanes: Vec<Lane>,
    meta: LogMeta,
    t0_ns: i64,
    period_ns: f64,
    max_gap_ns: f64,
    k: u64,
    done: bool,
    stats: ReadStats,
}

impl GridReader {
    /// Aligns `streams` (IMU `i` is `streams[i]`).
    ///
    /// `rate_hz`: the grid rate; `None` measures it (median over the streams of the mean rate of
    /// their first 1024 samples). `max_gap_s`: the gap bound, default 2.5 grid periods.
    pub fn new(
        streams: Vec<Box<dyn SampleStream>>,
        format: Format,
        gyro_unit: GyroUnit,
        rate_hz: Option<f64>,
        max_gap_s: Option<f64>,
    ) -> Result<Self> {
        let mut lanes: Vec<Lane> = streams
            .into_iter()
            .map(|stream| Lane {
                factor: stream.gyro_unit().factor_to(gyro_unit),
                tally: StreamStats::new(stream.name()),
                stream,
                buffered: VecDeque::new(),
                prev: None,
                next: None,
                ended: false,
                dead: false,
            })
            .collect();
        let mut rates = Vec::new();
        for lane in &mut lanes {
            while lane.buffered.len() < RATE_PROBE {
                match lane.read()? {
                    Some(s) => lane.buffered.push_back(s),
                    None => {
                        lane.ended = true;
                        break;
                    }
                }
            }
            if lane.buffered.len() >= 2 {
                // integer difference first: epoch stamps as f64 lose 0.24 us
                let span = (lane.buffered.back().map_or(0, |s| s.t_ns)
                    - lane.buffered.front().map_or(0, |s| s.t_ns))
                    as f64;
                rates.push((lane.buffered.len() - 1) as f64 / (span * 1e-9));
            }
        }
        if let Some(empty) = lanes.iter().find(|l| l.buffered.is_empty()) {
            return Err(crate::error::Error::content(
                std::path::Path::new(empty.stream.name()),
                crate::error::Location::File,
                crate::error::Reason::NoData,
            ));
        }
        rates.sort_by(|a, b| a.total_cmp(b));
        let rate_hz = rate_hz
            .or_else(|| rates.get(rates.len() / 2).copied())
            .unwrap_or(1.0);
        let period_ns = 1e9 / rate_hz;
        let max_gap_ns = max_gap_s.map(|g| g * 1e9).unwrap_or(2.5 * period_ns);
        let t0_ns = lanes
            .iter()
            .filter_map(|l| l.buffered.front().map(|s| s.t_ns))
            .max()
            .unwrap_or(0);
        let has_accel = lanes.iter().all(|l| l.stream.has_accel());
        let meta = LogMeta {
            format,
            imu_count: lanes.len(),
            gyro_unit,
            accel_unit: has_accel.then_some(AccelUnit::MPerS2),
            nominal_rate_hz: Some(rate_hz),
            imu_names: lanes.iter().map(|l| l.stream.name().to_string()).collect(),
            time_note: Some(format!(
                "the IMUs do not share stamps: put on a common grid at {rate_hz:.6} Hz from the latest first stamp (interpolated within {:.3} ms, invalid beyond)",
                max_gap_ns * 1e-6
            )),
            interpolated: true,
            notes: Vec::new(),
        };
        Ok(GridReader {
            lanes,
            meta,
            t0_ns,
            period_ns,
            max_gap_ns,
            k: 0,
            done: false,
            stats: ReadStats::default(),
        })
    }

    /// The grid's first time stamp \[ns\].
    pub fn t0_ns(&self) -> i64 {
        self.t0_ns
    }

    /// The gap bound \[s\].
    pub fn max_gap_s(&self) -> f64 {
        self.max_gap_ns * 1e-9
    }

    fn finish(&mut self) -> Result<()> {
        self.done = true;
        for lane in &mut self.lanes {
            if let Some((_, used)) = lane.prev.take()
                && !used
            {
                self.stats.dropped += 1;
            }
            if lane.next.take().is_some() {
                self.stats.dropped += 1;
            }
            while lane.pull()?.is_some() {
                self.stats.dropped += 1;
            }
        }
        Ok(())
    }
}

impl FrameReader for GridReader {
    fn meta(&self) -> &LogMeta {
        &self.meta
    }

    fn next_frame(&mut self, frame: &mut Frame) -> Result<bool> {
        loop {
            if !self.step(frame)? {
                return Ok(false);
            }
            if frame.valid.iter().any(|v| *v) {
                return Ok(true);
            }
            // No IMU has a sample here: leave the frame out and jump to the grid point at or
            // after the earliest next sample (a long dead stretch costs nothing).
            let n = self.lanes.len() as u64;
            self.stats.frames -= 1;
            self.stats.invalid -= n;
            self.stats.empty_grid_points += 1;
            let next = self
                .lanes
                .iter()
                .filter_map(|l| l.next.map(|s| s.t_ns))
                .min();
            if let Some(t_next) = next {
                let mut k = ((t_next as f64 - self.t0_ns as f64) / self.period_ns)
                    .ceil()
                    .max(0.0) as u64;
                // f64 rounding far from t0: step on until the grid point reaches t_next.
                while self.grid_ns(k).is_some_and(|t| t < t_next) {
                    k += 1;
                }
                if k > self.k {
                    self.stats.empty_grid_points += k - self.k;
                    self.k = k;
                }
            }
        }
    }

    fn stats(&self) -> ReadStats {
        let mut s = self.stats.clone();
        s.streams = self.lanes.iter().map(|l| l.tally.finished()).collect();
        s
    }

    fn bytes_read(&self) -> u64 {
        self.lanes.iter().map(|l| l.stream.bytes_read()).sum()
    }

    fn bytes_total(&self) -> u64 {
        self.lanes.iter().map(|l| l.stream.bytes_total()).sum()
    }
}

impl GridReader {
    /// Time of grid point `k` [ns], `None` beyond the i64 range.
    fn grid_ns(&self, k: u64) -> Option<i64> {
        let offset = (k as f64 * self.period_ns).round();
        if offset.is_nan() || offset >= 9.2e18 {
            return None;
        }
        self.t0_ns.checked_add(offset as i64)
    }

    /// Fills `frame` at the next grid point, valid or not; `false` at the end.
    fn step(&mut self, frame: &mut Frame) -> Result<bool> {
        if self.done {
            return Ok(false);
        }
        let Some(t_ns) = self.grid_ns(self.k) else {
            // Beyond the range of i64 nanoseconds (a damaged stamp): the grid ends.
            self.finish()?;
            return Ok(false);
        };
        let n = self.lanes.len();
        frame.gyro.resize(n, [0.0; 3]);
        frame.valid.resize(n, false);
        if self.meta.has_accel() {
            frame.accel.resize(n, [0.0; 3]);
        } else {
            frame.accel.clear();
        }
        for i in 0..n {
            if self.lanes[i].dead {
                self.invalid(frame, i);
                continue;
            }
            let lane = &mut self.lanes[i];
            // Advance until prev <= t < next.
            loop {
                if lane.next.is_none() {
                    lane.next = lane.pull()?;
                }
                match lane.next {
                    Some(s) if s.t_ns <= t_ns => {
                        if let Some((_, used)) = lane.prev
                            && !used
                        {
                            self.stats.dropped += 1;
                        }
                        lane.prev = Some((s, false));
                        lane.next = None;
                    }
                    Some(s) if lane.prev.is_none() => {
                        // Before this stream's first sample: cannot happen after t0, but be safe.
                        let _ = s;
                        break;
                    }
                    _ => break,
                }
            }
            let Some((prev, _)) = lane.prev else {
                if lane.next.is_none() {
                    // A stream without samples: nothing to put on a grid.
                    self.finish()?;
                    return Ok(false);
                }
                frame.valid[i] = false;
                self.stats.invalid += 1;
                continue;
            };
            if prev.t_ns == t_ns {
                frame.gyro[i] = prev.gyro;
                if self.meta.has_accel() {
                    frame.accel[i] = prev.accel;
                }
                frame.valid[i] = true;
                if let Some(p) = lane.prev.as_mut() {
                    p.1 = true;
                }
                self.stats.exact += 1;
                continue;
            }
            let Some(next) = lane.next else {
                // This stream has ended. If another one goes on for more than
                // DEAD_AFTER_S, this one stopped early (a dead sensor): it is invalid from here
                // on and the grid goes on; else the log ends here.
                let horizon = t_ns.saturating_add((DEAD_AFTER_S * 1e9) as i64);
                let mut others = false;
                for j in (0..n).filter(|&j| j != i) {
                    if !self.lanes[j].dead && self.lanes[j].reaches(horizon)? {
                        others = true;
                        break;
                    }
                }
                if !others {
                    self.finish()?;
                    return Ok(false);
                }
                self.lanes[i].dead = true;
                self.invalid(frame, i);
                continue;
            };
            let gap = next.t_ns as f64 - prev.t_ns as f64;
            if gap <= self.max_gap_ns {
                let w = (t_ns as f64 - prev.t_ns as f64) / gap;
                for a in 0..3 {
                    frame.gyro[i][a] = prev.gyro[a] + w * (next.gyro[a] - prev.gyro[a]);
                }
                if self.meta.has_accel() {
                    for a in 0..3 {
                        frame.accel[i][a] = prev.accel[a] + w * (next.accel[a] - prev.accel[a]);
                    }
                }
                frame.valid[i] = true;
                if let Some(p) = lane.prev.as_mut() {
                    p.1 = true;
                }
                self.stats.resampled += 1;
            } else {
                self.invalid(frame, i);
            }
        }
        frame.t_ns = t_ns;
        self.k += 1;
        self.stats.frames += 1;
        Ok(true)
    }

    /// IMU `i` has no reading at this grid point: invalid, its rate zeroed, counted.
    fn invalid(&mut self, frame: &mut Frame, i: usize) {
        frame.valid[i] = false;
        frame.gyro[i] = [0.0; 3];
        self.stats.invalid += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::per_imu::VecStream;

    fn stream(stamps_ms: &[i64], rate_of: impl Fn(i64) -> f64) -> Box<dyn SampleStream> {
        Box::new(VecStream(
            stamps_ms
                .iter()
                .map(|&t| ImuSample {
                    t_ns: t * 1_000_000,
                    gyro: [rate_of(t), 0.0, 0.0],
                    accel: [0.0; 3],
                })
                .collect(),
        ))
    }

    #[test]
    fn interpolates_within_the_gap_bound_and_marks_the_rest_invalid() {
        // A ramp is reproduced exactly by linear interpolation.
        let a: Vec<i64> = (0..=100).map(|k| k * 10).collect();
        let mut b: Vec<i64> = (0..=100).map(|k| k * 10 + 3).collect();
        b.retain(|&t| !(400..=500).contains(&t)); // a 110 ms gap
        let ramp = |t: i64| t as f64 * 0.5;
        let mut grid = GridReader::new(
            vec![stream(&a, ramp), stream(&b, ramp)],
            Format::RosCsv,
            GyroUnit::RadPerS,
            Some(100.0),
            Some(0.025),
        )
        .unwrap();
        assert_eq!(grid.t0_ns(), 3_000_000);
        let mut frame = Frame::for_meta(grid.meta());
        let mut rows = 0;
        let mut invalid = 0;
        while grid.next_frame(&mut frame).unwrap() {
            let t_ms = frame.t_s() * 1e3;
            for i in 0..2 {
                if frame.valid[i] {
                    assert!((frame.gyro[i][0] - t_ms * 0.5).abs() < 1e-9, "{t_ms} {i}");
                } else {
                    invalid += 1;
                    assert_eq!(i, 1);
                    assert!(t_ms > 395.0 && t_ms < 500.0);
                }
            }
            rows += 1;
        }
        let stats = grid.stats();
        assert_eq!(rows, 100); // 3 ms .. 993 ms; a ends at 1000 ms, b at 1003 ms
        // b jumps from 393 ms to 503 ms: grid points 403..493 ms (10) have no sample within 25 ms.
        assert_eq!(invalid, 10);
        assert_eq!(stats.invalid, 10);
        assert_eq!(stats.frames, 100);
        assert_eq!(stats.resampled + stats.exact + stats.invalid, 200);
    }

    #[test]
    fn a_stream_that_stops_early_is_invalid_and_the_grid_goes_on() {
        let ramp = |t: i64| t as f64 * 0.5;
        let a: Vec<i64> = (0..=300).map(|k| k * 10).collect(); // to 3 s
        let b: Vec<i64> = (0..=100).map(|k| k * 10 + 3).collect(); // stops at 1.003 s
        let c: Vec<i64> = (0..=300).map(|k| k * 10 + 5).collect(); // to 3.005 s
        let mut grid = GridReader::new(
            vec![stream(&a, ramp), stream(&b, ramp), stream(&c, ramp)],
            Format::RosCsv,
            GyroUnit::RadPerS,
            Some(100.0),
            Some(0.025),
        )
        .unwrap();
        let mut frame = Frame::for_meta(grid.meta());
        let (mut rows, mut b_valid) = (0, 0);
        while grid.next_frame(&mut frame).unwrap() {
            let t_ms = frame.t_s() * 1e3;
            assert!(frame.valid[0] && frame.valid[2], "{t_ms}");
            if frame.valid[1] {
                b_valid += 1;
                assert!(t_ms < 1003.0);
            }
            rows += 1;
        }
        // 5 ms .. 2995 ms: the grid ends with a, not with b
        assert_eq!(rows, 300);
        assert_eq!(b_valid, 100);
        // streams that end within 1 s of each other still end the grid at the first end
        let mut grid = GridReader::new(
            vec![stream(&a[..150], ramp), stream(&c[..200], ramp)], // 1.49 s and 1.995 s
            Format::RosCsv,
            GyroUnit::RadPerS,
            Some(100.0),
            Some(0.025),
        )
        .unwrap();
        let mut rows = 0;
        while grid.next_frame(&mut frame).unwrap() {
            rows += 1;
        }
        assert_eq!(rows, 149);
    }

    #[test]
    fn counts_samples_that_fall_between_grid_points_as_dropped() {
        // Stream a at 200 Hz on a 100 Hz grid: every other sample is never used.
        let a: Vec<i64> = (0..=200).map(|k| k * 5).collect();
        let b: Vec<i64> = (0..=100).map(|k| k * 10).collect();
        let mut grid = GridReader::new(
            vec![stream(&a, |_| 1.0), stream(&b, |_| 2.0)],
            Format::RosCsv,
            GyroUnit::RadPerS,
            Some(100.0),
            None,
        )
        .unwrap();
        let mut frame = Frame::for_meta(grid.meta());
        while grid.next_frame(&mut frame).unwrap() {}
        let stats = grid.stats();
        assert_eq!(stats.exact, 2 * stats.frames);
        assert!(stats.dropped >= 99, "{stats:?}");
    }
}
