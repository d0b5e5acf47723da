//! Calibration of an array from a static log: per IMU and axis, the bias (the mean of the
//! static samples, `mimu_core::calib`) with its standard error, and the noise terms through the
//! Allan analysis (`mimu-allan`):
//!
//! - `arw`, the fuser's weights (R_i = ARW^2): the weighted fit's ARW N (below), fitted over the
//!   taus where the IEEE 952 model holds, so that a sensor's low-pass filter (which lowers the
//!   short-tau end of the curve) does not bias it; where the fit gives none, the overlapping
//!   Allan deviation at tau = 1 s (eq 25), pooled over the static segments. A static stretch
//!   too short for tau = 1 s gives the ARW from the sample std instead (ARW = sigma / sqrt(fs)).
//!   `arw_method` says which.
//! - `rrw`: the +1/2 slope line of the OADEV curve of the longest segment read at tau = 3 s
//!   (eq 26), when every axis has one.
//! - `[imu.noise]`: all five IEEE 952 terms (ARW N, bias instability B, RRW K, quantization Q,
//!   rate ramp R) of each axis from mimu-allan's weighted fit of the whole model to the OADEV
//!   curve of the longest segment, each with its 68.3 % interval, or the reason the data cannot
//!   support it. Its ARW is the one `arw` holds.
//! - `bias_std_error`: the Allan (total) deviation at tau = the segment length
//!   ([`bias_std_error`] states the equation), not `std / sqrt(n)`, which only holds for white
//!   noise and is optimistic for real gyros.
//!
//! - `vrw` (logs with accelerometers): the accelerometers' white-noise density in m/s/sqrt(s)
//!   (= m/s^2/sqrt(Hz)), found like `arw` on their channels at rest (the weighted fit's white
//!   term, else the Allan deviation at tau = 1 s, else `std / sqrt(fs)` with the std about each
//!   static segment's mean); with `--kalibr-noise`, the chain's `accelerometer_noise_density`.
//!   The accelerometer bias is not estimated (one pose at rest cannot tell it from gravity).
//!   `accel_method` says which.
//!
//! Rotations come from a Kalibr chain (`T_i_b`), matched to the log's IMUs by topic or file name,
//! and so do the positions (the lever arms of the accelerometer fusion): the IMU origin sits at
//! `r = -C_i_b^T t` (m, body frame; `mimu_core::accel::position_from_t_i_b`).
//!
//! # Examples
//! ```
//! use mimu::calibrate::{CalibrateOptions, Selection, calibrate};
//! use mimu_io::{ReadOptions, open_log};
//! let dir = std::env::temp_dir().join(format!("mimu-calib-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let log = dir.join("static.csv");
//! let mut text = String::from("# gyro_unit=deg/s\nt,imu0.gx,imu0.gy,imu0.gz\n");
//! let mut x = 1u64;
//! for k in 0..4000 {
//!     x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
//!     let e = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.1;
//!     text += &format!("{},{},{},{}\n", k as f64 / 200.0, 0.5 + e, -0.25 + e, e);
//! }
//! std::fs::write(&log, text).unwrap();
//! let mut reader = open_log(&[log], &ReadOptions::default()).unwrap();
//! let options = CalibrateOptions { selection: Selection::All, kalibr: None, source: "doc".into(), allow_motion: false };
//! let out = calibrate(reader.as_mut(), &options, &mut |_| {}).unwrap();
//! let imu = &out.calibration.imu[0];
//! assert!((imu.bias[0] - 0.5).abs() < 0.01 && (imu.bias[1] + 0.25).abs() < 0.01);
//! assert!(imu.arw[0] > 0.0);
//! // uniform white noise of std 0.1/sqrt(12) deg/s: the bias is known to std/sqrt(n)
//! let se = imu.bias_std_error.unwrap()[0];
//! assert!((se / (0.1 / 12f64.sqrt() / 4000f64.sqrt()) - 1.0).abs() < 0.2, "{se}");
//! let noise = imu.noise.as_ref().unwrap();
//! let arw = noise.arw.x.value.unwrap();
//! assert!(noise.arw.x.low.unwrap() < arw && arw < noise.arw.x.high.unwrap());
//! assert_eq!(noise.arw.unit, "deg/sqrt(s)");
//! ```
use mimu_allan::{
    Curve, Deviation, NoiseTerms, Options, Phase, Term, analyze_many, deviation_at, fit,
};
use mimu_core::accel::position_from_t_i_b;
use mimu_core::calib::{SensorBiasEstimator, arw_from_sample_std};
use mimu_io::calib::{AxisTerm, ImuNoise, NoiseTerm};
use mimu_io::kalibr::KalibrChain;
use mimu_io::kalibr_match::Matching;
use mimu_io::{Calibration, Frame, FrameReader, GyroUnit, ImuCalibration};

use crate::static_detect::{StaticOptions, describe_s, detect_pieces, moves};

use crate::error::{Error, Result, fail};

/// Overlapping Allan terms (summed over segments) needed at tau = 1 s before its ARW is used:
/// 10 averaging lengths, about 10 independent estimates.
const MIN_ALLAN_TERMS_PER_M: u64 = 10;

/// A named range of sample indices `[start, end)` (imucal's section lists).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Section {
    /// Its name.
    pub name: String,
    /// First sample index.
    pub start: u64,
    /// One past the last sample index.
    pub end: u64,
}

