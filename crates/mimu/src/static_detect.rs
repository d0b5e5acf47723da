//! The stretches of a log at rest, found by a moving-variance test against the white noise.
//!
//! The log is cut into windows of `W = window_s * rate_hz` samples. For every channel `c`
//! (three per gyroscope, three per accelerometer where the log has them) and window `w`:
//!
//! - the window's variance `v_wc = (1 / (W - 1)) sum_k (y_k - mean_w)^2`;
//! - its white noise from second differences at a lag of `l` samples,
//!   `d_wc(l) = (1 / (6 (W - 2 l))) sum_k (y_{k+2l} - 2 y_{k+l} + y_k)^2`, averaged over 4
//!   adjacent lags `l = L, L+1, L+2, L+3` (so that no tone, such as a robot's 48 Hz vibration
//!   at rest, falls into the null `f l / rate_hz` integer of them all), at each
//!   `L = max(1, round(t rate_hz))`, `t` = 0.01, 0.02, 0.05 and 0.1 s. For white noise of
//!   variance `sigma^2` both `v` and every `d` are `sigma^2`; smooth motion adds to `v` its own
//!   variance but to `d` only about `(2 pi f t)^4` of it.
//!
//! The expected white-noise variance `s_c^2` of a channel is given (the calibration's ARW:
//! `s^2 = ARW^2 rate_hz`) or else measured as the log's noise floor. At each lag: among the
//! channel's quiet windows, those with `v_wc <= 2 d_wc` (no motion visible within the window;
//! broadband vibration is quiet too), the median of those within 10 times the smallest `d`. A
//! sensor at rest is the quietest it gets, and a log that rests 2 s and drives for 70 s (the
//! robot run of `tests/data/multi-imu-5-robot`, its vibration 0.1 rad/s against 0.0004 rad/s
//! of noise) then finds only the 2 s; the factor 10 spans the scatter of `d` from window to
//! window. With no quiet window (a log in smooth motion throughout), the 20th percentile of
//! `d` over all windows. The lag used is the shortest whose floor the next lag's exceeds by
//! less than 1.3 times: noise through a sensor's low-pass filter is correlated over short lags,
//! so its floor grows with the lag until the lag passes the filter's memory (a 10 Hz DLPF at
//! 0.05 s), and then stays; when no floor levels off (motion in every window makes each grow
//! with the lag), the shortest, which sees fast motion best. The floor is at least the
//! quantisation noise `q^2 / 12`, `q` the channel's smallest step. (Until 2026-12-24 the
//! floor was the 20th percentile of a first difference at 0.02 s over all windows: it took
//! the robot's driving for rest, since it drives 95 % of the time, and a 10 Hz DLPF's
//! static log for motion in 128 of 600 windows; now 2 of 69 and 599 of 600. A 5 Hz DLPF,
//! whose memory outlasts 0.1 s, is still taken for motion.) A log that vibrates throughout
//! looks like noise unless the expected noise is given. A window is at rest when every channel
//! has `v_wc <= ratio * s_c^2`
//! (default ratio 3, a standard deviation 1.7 times the noise: white noise over a 1 s window at
//! 100 Hz exceeds it with a probability below 1e-30). Consecutive windows at rest make a segment; each
//! segment is shortened by half a window at each end that borders motion, and segments shorter
//! than `min_segment_s` are dropped.
//!
//! A constant rate (a turntable) looks like a bias to a gyroscope: only accelerometers (gravity
//! turning in the sensor frame) tell it from rest.
//!
//! # Examples
//! ```
//! use mimu::static_detect::{StaticOptions, detect_static};
//! // 200 Hz: 10 s at rest, 10 s of a 0.5 Hz sine of 20 deg/s, 10 s at rest
//! let mut x = 7u64;
//! let gyro: Vec<[f64; 3]> = (0..6000).map(|k| {
//!     let t = k as f64 / 200.0;
//!     let motion = if (10.0..20.0).contains(&t) { 20.0 * (std::f64::consts::PI * t).sin() } else { 0.0 };
//!     let mut e = [0.0; 3];
//!     for v in &mut e {
//!         x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!         *v = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.6;
//!     }
//!     [e[0], e[1], motion + e[2]]
//! }).collect();
//! let found = detect_static(&[&gyro], 200.0, None, &StaticOptions::default()).unwrap();
//! assert_eq!(found.segments.len(), 2);
//! assert!(found.segments[0].start == 0 && found.segments[0].end <= 2000);
//! assert!(found.segments[1].start >= 4000 && found.segments[1].end == 6000);
//! ```
use crate::error::{Error, Result};

