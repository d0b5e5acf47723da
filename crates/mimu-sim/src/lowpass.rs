//! A sensor's internal low-pass filter and decimation: the gyro is sampled at a high internal
//! rate `f_int`, filtered there, and every `D`-th filtered sample (`D = f_int / f_out`) is
//! reported. Nearly every MEMS gyro works this way (the MPU9150's DLPF, the ADIS16405's Bartlett
//! window), and the filter is what bends the Allan deviation below the white-noise line at short
//! taus.
//!
//! Filters ([`LowPass`]):
//! - `butterworth`: a digital Butterworth of order `n` and cutoff `f_c` by the bilinear transform
//!   with pre-warping, `K = tan(pi f_c / f_int)`, as cascaded second-order sections (plus one
//!   first-order section for odd `n`). Section `k` of the analog prototype
//!   `1 / (s^2 + a_k s + 1)`, `a_k = 2 sin(pi (2k - 1) / (2n))`, becomes
//!   `b = K^2 [1, 2, 1] / d`, `a = [1, 2 (K^2 - 1) / d, (1 - a_k K + K^2) / d]`,
//!   `d = 1 + a_k K + K^2`; the first-order `1 / (s + 1)` becomes `b = K [1, 1] / (1 + K)`,
//!   `a = [1, (K - 1) / (K + 1)]`. Unit gain at DC.
//! - `moving_average`: the mean of the last `L` internal samples, `H(z) = (1/L) sum z^-j`.
//! - `mpu9150_dlpf`: the MPU9150's `DLPF_CFG` 1..=6, bandwidths 188, 98, 42, 20, 10, 5 Hz at its
//!   1 kHz internal gyro rate ([`DLPF_CUTOFF_HZ`]), modelled as a 2nd-order Butterworth at that
//!   bandwidth (the datasheet gives only bandwidth and delay: 1.9 .. 18.6 ms; the Butterworth's
//!   delay at DC, `sqrt(2) / (2 pi f_c)`, is 1.2 .. 45 ms).
//!
//! White noise after filtering and decimation. Decimating keeps every `D`-th sample, so the
//! filtered spectrum above `f_out / 2` folds back: the output's white level (its ARW, the Allan
//! deviation at taus well above the filter's time constant) is the internal one times
//!
//! ```text
//! g = sqrt( sum_{k=0}^{D-1} |H(exp(j 2 pi k / D))|^2 )            (H(1) = 1)
//! ```
//!
//! (the decimated autocorrelation `R(D l)` sums to `(1/D) sum_k S(2 pi k / D)`, Poisson). `g = 1`
//! for a moving average of length `D` (zeros at every alias), about 1.001 for a 42 Hz DLPF at
//! 1 kHz -> 200 Hz, and 1.4 for 188 Hz, whose band reaches past the output's Nyquist
//! frequency. The simulator divides the internal white noise by `g` so that the configured ARW
//! is the ARW of the output, as a user measures it ([`FilterStage::white_gain`]).
//!
//! # Examples
//! ```
//! use mimu_sim::lowpass::{FilterStage, LowPass};
//! let stage = FilterStage { internal_rate_hz: 1000.0, low_pass: LowPass::Mpu9150Dlpf { dlpf_cfg: 3 } };
//! assert_eq!(stage.decimation(200.0).unwrap(), 5);
//! let mut f = stage.filter().unwrap();
//! // unit DC gain: a constant passes unchanged once the filter has settled
//! f.reset_to(0.5);
//! assert!((f.step(0.5) - 0.5).abs() < 1e-12);
//! // |H| at the cutoff of a Butterworth is 1 / sqrt(2)
//! assert!((f.gain_at(42.0 / 1000.0) - 0.5f64.sqrt()).abs() < 1e-12);
//! let g = stage.white_gain(200.0).unwrap();
//! assert!(g > 1.0 && g < 1.002, "{g}");
//! assert!(stage.decimation(300.0).is_err()); // 1000 / 300 is not an integer
//! ```
use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// The MPU9150's gyro DLPF bandwidths \[Hz\] for `DLPF_CFG` = 1..=6 (datasheet register 26).
pub const DLPF_CUTOFF_HZ: [f64; 6] = [188.0, 98.0, 42.0, 20.0, 10.0, 5.0];