/// Which part of the log is static.
#[derive(Debug, Clone, PartialEq)]
pub enum Selection {
    /// The whole log.
    All,
    /// `[from_s, to_s)` after the first frame.
    Window {
        /// Start [s after the first frame].
        from_s: Option<f64>,
        /// End [s after the first frame].
        to_s: Option<f64>,
    },
    /// These sections (each a segment of its own).
    Sections(Vec<Section>),
    /// The stretches at rest found by [`crate::static_detect`] (gyroscopes, and the
    /// accelerometers where the log has them).
    Detect(StaticOptions),
}

/// Rotations (and optionally the noise) from a Kalibr chain.
pub struct KalibrOptions<'a> {
    /// The chain.
    pub chain: &'a KalibrChain,
    /// Its file, for messages.
    pub chain_name: String,
    /// How the log's IMUs are matched to the chain's.
    pub matching: Matching<'a>,
    /// Take ARW and RRW from the chain's noise densities instead of the log.
    pub noise_from_chain: bool,
}

/// What to calibrate from.
pub struct CalibrateOptions<'a> {
    /// The static part of the log.
    pub selection: Selection,
    /// A Kalibr chain, if any.
    pub kalibr: Option<KalibrOptions<'a>>,
    /// The log's name, written into the calibration's `source`.
    pub source: String,
    /// Use a given selection ([`Selection::All`], [`Selection::Window`],
    /// [`Selection::Sections`]) even where it moves; without it such a selection is tested like
    /// the detected one and refused when it moves ([`crate::static_detect::moves`]).
    pub allow_motion: bool,
}

/// A calibration and what it was made from.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibrated {
    /// The calibration.
    pub calibration: Calibration,
    /// Static samples per IMU.
    pub samples: u64,
    /// Static segments.
    pub segments: usize,
    /// Frames left out because an IMU had no sample there.
    pub invalid: u64,
    /// With [`Selection::Detect`]: the static segments used, `(start, end)` \[s after the first
    /// frame\].
    pub detected: Option<Vec<(f64, f64)>>,
}

/// The static samples, per segment and IMU.
struct Static {
    bias: Vec<SensorBiasEstimator<f64>>,
    segments: Vec<Vec<Vec<[f64; 3]>>>,
    /// The accelerometers beside `segments` \[m/s^2\] (if the log has them; else each segment
    /// holds no IMU).
    accel: Vec<Vec<Vec<[f64; 3]>>>,
    /// The time of each segment's first sample \[s after the first frame\].
    start_s: Vec<f64>,
    frames: u64,
    last_rel_s: f64,
    /// The last frame read \[s after the first\].
    read_s: f64,
    /// The last frame counted in `frames` (before the window's end) \[s after the first\].
    counted_s: f64,
    invalid: u64,
}

fn collect(
    reader: &mut dyn FrameReader,
    selection: &Selection,
    progress: &mut dyn FnMut(u64),
) -> Result<Static> {
    let n = reader.meta().imu_count;
    let keep_accel = reader.meta().has_accel();
    let to_m_s2 = reader.meta().accel_unit.map_or(1.0, |u| u.to_m_s2());
    let mut s = Static {
        bias: (0..n).map(|_| SensorBiasEstimator::new()).collect(),
        segments: Vec::new(),
        accel: Vec::new(),
        start_s: Vec::new(),
        frames: 0,
        last_rel_s: 0.0,
        read_s: 0.0,
        counted_s: 0.0,
        invalid: 0,
    };
    let mut frame = Frame::for_meta(reader.meta());
    let mut current: Option<usize> = None;
    let mut t0_ns = None;
    while reader.next_frame(&mut frame)? {
        let t0 = *t0_ns.get_or_insert(frame.t_ns);
        let rel = (frame.t_ns - t0) as f64 * 1e-9;
        let index = s.frames;
        // the last stamp read, the frame past the window's end too (for the window's check)
        s.read_s = rel;
        let (segment, past_end) = match selection {
            Selection::All | Selection::Detect(_) => (Some(0), false),
            Selection::Window { from_s, to_s } => (
                (from_s.is_none_or(|f| rel >= f) && to_s.is_none_or(|t| rel < t)).then_some(0),
                to_s.is_some_and(|t| rel >= t),
            ),
            Selection::Sections(r) => (
                r.iter().position(|x| index >= x.start && index < x.end),
                r.iter().all(|x| index >= x.end),
            ),
        };
        if past_end {
            break;
        }
        // the frames read (the one past the window's end is not) and the stamp of the last
        // give the log's rate
        s.frames += 1;
        s.counted_s = rel;
        if s.frames.is_multiple_of(65_536) {
            progress(reader.bytes_read());
        }
        let Some(seg) = segment else {
            current = None;
            continue;
        };
        if frame.valid.iter().any(|v| !v) {
            // a frame without every IMU breaks the Allan analysis' uniform sampling
            s.invalid += 1;
            current = None;
            continue;
        }
        if current != Some(seg) || s.segments.is_empty() {
            s.segments.push(vec![Vec::new(); n]);
            s.accel
                .push(vec![Vec::new(); if keep_accel { n } else { 0 }]);
            s.start_s.push(rel);
            current = Some(seg);
        }
        let last = s.segments.len() - 1;
        for i in 0..n {
            s.bias[i].push(frame.gyro[i]);
            s.segments[last][i].push(frame.gyro[i]);
        }
        if keep_accel {
            for (i, a) in s.accel[last].iter_mut().enumerate() {
                a.push(frame.accel[i].map(|x| x * to_m_s2));
            }
        }
        s.last_rel_s = rel;
    }
    Ok(s)
}