/// A window is quiet for the noise estimate when its variance is at most this many times its
/// second-difference white noise (see the module documentation).
const QUIET_RATIO: f64 = 2.0;

/// The noise floor's cluster: the quiet windows within this factor of its smallest level.
const FLOOR_SPAN: f64 = 10.0;

/// Settings of the test.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticOptions {
    /// Window length \[s\].
    pub window_s: f64,
    /// Largest ratio of a window's variance to the expected white-noise variance at rest.
    pub variance_ratio: f64,
    /// Shortest segment kept \[s\].
    pub min_segment_s: f64,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            window_s: 1.0,
            variance_ratio: 3.0,
            min_segment_s: 2.0,
        }
    }
}

/// Samples `[start, end)` at rest.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StaticSegment {
    /// First sample.
    pub start: usize,
    /// One past the last sample.
    pub end: usize,
}

impl StaticSegment {
    /// Its length in samples.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether it has no sample.
    pub fn is_empty(&self) -> bool {
        self.end == self.start
    }
}

/// What the test found.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticDetection {
    /// The segments at rest, in time order.
    pub segments: Vec<StaticSegment>,
    /// Samples per window.
    pub window: usize,
    /// Whether each window tested (samples `[w W, (w + 1) W)`) is at rest.
    pub at_rest: Vec<bool>,
    /// The expected white-noise variance `s_c^2` of each channel (sensor `i`, axis `a` at
    /// `3 i + a`), in the channel's unit squared.
    pub noise_var: Vec<f64>,
}

/// Whether a log whose `moving` of `windows` windows are not at rest counts as moving: at least
/// 2 windows and more than 1 % of them. A single window over the threshold is as likely the
/// noise of a low-pass filtered sensor exceeding it (a few degrees of freedom in 1 s) as a
/// bump, and moves the Allan deviation and the bias little.
pub fn moves(moving: usize, windows: usize) -> bool {
    moving >= 2 && 100 * moving > windows
}

impl StaticDetection {
    /// The windows tested.
    pub fn windows(&self) -> usize {
        self.at_rest.len()
    }

    /// The windows at rest.
    pub fn static_windows(&self) -> usize {
        self.at_rest.iter().filter(|r| **r).count()
    }

    /// The windows not at rest.
    pub fn moving_windows(&self) -> usize {
        self.windows() - self.static_windows()
    }

    /// The samples at rest.
    pub fn static_samples(&self) -> usize {
        self.segments.iter().map(StaticSegment::len).sum()
    }
}

/// Segments `(start, end)` \[s\] as `start-end s`, comma separated.
///
/// # Examples
/// ```
/// assert_eq!(mimu::static_detect::describe_s(&[(0.0, 4.5), (10.0, 12.25)]), "0.00-4.50 s, 10.00-12.25 s");
/// ```
pub fn describe_s(segments: &[(f64, f64)]) -> String {
    let s: Vec<String> = segments
        .iter()
        .map(|(a, b)| format!("{a:.2}-{b:.2} s"))
        .collect();
    s.join(", ")
}

/// The lags \[s\] the white noise is estimated at; the shortest at whose noise floor the longer
/// ones level off is used (see the module documentation).
const LAGS_S: [f64; 4] = [0.01, 0.02, 0.05, 0.1];

/// Adjacent lags averaged at each of [`LAGS_S`], so that no tone falls into a null of all.
const ADJACENT_LAGS: usize = 4;

/// A noise floor that grows by less than this factor to the next lag has levelled off.
const PLATEAU: f64 = 1.3;