/// The MPU9150's internal gyro rate with the DLPF on (`DLPF_CFG` 1..=6) \[Hz\].
pub const DLPF_INTERNAL_RATE_HZ: f64 = 1000.0;

/// Highest Butterworth order accepted.
pub const MAX_BUTTERWORTH_ORDER: u32 = 8;

/// Longest moving average accepted, internal samples.
pub const MAX_MOVING_AVERAGE: u32 = 4096;

/// Which low-pass filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LowPass {
    /// Digital Butterworth (bilinear transform, pre-warped).
    Butterworth {
        /// Order, 1..=8.
        order: u32,
        /// Cutoff (-3 dB) frequency \[Hz\], below half the internal rate.
        cutoff_hz: f64,
    },
    /// Mean of the last `length` internal samples.
    MovingAverage {
        /// Window length, internal samples.
        length: u32,
    },
    /// The MPU9150's DLPF, `DLPF_CFG` 1..=6 ([`DLPF_CUTOFF_HZ`]): a 2nd-order Butterworth.
    Mpu9150Dlpf {
        /// The register value, 1..=6.
        dlpf_cfg: u8,
    },
}

impl LowPass {
    /// The MPU9150 DLPF setting whose bandwidth is `cutoff_hz` (188, 98, 42, 20, 10 or 5).
    pub fn dlpf_for_cutoff(cutoff_hz: f64) -> Result<LowPass, SimError> {
        DLPF_CUTOFF_HZ
            .iter()
            .position(|&c| c == cutoff_hz)
            .map(|i| LowPass::Mpu9150Dlpf {
                dlpf_cfg: i as u8 + 1,
            })
            .ok_or_else(|| {
                SimError::param(
                    "dlpf",
                    format!(
                        "{cutoff_hz} Hz is not an MPU9150 DLPF bandwidth (188, 98, 42, 20, 10, 5 Hz)"
                    ),
                )
            })
    }

    /// The equivalent Butterworth (order, cutoff \[Hz\]), `None` for a moving average.
    pub fn butterworth(&self) -> Result<Option<(u32, f64)>, SimError> {
        match *self {
            LowPass::Butterworth { order, cutoff_hz } => Ok(Some((order, cutoff_hz))),
            LowPass::MovingAverage { .. } => Ok(None),
            LowPass::Mpu9150Dlpf { dlpf_cfg } => match dlpf_cfg {
                1..=6 => Ok(Some((2, DLPF_CUTOFF_HZ[usize::from(dlpf_cfg) - 1]))),
                _ => Err(SimError::param(
                    "filter.low_pass.dlpf_cfg",
                    format!("{dlpf_cfg} is not 1..=6 (0 is the 8 kHz, 256 Hz mode, not simulated)"),
                )),
            },
        }
    }
}

/// The filter stage of a sensor: its internal rate and low-pass filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterStage {
    /// The internal sample rate \[Hz\], an integer multiple of the output rate.
    #[serde(default = "default_internal_rate_hz")]
    pub internal_rate_hz: f64,
    /// The filter.
    pub low_pass: LowPass,
}

fn default_internal_rate_hz() -> f64 {
    DLPF_INTERNAL_RATE_HZ
}

impl FilterStage {
    /// The MPU9150 DLPF `DLPF_CFG = dlpf_cfg` at its 1 kHz internal rate.
    pub fn mpu9150(dlpf_cfg: u8) -> FilterStage {
        FilterStage {
            internal_rate_hz: DLPF_INTERNAL_RATE_HZ,
            low_pass: LowPass::Mpu9150Dlpf { dlpf_cfg },
        }
    }

    /// The decimation factor `D = f_int / f_out`, which must be a whole number >= 1.
    pub fn decimation(&self, output_rate_hz: f64) -> Result<usize, SimError> {
        let r = self.internal_rate_hz / output_rate_hz;
        let d = r.round();
        if !(self.internal_rate_hz.is_finite() && d >= 1.0 && (r - d).abs() < 1e-9 * d) {
            return Err(SimError::param(
                "filter.internal_rate_hz",
                format!(
                    "{} Hz is not a whole multiple of the output rate {output_rate_hz} Hz (an \
                     MPU9150 behind its DLPF samples at 1 kHz / (1 + SMPLRT_DIV); choose such a \
                     rate, or no filter stage: `mimu simulate --dlpf off`)",
                    self.internal_rate_hz
                ),
            ));
        }
        Ok(d as usize)
    }