/// Keeps only the stretches at rest of every collected segment ([`Selection::Detect`]), and
/// the bias estimators on them; returns the segments kept, `(start, end)` \[s\].
fn keep_static(
    s: &mut Static,
    rate_hz: f64,
    options: &StaticOptions,
    source: &str,
) -> Result<Vec<(f64, f64)>> {
    let (mut segments, mut start_s, mut used) = (Vec::new(), Vec::new(), Vec::new());
    let mut accel = Vec::new();
    let (mut windows, mut at_rest) = (0, 0);
    // one noise floor for the whole log: a piece cut off by a gap is judged against the rest
    // found in the others
    let (index, pieces) = pieces_of(s);
    let found = detect_pieces(&pieces, rate_hz, None, options)?;
    let noise = found
        .first()
        .map(|d| d.noise_var.clone())
        .unwrap_or_default();
    for (&k, d) in index.iter().zip(&found) {
        let seg = &s.segments[k];
        (windows, at_rest) = (windows + d.windows(), at_rest + d.static_windows());
        for g in &d.segments {
            let t0 = s.start_s[k] + g.start as f64 / rate_hz;
            used.push((t0, s.start_s[k] + g.end as f64 / rate_hz));
            start_s.push(t0);
            segments.push(
                seg.iter()
                    .map(|x| x[g.start..g.end].to_vec())
                    .collect::<Vec<_>>(),
            );
            accel.push(
                s.accel[k]
                    .iter()
                    .map(|x| x[g.start..g.end].to_vec())
                    .collect::<Vec<_>>(),
            );
        }
    }
    if segments.is_empty() {
        fail!(
            "{source}: no stretch at rest of at least {} s (the moving-variance test found {at_rest} \
             of {windows} windows of {} s at rest: variance at most {} times the white noise of \
             every gyroscope{} channel); calibration needs data at rest: give the static part \
             with --from-s/--to-s or --sections",
            options.min_segment_s,
            options.window_s,
            options.variance_ratio,
            if s.accel.iter().any(|a| !a.is_empty()) {
                " and accelerometer"
            } else {
                ""
            }
        );
    }
    same_rate(&segments, &used, &noise, source)?;
    s.bias = (0..s.bias.len())
        .map(|_| SensorBiasEstimator::new())
        .collect();
    for seg in &segments {
        for (i, b) in s.bias.iter_mut().enumerate() {
            for r in &seg[i] {
                b.push(*r);
            }
        }
    }
    (s.segments, s.start_s, s.accel) = (segments, start_s, accel);
    Ok(used)
}

/// One stretch of the log: per sensor (gyroscopes, then accelerometers) its samples.
type Piece<'a> = Vec<&'a [[f64; 3]]>;

/// The collected segments of `s` that have samples, as pieces for [`detect_pieces`], with the
/// index of each in `s.segments`.
fn pieces_of(s: &Static) -> (Vec<usize>, Vec<Piece<'_>>) {
    s.segments
        .iter()
        .zip(&s.accel)
        .enumerate()
        .filter(|(_, (seg, _))| seg.first().is_some_and(|x| !x.is_empty()))
        .map(|(k, (seg, acc))| (k, seg.iter().chain(acc).map(Vec::as_slice).collect()))
        .unzip()
}

/// Apart by more than this many white-noise standard deviations of one sample, two stretches
/// at rest are not both at rest.
const SAME_RATE_SIGMAS: f64 = 5.0;

/// An error if the gyroscope means of the stretches found at rest (`segments`, each `[IMU][k]`,
/// at `used` \[s\]) differ: by more than [`SAME_RATE_SIGMAS`] white-noise standard deviations
/// of one sample (`noise` = the variances, `3 i + a`) plus 10 standard errors of the means. A
/// constant rotation (a turntable, a steady turn about the vertical, which the accelerometers
/// do not see either) passes the moving-variance test like rest, and would be averaged into the
/// bias; a sensor's bias does not wander by 5 sigma of its white noise within one log.
fn same_rate(
    segments: &[Vec<Vec<[f64; 3]>>],
    used: &[(f64, f64)],
    noise: &[f64],
    source: &str,
) -> Result<()> {
    let mean = |x: &[[f64; 3]], a: usize| x.iter().map(|r| r[a]).sum::<f64>() / x.len() as f64;
    let imus = segments.first().map_or(0, Vec::len);
    for i in 0..imus {
        for a in 0..3 {
            let var = noise[3 * i + a];
            let m: Vec<(f64, f64)> = segments
                .iter()
                .map(|seg| (mean(&seg[i], a), (var / seg[i].len() as f64).sqrt()))
                .collect();
            for j in 1..m.len() {
                let (lo, hi) = (&m[j - 1], &m[j]);
                let tol = SAME_RATE_SIGMAS * var.sqrt() + 10.0 * lo.1.hypot(hi.1);
                if (hi.0 - lo.0).abs() > tol {
                    fail!(
                        "{source}: the stretches found at rest read different rates: IMU {i} \
                         axis {}: {:.6} at {:.2}-{:.2} s, {:.6} at {:.2}-{:.2} s (in the log's \
                         gyro unit; more than {SAME_RATE_SIGMAS} times the white noise of one \
                         sample apart): a constant rotation looks like rest to a gyroscope; give \
                         the static part with --from-s/--to-s or --sections",
                        ["x", "y", "z"][a],
                        lo.0,
                        used[j - 1].0,
                        used[j - 1].1,
                        hi.0,
                        used[j].0,
                        used[j].1
                    );
                }
            }
        }
    }
    Ok(())
}