/// Variance of `y` and its second-difference white-noise estimate at each lag of `lags`
/// (samples; each the mean over [`ADJACENT_LAGS`] adjacent lags; see the module documentation).
fn window_stats(y: &[f64], lags: &[usize]) -> (f64, [f64; LAGS_S.len()]) {
    let n = y.len();
    let mean = y.iter().sum::<f64>() / n as f64;
    let var = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let mut d = [0.0; LAGS_S.len()];
    for (dk, &l0) in d.iter_mut().zip(lags) {
        *dk = (l0..l0 + ADJACENT_LAGS)
            .map(|l| {
                let s: f64 = (0..n - 2 * l)
                    .map(|k| (y[k + 2 * l] - 2.0 * y[k + l] + y[k]).powi(2))
                    .sum();
                s / (6 * (n - 2 * l)) as f64
            })
            .sum::<f64>()
            / ADJACENT_LAGS as f64;
    }
    (var, d)
}

/// The smallest non-zero step between consecutive samples (the quantum of a quantised channel).
fn smallest_step(y: impl Iterator<Item = f64>) -> f64 {
    let mut prev = None;
    let mut q = f64::INFINITY;
    for v in y {
        if let Some(p) = prev {
            let d: f64 = v - p;
            if d != 0.0 {
                q = q.min(d.abs());
            }
        }
        prev = Some(v);
    }
    if q.is_finite() { q } else { 0.0 }
}

/// Window length and the second-difference lags \[samples\] at `rate_hz`, checked.
fn window_and_lags(rate_hz: f64, options: &StaticOptions) -> Result<(usize, [usize; 4])> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(Error::invalid(format!(
            "static detection: the rate {rate_hz} Hz is not positive"
        )));
    }
    let window = (options.window_s * rate_hz).round() as usize;
    let lags = LAGS_S.map(|t| ((t * rate_hz).round() as usize).max(1));
    if window < 2 * (lags[LAGS_S.len() - 1] + ADJACENT_LAGS) + 4 {
        return Err(Error::invalid(format!(
            "static detection: a window of {} s is only {window} samples at {rate_hz} Hz",
            options.window_s
        )));
    }
    Ok((window, lags))
}

/// `(variance, white-noise estimate at each lag)` per window and channel (`3 i + a`) of the
/// sensors, all of one length.
type WindowStats = Vec<Vec<(f64, [f64; LAGS_S.len()])>>;

fn all_window_stats(sensors: &[&[[f64; 3]]], window: usize, lags: &[usize]) -> Result<WindowStats> {
    let n = sensors.first().map_or(0, |s| s.len());
    if sensors.iter().any(|s| s.len() != n) {
        return Err(Error::invalid(
            "static detection: the sensors have different lengths".to_string(),
        ));
    }
    let mut y = vec![0.0; window];
    Ok((0..n / window)
        .map(|w| {
            (0..3 * sensors.len())
                .map(|c| {
                    for (v, r) in y
                        .iter_mut()
                        .zip(&sensors[c / 3][w * window..(w + 1) * window])
                    {
                        *v = r[c % 3];
                    }
                    window_stats(&y, lags)
                })
                .collect()
        })
        .collect())
}

/// The noise floor of channel `c` from the estimates at lag `k`: the median of the quiet
/// windows within [`FLOOR_SPAN`] of the smallest, else the 20th percentile of all.
fn floor_at(stats: &WindowStats, c: usize, k: usize) -> f64 {
    let mut quiet: Vec<f64> = stats
        .iter()
        .filter(|s| s[c].0 <= QUIET_RATIO * s[c].1[k] && s[c].1[k] > 0.0)
        .map(|s| s[c].1[k])
        .collect();
    quiet.sort_by(f64::total_cmp);
    match quiet.first() {
        Some(min) => quiet[quiet.partition_point(|d| *d <= FLOOR_SPAN * min) / 2],
        None => {
            let mut d: Vec<f64> = stats.iter().map(|s| s[c].1[k]).collect();
            d.sort_by(f64::total_cmp);
            d.get(d.len() / 5).copied().unwrap_or(0.0)
        }
    }
}