    /// A filter in its initial (zero) state, after checking the parameters.
    pub fn filter(&self) -> Result<Filter, SimError> {
        let fs = self.internal_rate_hz;
        if !(fs > 0.0 && fs.is_finite()) {
            return Err(SimError::param(
                "filter.internal_rate_hz",
                format!("{fs} is not a positive rate"),
            ));
        }
        match self.low_pass.butterworth()? {
            Some((order, fc)) => {
                if !(1..=MAX_BUTTERWORTH_ORDER).contains(&order) {
                    return Err(SimError::param(
                        "filter.low_pass.order",
                        format!("{order} is not 1..={MAX_BUTTERWORTH_ORDER}"),
                    ));
                }
                if !(fc > 0.0 && fc < 0.5 * fs) {
                    return Err(SimError::param(
                        "filter.low_pass.cutoff_hz",
                        format!("{fc} Hz is not between 0 and half the internal rate ({fs} Hz)"),
                    ));
                }
                Ok(Filter::Iir(butterworth_sections(order, fc / fs)))
            }
            None => {
                let LowPass::MovingAverage { length } = self.low_pass else {
                    unreachable!("only the moving average has no Butterworth form")
                };
                if !(1..=MAX_MOVING_AVERAGE).contains(&length) {
                    return Err(SimError::param(
                        "filter.low_pass.length",
                        format!("{length} is not 1..={MAX_MOVING_AVERAGE}"),
                    ));
                }
                Ok(Filter::Mean {
                    window: vec![0.0; length as usize],
                    next: 0,
                    sum: 0.0,
                })
            }
        }
    }

    /// The white-noise gain `g` of filtering and decimating to `output_rate_hz` (module docs).
    pub fn white_gain(&self, output_rate_hz: f64) -> Result<f64, SimError> {
        let d = self.decimation(output_rate_hz)?;
        let f = self.filter()?;
        Ok((0..d)
            .map(|k| f.gain_at(k as f64 / d as f64).powi(2))
            .sum::<f64>()
            .sqrt())
    }
}

/// A running low-pass filter.
#[derive(Debug, Clone, PartialEq)]
pub enum Filter {
    /// Cascaded second-order sections.
    Iir(Vec<BiquadSection>),
    /// Moving average.
    Mean {
        /// The last samples (ring buffer).
        window: Vec<f64>,
        /// The slot the next sample goes in.
        next: usize,
        /// Running sum of the window.
        sum: f64,
    },
}

/// One second-order section of a [`Filter::Iir`], transposed direct form II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiquadSection {
    b: [f64; 3],
    a: [f64; 2],
    s: [f64; 2],
}

fn butterworth_sections(order: u32, fc_over_fs: f64) -> Vec<BiquadSection> {
    let k = libm::tan(core::f64::consts::PI * fc_over_fs);
    let n = f64::from(order);
    let mut out = Vec::new();
    for j in 1..=order / 2 {
        let a = 2.0 * libm::sin(core::f64::consts::PI * (2.0 * f64::from(j) - 1.0) / (2.0 * n));
        let d = 1.0 + a * k + k * k;
        let b0 = k * k / d;
        out.push(BiquadSection {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) / d, (1.0 - a * k + k * k) / d],
            s: [0.0; 2],
        });
    }
    if order % 2 == 1 {
        let b0 = k / (1.0 + k);
        out.push(BiquadSection {
            b: [b0, b0, 0.0],
            a: [(k - 1.0) / (k + 1.0), 0.0],
            s: [0.0; 2],
        });
    }
    out
}