/// An error if the data given as static (a window, sections or the whole log) move: the
/// moving-variance test of [`crate::static_detect`] against one noise floor over all of them.
fn check_at_rest(s: &Static, rate_hz: f64, source: &str) -> Result<()> {
    let options = StaticOptions::default();
    let (index, pieces) = pieces_of(s);
    // too short for one window: nothing to test
    let Ok(found) = detect_pieces(&pieces, rate_hz, None, &options) else {
        return Ok(());
    };
    let (mut windows, mut moving, mut first) = (0, 0, Vec::new());
    for (&k, d) in index.iter().zip(&found) {
        let t0 = s.start_s[k];
        windows += d.windows();
        moving += d.moving_windows();
        first.extend(
            (d.at_rest.iter().enumerate())
                .filter(|(_, rest)| !**rest)
                .map(|(w, _)| t0 + (w * d.window) as f64 / rate_hz),
        );
    }
    if moves(moving, windows) {
        let at: Vec<String> = first.iter().take(5).map(|t| format!("{t:.1} s")).collect();
        fail!(
            "{source}: the data given as static move: {moving} of {windows} windows of {} s are not at rest (variance over {} times the white noise of a gyroscope{} axis; from {}{}); a calibration needs data at rest: give a static stretch, or leave out --from-s/--to-s/--sections/--whole-log to find them (--allow-motion uses these data anyway)",
            options.window_s,
            options.variance_ratio,
            if s.accel.iter().any(|a| !a.is_empty()) {
                " or accelerometer"
            } else {
                ""
            },
            at.join(", "),
            if first.len() > 5 { ", ..." } else { "" }
        );
    }
    Ok(())
}

/// An error if `selection`'s window starts or ends past the log's last frame (`last_s` after
/// its first).
fn check_window(selection: &Selection, last_s: f64, rate_hz: f64, source: &str) -> Result<()> {
    match selection {
        Selection::Window { from_s, to_s } => {
            window_in_log(*from_s, *to_s, last_s, rate_hz).map_err(|e| e.context(source))
        }
        _ => Ok(()),
    }
}

/// An error if the window `[from_s, to_s)` (`--from-s`, `--to-s`, s after the first frame)
/// starts or ends past the end of a log whose last frame is `last_s` after its first: the log
/// lasts one sample period longer, `last_s + 1 / rate_hz`.
pub fn window_in_log(
    from_s: Option<f64>,
    to_s: Option<f64>,
    last_s: f64,
    rate_hz: f64,
) -> Result<()> {
    let end_s = last_s + 1.0 / rate_hz;
    for (name, v) in [("--from-s", from_s), ("--to-s", to_s)] {
        if let Some(v) = v
            && v > end_s
        {
            fail!("{name} {v} s is past the end of the log ({end_s:.3} s long)");
        }
    }
    Ok(())
}

/// The overlapping Allan variance at `m` pooled over the segments of IMU `i`, axis `a`
/// (weighted by their terms): (variance sum, terms).
fn pooled_oadev(
    segments: &[Vec<Vec<[f64; 3]>>],
    i: usize,
    a: usize,
    rate_hz: f64,
    m: u64,
) -> Result<(f64, u64)> {
    let mut v = (0.0, 0u64);
    for seg in segments {
        let y: Vec<f64> = seg[i].iter().map(|r| r[a]).collect();
        if (y.len() as u64) <= 2 * m {
            continue;
        }
        let phase = Phase::from_rate(y, rate_hz)?;
        let (d, n) = deviation_at(phase.samples(), 1.0 / rate_hz, Deviation::Oadev, m);
        if n > 0 {
            v.0 += d * d * n as f64;
            v.1 += n;
        }
    }
    Ok(v)
}

/// One axis' Allan analysis of its longest static segment: the noise terms from the OADEV
/// curve (the weighted fit of the whole IEEE 952 model and the paper's slope lines), and the
/// TOTDEV curve the bias's standard error is read from.
struct AxisAllan {
    fit: NoiseTerms,
    slope: NoiseTerms,
    totdev: Curve,
}

/// The Allan analysis of every IMU and axis (index `3 i + a`) of `segments` (n IMUs, values in
/// `rate_unit`) on the longest static segment, or why there is none; and that segment's
/// length \[s\].
fn analyse_axes(
    segments: &[Vec<Vec<[f64; 3]>>],
    n: usize,
    rate_hz: f64,
    rate_unit: &str,
) -> (Vec<std::result::Result<AxisAllan, String>>, f64) {
    let Some(seg) = segments.iter().max_by_key(|seg| seg[0].len()) else {
        return (
            (0..3 * n)
                .map(|_| Err("no static segment".into()))
                .collect(),
            0.0,
        );
    };
    let options = Options {
        deviations: vec![Deviation::Oadev, Deviation::Totdev],
        ..Options::default()
    };
    let units = fit::TermUnits::for_rate_unit(rate_unit);
    let mut phases = Vec::with_capacity(3 * n);
    let mut failed = Vec::with_capacity(3 * n);
    for k in 0..3 * n {
        let y: Vec<f64> = seg[k / 3].iter().map(|r| r[k % 3]).collect();
        match Phase::from_rate(y, rate_hz) {
            Ok(p) => {
                phases.push(p);
                failed.push(None);
            }
            Err(e) => failed.push(Some(format!("no Allan curve: {e}"))),
        }
    }
    let mut analyses = analyze_many(&phases, &options).into_iter();
    drop(phases);
    let out = failed
        .into_iter()
        .map(|failed| {
            if let Some(why) = failed {
                return Err(why);
            }
            let analysis = analyses
                .next()
                .ok_or("internal: analysis missing")?
                .map_err(|e| format!("no Allan curve: {e}"))?;
            let curve = analysis.curve(Deviation::Oadev).ok_or("no OADEV curve")?;
            Ok(AxisAllan {
                fit: fit::weighted_fit(&curve.points, options.confidence, &units),
                slope: fit::slope_lines(&curve.points, &units),
                totdev: analysis
                    .curve(Deviation::Totdev)
                    .ok_or("no TOTDEV curve")?
                    .clone(),
            })
        })
        .collect();
    (out, seg[0].len() as f64 / rate_hz)
}