/// The measured white-noise variance of each of the `channels` channels (`3 i + a`) from the
/// window statistics `stats` of every piece of one log (`pieces`): the noise floor, as the module documentation
/// describes.
fn measured_noise(stats: &WindowStats, pieces: &[Vec<&[[f64; 3]]>], channels: usize) -> Vec<f64> {
    (0..channels)
        .map(|c| {
            let floors: Vec<f64> = (0..LAGS_S.len()).map(|k| floor_at(stats, c, k)).collect();
            // the shortest lag from which the floor levels off; none: the shortest (motion
            // throughout makes every floor grow with the lag)
            let k = (0..LAGS_S.len() - 1)
                .find(|&k| floors[k + 1] <= PLATEAU * floors[k])
                .unwrap_or(0);
            let level = floors[k];
            let q = pieces
                .iter()
                .map(|p| smallest_step(p[c / 3].iter().map(|r| r[c % 3])))
                .filter(|q| *q > 0.0)
                .fold(f64::INFINITY, f64::min);
            if q.is_finite() {
                level.max(q * q / 12.0)
            } else {
                level
            }
        })
        .collect()
}

/// Finds the segments at rest of every piece of one log (`pieces`, each a set of sensors, each
/// sensor a series of `[x, y, z]`, all of one length within the piece, the same sensors in
/// every piece, at `rate_hz`); `expected_var` gives each channel's white-noise variance
/// (`3 i + a`), else it is measured, one noise floor over all the pieces: a piece cut off by a
/// gap that only drives is judged against the rest found in another. See the module
/// documentation.
pub fn detect_pieces(
    pieces: &[Vec<&[[f64; 3]]>],
    rate_hz: f64,
    expected_var: Option<&[f64]>,
    options: &StaticOptions,
) -> Result<Vec<StaticDetection>> {
    let (window, lags) = window_and_lags(rate_hz, options)?;
    let channels = 3 * pieces.first().map_or(0, Vec::len);
    // every piece's windows, one after the other, and where each piece's begin
    let (mut stats, mut first) = (Vec::new(), Vec::with_capacity(pieces.len() + 1));
    for piece in pieces {
        if 3 * piece.len() != channels {
            return Err(Error::invalid(
                "static detection: the pieces have different sensors".to_string(),
            ));
        }
        first.push(stats.len());
        stats.extend(all_window_stats(piece, window, &lags)?);
    }
    first.push(stats.len());
    let noise_var = match expected_var {
        Some(e) if e.len() != channels => {
            return Err(Error::invalid(format!(
                "static detection: {} expected variances for {channels} channels",
                e.len()
            )));
        }
        Some(e) => e.to_vec(),
        None => measured_noise(&stats, pieces, channels),
    };
    Ok(pieces
        .iter()
        .enumerate()
        .map(|(k, piece)| {
            let at_rest: Vec<bool> = stats[first[k]..first[k + 1]]
                .iter()
                .map(|s| {
                    s.iter()
                        .zip(&noise_var)
                        .all(|((v, _), s2)| *v <= options.variance_ratio * s2)
                })
                .collect();
            let n = piece.first().map_or(0, |s| s.len());
            StaticDetection {
                segments: segments_of(&at_rest, window, n, options.min_segment_s * rate_hz),
                window,
                at_rest,
                noise_var: noise_var.clone(),
            }
        })
        .collect())
}

/// Finds the segments at rest of the sensors `sensors` (each a series of `[x, y, z]`, all of
/// one length, at `rate_hz`): [`detect_pieces`] of this one piece.
pub fn detect_static(
    sensors: &[&[[f64; 3]]],
    rate_hz: f64,
    expected_var: Option<&[f64]>,
    options: &StaticOptions,
) -> Result<StaticDetection> {
    let mut found = detect_pieces(&[sensors.to_vec()], rate_hz, expected_var, options)?;
    Ok(found.remove(0))
}