impl Filter {
    /// Filters one sample.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        match self {
            Filter::Iir(sections) => {
                let mut v = x;
                for s in sections.iter_mut() {
                    let y = s.b[0] * v + s.s[0];
                    s.s[0] = s.b[1] * v - s.a[0] * y + s.s[1];
                    s.s[1] = s.b[2] * v - s.a[1] * y;
                    v = y;
                }
                v
            }
            Filter::Mean { window, next, sum } => {
                *sum += x - window[*next];
                window[*next] = x;
                *next = (*next + 1) % window.len();
                *sum / window.len() as f64
            }
        }
    }

    /// Sets the state to that of a constant input `x` forever (no start-up transient).
    pub fn reset_to(&mut self, x: f64) {
        match self {
            Filter::Iir(sections) => {
                for s in sections.iter_mut() {
                    // unit DC gain: the output equals the input in the steady state
                    s.s[1] = (s.b[2] - s.a[1]) * x;
                    s.s[0] = (s.b[1] - s.a[0]) * x + s.s[1];
                }
            }
            Filter::Mean { window, next, sum } => {
                window.iter_mut().for_each(|w| *w = x);
                *next = 0;
                *sum = x * window.len() as f64;
            }
        }
    }

    /// `|H(exp(j 2 pi f))|` at the normalised frequency `f` = frequency / internal rate.
    pub fn gain_at(&self, f: f64) -> f64 {
        let w = core::f64::consts::TAU * f;
        // z^-1 = cos w - j sin w
        let (c1, s1) = (libm::cos(w), -libm::sin(w));
        let (c2, s2) = (libm::cos(2.0 * w), -libm::sin(2.0 * w));
        match self {
            Filter::Iir(sections) => sections
                .iter()
                .map(|s| {
                    let num = (
                        s.b[0] + s.b[1] * c1 + s.b[2] * c2,
                        s.b[1] * s1 + s.b[2] * s2,
                    );
                    let den = (1.0 + s.a[0] * c1 + s.a[1] * c2, s.a[0] * s1 + s.a[1] * s2);
                    libm::hypot(num.0, num.1) / libm::hypot(den.0, den.1)
                })
                .product(),
            Filter::Mean { window, .. } => {
                let l = window.len();
                let (re, im) = (0..l).fold((0.0, 0.0), |(re, im), j| {
                    let p = w * j as f64;
                    (re + libm::cos(p), im - libm::sin(p))
                });
                libm::hypot(re, im) / l as f64
            }
        }
    }
}

/// The noise of one channel as the sensor reports it behind its filter stage: a
/// [`crate::noise::ChannelNoise`] at the internal rate (white part divided by
/// [`FilterStage::white_gain`]), filtered, every `D`-th sample kept; the first output is the
/// first internal sample with the filter in its steady state. The known-truth generator of the
/// Allan tests (the array simulator does the same per sensor, with correlated white noise).
///
/// # Examples
/// ```
/// use mimu_sim::lowpass::{FilterStage, FilteredChannel};
/// use mimu_sim::noise::{AxisNoiseParams, FlickerModel};
/// let p = AxisNoiseParams { arw_deg_per_sqrt_s: 0.01, bias_dps: 0.5, ..Default::default() };
/// let stage = FilterStage::mpu9150(3);
/// let mut ch = FilteredChannel::new(&p, &FlickerModel::default(), &stage, 200.0, 1, 0).unwrap();
/// let y: Vec<f64> = (0..20_000).map(|_| ch.next_dps()).collect();
/// let mean = y.iter().sum::<f64>() / y.len() as f64;
/// assert!((mean - 0.5).abs() < 0.01);
/// ```
#[derive(Debug, Clone)]
pub struct FilteredChannel {
    noise: crate::noise::ChannelNoise,
    filter: Filter,
    decimation: usize,
    started: bool,
}

impl FilteredChannel {
    /// Channel `channel` of `seed` with `params` (the output's noise terms) at `output_rate_hz`.
    pub fn new(
        params: &crate::noise::AxisNoiseParams,
        flicker: &crate::noise::FlickerModel,
        stage: &FilterStage,
        output_rate_hz: f64,
        seed: u64,
        channel: u64,
    ) -> Result<Self, SimError> {
        let decimation = stage.decimation(output_rate_hz)?;
        let mut p = *params;
        p.arw_deg_per_sqrt_s /= stage.white_gain(output_rate_hz)?;
        Ok(FilteredChannel {
            noise: crate::noise::ChannelNoise::new(
                &p,
                flicker,
                stage.internal_rate_hz,
                seed,
                channel,
            )?,
            filter: stage.filter()?,
            decimation,
            started: false,
        })
    }

    /// The next output sample, deg/s.
    pub fn next_dps(&mut self) -> f64 {
        if !self.started {
            self.started = true;
            let x = self.noise.next_dps();
            self.filter.reset_to(x);
            return self.filter.step(x);
        }
        let mut y = 0.0;
        for _ in 0..self.decimation {
            y = self.filter.step(self.noise.next_dps());
        }
        y
    }
}