/// The standard error of the bias (the mean of every static sample) of one axis: the Allan
/// deviation at tau = the length of each static segment, read from the total deviation
/// `sigma_A(tau)` of the longest one ([`Curve::power_law_at`]: measured up to half its length,
/// extrapolated beyond along the power law of its last decade, slope between -1/2 and +1/2),
/// pooled over the segments `j` of `n_j` samples at `rate_hz`, and never below the white-noise
/// value `white_se = std / sqrt(n)`:
///
/// `sigma_b^2 = max(white_se^2, sum_j (n_j / n)^2 sigma_A^2(T_j))`,  `T_j = n_j / rate_hz`,
/// `n = sum_j n_j`.
///
/// For one segment of length T, `sigma_A^2(T)` is half the mean square difference between the
/// mean of this stretch and that of the next stretch as long: how well the bias carries over. For
/// white noise it is `sigma^2 / n` (`sigma_A^2(T) = N^2 / T`, `sigma^2 = N^2 rate_hz`), the
/// textbook value; with bias instability it stays on the flat floor `0.664 B`, with rate random
/// walk it grows as `K sqrt(T / 3)`, where `std / sqrt(n)` keeps falling. A record of length T
/// shows its noise at scales up to T/2 only, so what it gives is uncertain too: in simulation
/// (`tests/calibrate_bias_error.rs`) white noise gets 1.0 to 2.2 times `sigma / sqrt(n)` (mean
/// 1.19: the longest taus cannot rule out correlated noise), and white noise plus a strong rate
/// random walk gets 0.57 of the truth, where `std / sqrt(n)` gets 0.10. Segments count as
/// independent (weights of the pooled mean). `None` if the curve has fewer than two usable points.
///
/// # Examples
/// ```
/// use mimu_allan::{analysis::{Curve, Point}, noise_id::NoiseIdMethod, Deviation};
/// // white noise of N = 0.01 deg/sqrt(s) at 100 Hz (sigma = 0.1 deg/s): TOTDEV = N / sqrt(tau)
/// let points = (0..20).map(|j| {
///     let t = 15.0 * 10f64.powf(-0.1 * j as f64);
///     Point { m: j + 1, tau_s: t, dev: 0.01 / t.sqrt(), n: 100, ci_low: 0.0, ci_high: 1.0,
///             alpha: 0, edf: 10.0, noise_id: NoiseIdMethod::Lag1Acf }
/// }).rev().collect();
/// let curve = Curve { deviation: Deviation::Totdev, points };
/// // three segments, 6000 samples: sigma / sqrt(n)
/// let white = 0.1 / 6000f64.sqrt();
/// let se = mimu::calibrate::bias_std_error(&curve, &[1000, 2000, 3000], 100.0, 0.5 * white);
/// assert!((se.unwrap() / white - 1.0).abs() < 1e-12);
/// // never below the white-noise value given
/// let se = mimu::calibrate::bias_std_error(&curve, &[1000, 2000, 3000], 100.0, 2.0 * white);
/// assert_eq!(se, Some(2.0 * white));
/// ```
pub fn bias_std_error(
    totdev: &Curve,
    segment_samples: &[usize],
    rate_hz: f64,
    white_se: f64,
) -> Option<f64> {
    let n: f64 = segment_samples.iter().map(|&k| k as f64).sum();
    let mut v = 0.0;
    for &k in segment_samples.iter().filter(|&&k| k > 0) {
        let sigma = totdev.power_law_at(k as f64 / rate_hz, -0.5, 0.5)?;
        v += (k as f64 / n).powi(2) * sigma * sigma;
    }
    Some(v.max(white_se * white_se).sqrt())
}

/// Where a white-noise density comes from ([`white_density`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Density {
    /// The weighted fit's N.
    Fit,
    /// The overlapping Allan deviation at tau = 1 s (eq 25).
    OneSecond,
    /// `std / sqrt(rate_hz)`.
    SampleStd,
}

/// The white-noise density of IMU `i`, axis `a` of `segments` (the gyro's ARW, the
/// accelerometer's VRW; unit * sqrt(s)): the weighted fit's N over the taus where the model
/// holds (a low-pass filter's attenuation at the short taus accounted for), also on static data
/// too short for tau = 1 s (`allan_ok` false: the fit needs only its 7 taus, and `std /
/// sqrt(rate_hz)` reads a 42 Hz DLPF's noise a third low); where it gives none, the overlapping
/// Allan deviation at tau = 1 s pooled over the segments (eq 25: sigma(1 s) = N); with neither,
/// `std / sqrt(rate_hz)`.
fn white_density(
    segments: &[Vec<Vec<[f64; 3]>>],
    (i, a): (usize, usize),
    analysis: &std::result::Result<AxisAllan, String>,
    allan_ok: bool,
    std: f64,
    rate_hz: f64,
) -> Result<(f64, Density)> {
    let fitted = analysis.as_ref().ok().and_then(|x| fitted_arw(&x.fit.arw));
    Ok(match fitted {
        Some(n) => (n, Density::Fit),
        None if allan_ok => {
            let var1 = pooled_oadev(segments, i, a, rate_hz, rate_hz.round() as u64)?;
            if var1.1 > 0 {
                ((var1.0 / var1.1 as f64).sqrt(), Density::OneSecond)
            } else {
                (arw_from_sample_std(std, rate_hz), Density::SampleStd)
            }
        }
        None => (arw_from_sample_std(std, rate_hz), Density::SampleStd),
    })
}