/// Runs of windows at rest as sample ranges: half a window off each end that borders motion,
/// the last run reaching the last sample if its window is the last, at least `min_samples` long.
fn segments_of(at_rest: &[bool], window: usize, n: usize, min_samples: f64) -> Vec<StaticSegment> {
    let mut out = Vec::new();
    let mut w = 0;
    while w < at_rest.len() {
        if !at_rest[w] {
            w += 1;
            continue;
        }
        let first = w;
        while w < at_rest.len() && at_rest[w] {
            w += 1;
        }
        let guard = window / 2;
        let start = if first == 0 {
            0
        } else {
            first * window + guard
        };
        let end = if w == at_rest.len() {
            n
        } else {
            w * window - guard
        };
        if end > start && (end - start) as f64 >= min_samples {
            out.push(StaticSegment { start, end });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded normal samples (Box-Muller on an LCG).
    fn normal(state: &mut u64) -> f64 {
        let mut u = || {
            *state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((*state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }

    fn noise(n: usize, sigma: f64, seed: u64) -> Vec<[f64; 3]> {
        let mut s = seed;
        (0..n)
            .map(|_| [0; 3].map(|_| sigma * normal(&mut s)))
            .collect()
    }

    #[test]
    fn white_noise_is_at_rest_everywhere() {
        let g = noise(200 * 120, 0.2, 1);
        let d = detect_static(&[&g, &g], 200.0, None, &StaticOptions::default()).unwrap();
        assert_eq!(d.windows(), 120);
        assert_eq!(d.static_windows(), 120);
        assert_eq!(
            d.segments,
            vec![StaticSegment {
                start: 0,
                end: 24000
            }]
        );
        assert!(
            (d.noise_var[0] / 0.04 - 1.0).abs() < 0.15,
            "{:?}",
            d.noise_var
        );
    }

    #[test]
    fn a_sine_over_the_whole_log_is_never_at_rest() {
        let mut g = noise(200 * 60, 0.18, 2);
        for (k, r) in g.iter_mut().enumerate() {
            r[2] += 45.0 * (std::f64::consts::PI * k as f64 / 200.0).sin();
        }
        let d = detect_static(&[&g], 200.0, None, &StaticOptions::default()).unwrap();
        assert_eq!(d.static_windows(), 0);
        assert!(d.segments.is_empty());
    }

    #[test]
    fn a_given_noise_level_catches_vibration() {
        // wide-band vibration 3x the sensor noise over the whole log looks like noise unless
        // the expected noise is known
        let g = noise(200 * 30, 0.6, 3);
        let measured = detect_static(&[&g], 200.0, None, &StaticOptions::default()).unwrap();
        assert_eq!(measured.static_windows(), 30);
        let given = [0.04; 3];
        let d = detect_static(&[&g], 200.0, Some(&given), &StaticOptions::default()).unwrap();
        assert_eq!(d.static_windows(), 0);
    }

    #[test]
    fn short_segments_are_dropped_and_edges_trimmed() {
        let mut g = noise(200 * 20, 0.1, 4);
        // moving in 5-6 s and 7-20 s: the rest between is 1 s, shorter than 2 s
        for (k, r) in g.iter_mut().enumerate() {
            let t = k as f64 / 200.0;
            if (5.0..6.0).contains(&t) || t >= 7.0 {
                r[0] += 10.0 * (std::f64::consts::TAU * t).sin();
            }
        }
        let d = detect_static(&[&g], 200.0, None, &StaticOptions::default()).unwrap();
        assert_eq!(d.segments, vec![StaticSegment { start: 0, end: 900 }]);
    }

    #[test]
    fn bad_settings_are_errors() {
        let g = noise(100, 0.1, 5);
        let o = StaticOptions::default();
        assert!(detect_static(&[&g], 0.0, None, &o).is_err());
        assert!(detect_static(&[&g], 5.0, None, &o).is_err());
        assert!(detect_static(&[&g, &g[..50]], 100.0, None, &o).is_err());
        assert!(detect_static(&[&g], 100.0, Some(&[1.0]), &o).is_err());
    }
}