/// The std per IMU and axis of `segments` about each segment's own mean (pooled over the
/// segments, so that poses of different attitude do not add gravity's change).
fn pooled_std(segments: &[Vec<Vec<[f64; 3]>>], i: usize, a: usize) -> f64 {
    let (mut ss, mut dof) = (0.0, 0usize);
    for seg in segments {
        let x = &seg[i];
        if x.len() < 2 {
            continue;
        }
        let mean = x.iter().map(|r| r[a]).sum::<f64>() / x.len() as f64;
        ss += x.iter().map(|r| (r[a] - mean).powi(2)).sum::<f64>();
        dof += x.len() - 1;
    }
    (ss / dof.max(1) as f64).sqrt()
}

/// The accelerometers' VRW (m/s/sqrt(s)) of every IMU from the Allan analysis of their static
/// data, as the gyros' ARW ([`white_density`]); returns the sentence saying how.
fn accel_noise(
    s: &Static,
    imus: &mut [ImuCalibration],
    rate_hz: f64,
    allan_ok: bool,
) -> Result<String> {
    let (allan, _) = analyse_axes(&s.accel, imus.len(), rate_hz, "m/s^2");
    let (mut at_one_s, mut from_std) = (Vec::new(), Vec::new());
    let mut constant = Vec::new();
    for (i, c) in imus.iter_mut().enumerate() {
        let mut vrw = [0.0; 3];
        for (a, v) in vrw.iter_mut().enumerate() {
            let std = pooled_std(&s.accel, i, a);
            let (n, from) =
                white_density(&s.accel, (i, a), &allan[3 * i + a], allan_ok, std, rate_hz)?;
            match from {
                Density::OneSecond => at_one_s.push(format!("imu{i} axis {a}")),
                Density::SampleStd => from_std.push(format!("imu{i} axis {a}")),
                Density::Fit => {}
            }
            *v = n;
        }
        if vrw.iter().all(|v| v.is_finite() && *v > 0.0) {
            c.vrw = Some(vrw);
        } else {
            constant.push(format!("imu{i}"));
        }
    }
    let mut m = "vrw [m/s/sqrt(s)]: the weighted fit's white-noise term of the overlapping Allan \
         deviation of each accelerometer channel at rest (as the ARW)"
        .to_string();
    if !at_one_s.is_empty() {
        m += &format!("; at tau = 1 s for {}", at_one_s.join(", "));
    }
    if !from_std.is_empty() {
        m += &format!(
            "; sample std / sqrt(rate_hz) (white noise assumed{}) for {}",
            if allan_ok {
                ""
            } else {
                "; too short for the Allan deviation at tau = 1 s"
            },
            from_std.join(", ")
        );
    }
    if !constant.is_empty() {
        m += &format!(
            "; none for {} (constant accelerometer data at rest)",
            constant.join(", ")
        );
    }
    Ok(m)
}

/// One axis of a term from mimu-allan's [`Term`]: its value and bounds, or its reason.
fn axis_term(t: &Term) -> AxisTerm {
    match (t.value, t.ci_low, t.ci_high) {
        (Some(v), Some(lo), Some(hi))
            if [v, lo, hi].iter().all(|x| x.is_finite()) && 0.0 <= lo && lo <= v && v <= hi =>
        {
            AxisTerm::estimate(v, lo, hi, t.tau_s.filter(|x| x.is_finite() && *x > 0.0))
        }
        (Some(v), lo, hi) => AxisTerm::absent(format!(
            "the fit gave {v} with bounds {lo:?}, {hi:?}, not a finite interval around it"
        )),
        _ => AxisTerm::absent(
            t.reason
                .clone()
                .unwrap_or_else(|| "the data cannot support it".into()),
        ),
    }
}

/// The `[imu.noise]` table of one IMU from the fits of its three axes.
fn imu_noise(
    axes: [&std::result::Result<AxisAllan, String>; 3],
    unit: GyroUnit,
    segment_s: f64,
) -> ImuNoise {
    let units = fit::TermUnits::for_rate_unit(&unit.to_string());
    let term = |unit: &str, pick: fn(&NoiseTerms) -> &Term| {
        let [x, y, z] = axes.map(|a| match a {
            Ok(a) => axis_term(pick(&a.fit)),
            Err(why) => AxisTerm::absent(why.clone()),
        });
        NoiseTerm {
            unit: unit.to_string(),
            x,
            y,
            z,
        }
    };
    ImuNoise {
        method: "weighted_fit".into(),
        confidence: Options::default().confidence,
        segment_s,
        arw: term(&units.arw, |t| &t.arw),
        bias_instability: term(&units.bias_instability, |t| &t.bias_instability),
        rrw: term(&units.rrw, |t| &t.rrw),
        quantization: term(&units.quantization, |t| &t.quantization),
        rate_ramp: term(&units.rate_ramp, |t| &t.rate_ramp),
    }
}

/// Calibrates the array of `reader` from its static part (see the module documentation).
/// `progress` gets the bytes read so far, now and then.
pub fn calibrate(
    reader: &mut dyn FrameReader,
    options: &CalibrateOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Calibrated> {
    let meta = reader.meta().clone();
    let mut s = collect(reader, &options.selection, progress)?;
    let rate_hz = meta
        .nominal_rate_hz
        .unwrap_or_else(|| s.frames.saturating_sub(1) as f64 / s.counted_s.max(f64::MIN_POSITIVE));
    let detected = match &options.selection {
        Selection::Detect(o) => Some(keep_static(&mut s, rate_hz, o, &options.source)?),
        Selection::Window { .. } => {
            check_window(&options.selection, s.read_s, rate_hz, &options.source)?;
            None
        }
        _ => None,
    };
    if detected.is_none() && !options.allow_motion {
        check_at_rest(&s, rate_hz, &options.source)?;
    }
    let samples = s
        .bias
        .first()
        .and_then(|b| b.axis(0))
        .map_or(0, |a| a.count);
    if samples < 2 {
        fail!(
            "{}: fewer than 2 static samples selected (check --from-s/--to-s or --sections)",
            options.source
        );
    }
    let unit = meta.gyro_unit;
    let (m1, m3) = ((rate_hz.round()) as u64, (3.0 * rate_hz).round() as u64);
    let terms = |m: u64| -> u64 {
        s.segments
            .iter()
            .map(|seg| (seg[0].len() as u64).saturating_sub(2 * m))
            .sum()
    };
    let allan_ok = terms(m1) >= MIN_ALLAN_TERMS_PER_M * m1;
    let rrw_ok = terms(m3) >= MIN_ALLAN_TERMS_PER_M * m3;
    let (allan, segment_s) = analyse_axes(&s.segments, meta.imu_count, rate_hz, &unit.to_string());
    let segment_samples: Vec<usize> = s.segments.iter().map(|seg| seg[0].len()).collect();
    let mut rrw_missing = Vec::new();
    let mut white_se = Vec::new();
    let (mut at_one_s, mut arw_from_std) = (Vec::new(), Vec::new());
    let mut imus = Vec::with_capacity(meta.imu_count);
    for i in 0..meta.imu_count {
        let (mut b, mut std, mut arw, mut rrw) = ([0.0; 3], [0.0; 3], [0.0; 3], [f64::NAN; 3]);
        let mut se = [0.0; 3];
        for a in 0..3 {
            let axis = s.bias[i]
                .axis(a)
                .ok_or_else(|| Error::invalid(format!("imu{i} axis {a}: no samples")))?;
            (b[a], std[a]) = (axis.bias_dps, axis.std_dps);
            let analysis = &allan[3 * i + a];
            let (n, from) = white_density(
                &s.segments,
                (i, a),
                analysis,
                allan_ok,
                axis.std_dps,
                rate_hz,
            )?;
            arw[a] = n;
            match from {
                Density::OneSecond => at_one_s.push(format!("imu{i} axis {a}")),
                Density::SampleStd => arw_from_std.push(format!("imu{i} axis {a}")),
                Density::Fit => {}
            }
            if rrw_ok && pooled_oadev(&s.segments, i, a, rate_hz, m3)?.1 > 0 {
                // the +1/2 slope line's value at tau = 3 s = K (eq 26), in unit / sqrt(s)
                match analysis.as_ref().map(|x| &x.slope.rrw) {
                    Ok(Term { value: Some(k), .. }) => rrw[a] = *k,
                    Ok(term) => rrw_missing.push(format!(
                        "imu{i} axis {a}: {}",
                        term.reason.as_deref().unwrap_or("no +1/2 slope")
                    )),
                    Err(why) => rrw_missing.push(format!("imu{i} axis {a}: {why}")),
                }
            }
            let from_curve = analysis.as_ref().ok().and_then(|x| {
                bias_std_error(&x.totdev, &segment_samples, rate_hz, axis.std_error_dps)
            });
            se[a] = from_curve.unwrap_or_else(|| {
                white_se.push(format!("imu{i} axis {a}"));
                axis.std_error_dps
            });
            if arw[a].is_nan() || arw[a] <= 0.0 {
                fail!(
                    "imu{i} axis {a}: the static data are constant, so their noise (ARW) is 0 and \
                     cannot weight the fusion; use a longer or noisier static log"
                );
            }
        }
        imus.push(ImuCalibration {
            index: i,
            bias: b,
            arw,
            rotation: None,
            position: None,
            vrw: None,
            accel_bias: None,
            rrw: rrw_ok
                .then_some(rrw)
                .filter(|r| r.iter().all(|v| v.is_finite())),
            std: Some(std),
            samples: Some(samples),
            name: meta.imu_names.get(i).cloned(),
            bias_std_error: Some(se),
            noise: Some(imu_noise(
                [&allan[3 * i], &allan[3 * i + 1], &allan[3 * i + 2]],
                unit,
                segment_s,
            )),
        });
    }
    let accel_method = if meta.has_accel() {
        Some(accel_noise(&s, &mut imus, rate_hz, allan_ok)?)
    } else {
        None
    };
    let noise_from_chain = options.kalibr.as_ref().is_some_and(|k| k.noise_from_chain);
    let accel_method = match &options.kalibr {
        Some(k) => {
            apply_kalibr(&mut imus, &meta.imu_names, unit, k)?;
            Some(format!(
                "{}position: the translation of Kalibr's T_i_b (r = -C_i_b^T t, m, body frame)",
                match accel_method {
                    Some(_) if noise_from_chain => "vrw: Kalibr accelerometer_noise_density \
                         (m/s^2/sqrt(Hz)) where the chain has it; "
                        .to_string(),
                    Some(m) => format!("{m}; "),
                    None => String::new(),
                }
            ))
        }
        None => accel_method,
    };
    let segments = s.segments.len();
    let calibration = Calibration {
        rate_hz,
        gyro_unit: unit,
        arw_method: Some(format!(
            "{}; {}",
            arw_method(
                noise_from_chain,
                rrw_ok,
                &rrw_missing,
                &at_one_s,
                &arw_from_std
            ),
            bias_method(&white_se)
        )),
        source: Some(format!(
            "{} ({samples} static samples in {segments} segment(s){}{})",
            options.source,
            if s.invalid > 0 {
                format!(", {} frames without every IMU left out", s.invalid)
            } else {
                String::new()
            },
            match &detected {
                Some(d) => format!(
                    "; found at rest by the moving-variance test (mimu::static_detect): {}",
                    describe_s(d)
                ),
                None => String::new(),
            }
        )),
        accel_method,
        imu: imus,
    };
    Ok(Calibrated {
        calibration,
        samples,
        segments,
        invalid: s.invalid,
        detected,
    })
}

/// Rotations (and, if asked, the noise) of the chain IMU matched to each log IMU.
fn apply_kalibr(
    imus: &mut [ImuCalibration],
    names: &[String],
    unit: GyroUnit,
    k: &KalibrOptions,
) -> Result<()> {
    let matched = k
        .chain
        .match_imus(names, k.matching)
        .map_err(|e| Error::invalid(format!("{}: {e}", k.chain_name)))?;
    let to_unit = GyroUnit::RadPerS.factor_to(unit);
    for (c, m) in imus.iter_mut().zip(matched) {
        c.rotation = Some(m.rotation_sensor_to_body());
        c.position = Some(position_from_t_i_b(&m.t_i_b));
        if k.noise_from_chain
            && let Some(v) = m.accelerometer_noise_density
        {
            // m/s^2/sqrt(Hz) = m/s/sqrt(s)
            c.vrw = Some([v; 3]);
        }
        if k.noise_from_chain {
            let arw = m.gyroscope_noise_density.ok_or_else(|| {
                Error::invalid(format!(
                    "{}: {} has no gyroscope_noise_density",
                    k.chain_name, m.name
                ))
            })?;
            // rad/s/sqrt(Hz) = rad/sqrt(s): the same number as an ARW in rad/s*sqrt(s)
            c.arw = [arw * to_unit; 3];
            c.rrw = m.gyroscope_random_walk.map(|r| [r * to_unit; 3]);
        }
        c.name = Some(format!(
            "{} (Kalibr {})",
            c.name.clone().unwrap_or_default(),
            m.name
        ));
    }
    Ok(())
}

/// The sentence that says where the noise terms come from.
/// The weighted fit's ARW when it is a finite estimate inside its interval.
fn fitted_arw(t: &Term) -> Option<f64> {
    match (t.value, t.ci_low, t.ci_high) {
        (Some(v), Some(lo), Some(hi)) if v.is_finite() && v > 0.0 && lo <= v && v <= hi => Some(v),
        _ => None,
    }
}

fn arw_method(
    from_chain: bool,
    rrw_ok: bool,
    rrw_missing: &[String],
    at_one_s: &[String],
    from_std: &[String],
) -> String {
    if from_chain {
        return "Kalibr gyroscope_noise_density (rad/s/sqrt(Hz)) as the ARW, gyroscope_random_walk as the RRW".to_string();
    }
    let mut arw = if at_one_s.is_empty() {
        "ARW from the weighted fit of the overlapping Allan deviation curve of the longest static segment (mimu-allan, \
         over the taus where the model holds: a low-pass filter's attenuation at short taus \
         accounted for)"
            .to_string()
    } else {
        format!(
            "ARW from the weighted fit of the overlapping Allan deviation curve of the longest static segment (mimu-allan); \
             the overlapping Allan deviation at tau = 1 s (eq 25) where the fit gives none: {}",
            at_one_s.join(", ")
        )
    };
    if !from_std.is_empty() {
        arw += &format!(
            "; sample std / sqrt(rate_hz) (white noise assumed; the static data, about 12 s \
             needed for tau = 1 s, give no fit) for {}",
            from_std.join(", ")
        );
    }
    format!(
        "{arw}; rrw at tau = 3 s (eq 26){}",
        if !rrw_ok {
            " not available: static data shorter than about 36 s".to_string()
        } else if !rrw_missing.is_empty() {
            format!(
                " (the +1/2 slope line of the OADEV curve); left out, the data cannot support it: {}",
                rrw_missing.join("; ")
            )
        } else {
            " (the +1/2 slope line of the OADEV curve of the longest static segment)".to_string()
        }
    )
}

/// The sentence that says how the bias's standard error was obtained; `white` lists the axes
/// whose Allan fit had no term, which fall back to `std / sqrt(n)`.
fn bias_method(white: &[String]) -> String {
    let mut m = "bias_std_error: the total deviation of the longest static segment at tau = each \
                 segment's length (extrapolated beyond half its length along the power law of its \
                 last decade of taus), pooled as sigma_b^2 = sum_j (n_j/n)^2 sigma_A^2(T_j), never \
                 below std/sqrt(n) (its value for white noise)"
        .to_string();
    if !white.is_empty() {
        m += &format!(
            "; std/sqrt(n) (white noise assumed) for {}, which have no Allan curve",
            white.join(", ")
        );
    }
    m
}
