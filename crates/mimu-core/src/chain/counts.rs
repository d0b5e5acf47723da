//! The chain from raw int16 counts, in fixed point: the board's per-frame path.
//!
//! [`CountsChain`] runs the same steps as [`FusionChain`] (bias removal, rotation, MMSE fusion,
//! UFIR K = 1, the N-point moving average), but takes the gyros' raw counts `q_ik` (LSB) and
//! does the per-frame work of an all-valid frame in integers, because an FPU-less Cortex-M3
//! pays 50-100 instructions for every f32 operation.
//!
//! Layer 1, all sensors valid. The all-valid linear map of the chain (see [`super`]) with the
//! LSB scale `s` (deg/s per LSB) folded in, in Q-format with `F` fractional bits:
//!
//! ```text
//! Z_a = sum_i sum_k C_aik q_ik - D_a,   C_aik = round(2^F s c_aik),   D_a = round(2^F d_a),
//! ```
//!
//! with `c_aik = w_ia R_i[a][k]` and `d_a = sum_ik c_aik b_ik` computed in f64 from the f32
//! calibration, `round` to nearest (halves away from zero), C in i32 and the sum in i64 (one
//! `smlal` per nonzero coefficient on a Cortex-M3). `Z_a 2^-F` is the fused rate in deg/s.
//! `F` is the largest value <= 40 for which every `|C| < 2^31` and the window sum below cannot
//! overflow (36 for the self-test board: MPU9150s at +-2000 deg/s, s = 1/16.4, weights near 1/4).
//!
//! Layer 1, a masked sensor: the f32 general path of [`FusionChain::fuse`] on `q s`; its
//! fused rate enters layer 2 as `Z_a = round(2^F z_a)` (exact in f32: a product by a power of
//! two), clamped to the range the all-valid path can reach.
//!
//! Layer 2: per axis, the exact i64 sum of the last `n = min(frames, N)` values `Z`; the
//! filtered rate is `fl32(fl32(sum) * fl32(2^-F / n))`. The sum is exact, so nothing drifts and
//! nothing is recomputed.
//!
//! Outputs are f32: the fused rate `fl32(fl32(Z) 2^-F)` (one rounding; the product by the
//! power of two is exact, and done as a shift of the exponent field) or the general path's f32
//! value, and the filtered rate above.
//!
//! Error bound against the f64 chain ([`FusionChain<f64>`] on `q s`, same calibration widened
//! to f64), for an all-valid frame with rate `z` (deg/s):
//!
//! ```text
//! |fused - z| <= 2^-(F+1) (sum_{C_aik != 0} |q_ik| + 1) + 2^-24 |z| + e64
//! ```
//!
//! (coefficient and offset rounding, the f32 rounding of the output; `e64` is the f64 chain's
//! own rounding, below 1e-12 deg/s here). A window of all-valid frames has the window mean of
//! the first term, plus `3 * 2^-24 |mean|` for the three f32 roundings of the mean. At F = 36
//! and full scale (|q| <= 32768 on 4 sensors) the first term is below 1e-6 deg/s; for rates
//! up to 50 deg/s the f32 terms are below 1e-5 deg/s, so the fused and filtered outputs stay
//! within 1.1e-5 deg/s of the f64 chain. Frames with a masked sensor add the f32 general
//! path's rounding (relative, a few 2^-24) for the frames in the window.
//!
//! Integer arithmetic is exact and f32 `* /` and int-to-float conversions are correctly
//! rounded on every IEEE platform (soft-float included), so the host and the MCU produce the
//! same bits.
//!
//! # Examples
//! ```
//! use mimu_core::calib::SensorCalib;
//! use mimu_core::chain::CountsChain;
//! use mimu_core::frame::Rotation;
//! use mimu_core::ufir::PolyConfig;
//! let s = SensorCalib { bias_dps: [0.5f32, 0.0, 0.0], variance_dps2: [0.02; 3], rotation: Rotation::identity() };
//! let mut c = CountsChain::<2, 32>::new(&[s, s], PolyConfig::default(), 16.4).unwrap();
//! // 10.5 deg/s on x at 16.4 LSB per deg/s is 172.2 LSB; both sensors read 172
//! let out = c.process_counts(&[[172, 0, 0]; 2], &[[true; 3]; 2]).unwrap();
//! assert!((out.fused.rate[0] - (172.0 / 16.4 - 0.5)).abs() < 1e-5);
//! assert_eq!(c.frac_bits(), 36); // weights 1/2: C = round(2^36 / 32.8) < 2^31
//! ```
use super::{AllValidMap, ChainError, ChainFuser, ChainOutput, FusionChain};
use crate::calib::SensorCalib;
use crate::frame::Rotation;
use crate::fuse::{DiagonalFuser, Fused};
use crate::ufir::PolyConfig;

/// The largest number of fractional bits tried.
const MAX_FRAC_BITS: u32 = 40;
/// Full scale of an int16 count.
const FULL_SCALE_LSB: f64 = 32768.0;

/// Fused rate in Q-format (i64, `F` fractional bits, deg/s).
type Q = i64;

/// One nonzero term of the all-valid map: flat index `3 i + k` into the counts, coefficient.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Term {
    index: u16,
    coef: i32,
}

/// The all-valid map in fixed point (module docs, layer 1).
#[derive(Clone, Copy, Debug)]
struct CountsMap<const S: usize> {
    /// Per body axis, its nonzero terms first (`len[a]` of them).
    terms: [[[Term; 3]; S]; 3],
    len: [usize; 3],
    /// `D_a`.
    offset: [Q; 3],
    /// The largest |Z_a| either path may put into a window.
    limit: [Q; 3],
}

/// The exact sliding-window sum of the last N values (layer 2).
#[derive(Clone, Copy, Debug)]
struct IntWindow<const CAP: usize> {
    buf: [Q; CAP],
    head: usize,
    len: usize,
    sum: Q,
}

impl<const CAP: usize> IntWindow<CAP> {
    /// Takes `z` in (and the oldest value out once `horizon` values are in); returns the sum
    /// and the number of values in the window.
    #[inline]
    fn push(&mut self, z: Q, horizon: usize) -> (Q, usize) {
        if self.len == horizon {
            self.sum -= self.buf[self.head];
        } else {
            self.len += 1;
        }
        self.sum += z;
        self.buf[self.head] = z;
        self.head = if self.head + 1 == horizon {
            0
        } else {
            self.head + 1
        };
        (self.sum, self.len)
    }
}

/// Bias removal, rotation, MMSE fusion and the N-point moving average from raw gyro counts,
/// in fixed point on all-valid frames (see the module docs), for up to `S` sensors and a
/// horizon of up to `CAP` samples.
#[derive(Clone, Debug)]
pub struct CountsChain<const S: usize, const CAP: usize> {
    general: FusionChain<f32, S, CAP>,
    dps_per_lsb: f32,
    map: CountsMap<S>,
    frac_bits: u32,
    /// `2^F` in f32 (exact).
    to_q: f32,
    /// `fl32(2^-F / n)` for n = 1..=N.
    mean_scale: [f32; CAP],
    variance: [f32; 3],
    horizon: usize,
    windows: [IntWindow<CAP>; 3],
    last: [f32; 3],
}

/// `x 2^-f` for an integer-valued `x` (0 or |x| >= 1) and f <= [`MAX_FRAC_BITS`]: the exponent
/// field lowered by f, which is exactly the f32 product by the power of two (the result stays
/// normal: |x| >= 1 has a biased exponent >= 127 > f), without a soft-float multiplication.
#[inline]
fn times_pow2_neg(x: f32, f: u32) -> f32 {
    if x == 0.0 {
        return x;
    }
    f32::from_bits(x.to_bits() - (f << 23))
}

/// `2^e` in f64, for |e| < 1023.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((1023 + e) as u64) << 52)
}

impl<const S: usize, const CAP: usize> CountsChain<S, CAP> {
    /// A chain with the diagonal fuser for `sensors`, layer 2 `filter` (K must be 1: the
    /// moving average) and a gyro scale of `lsb_per_dps` LSB per deg/s (16.4 for an MPU9150
    /// at +-2000 deg/s).
    pub fn new(
        sensors: &[SensorCalib<f32>],
        filter: PolyConfig,
        lsb_per_dps: f64,
    ) -> Result<Self, ChainError> {
        if filter.order != 1 {
            return Err(ChainError::FixedPointOrder {
                order: filter.order,
            });
        }
        if !(lsb_per_dps > 0.0 && lsb_per_dps.is_finite()) {
            return Err(ChainError::FixedPointRange);
        }
        let general = FusionChain::new(sensors, filter)?;
        let n = sensors.len();
        let mut cal64 = [SensorCalib {
            bias_dps: [0.0f64; 3],
            variance_dps2: [1.0; 3],
            rotation: Rotation::identity(),
        }; S];
        let mut var64 = [[1.0f64; 3]; S];
        for (c, s) in cal64.iter_mut().zip(sensors) {
            let m = s.rotation.matrix().map(|r| r.map(f64::from));
            *c = SensorCalib {
                bias_dps: s.bias_dps.map(f64::from),
                variance_dps2: s.variance_dps2.map(f64::from),
                rotation: Rotation::new(m).map_err(|_| ChainError::FixedPointRange)?,
            };
        }
        for (v, c) in var64.iter_mut().zip(&cal64) {
            *v = c.variance_dps2;
        }
        let fuser = ChainFuser::Diagonal(DiagonalFuser::<f64, S>::new(&var64[..n])?);
        let map64 = AllValidMap::new(&cal64[..n], &fuser)?;
        let horizon = filter.horizon;
        let (map, frac_bits) = quantise(&map64, &cal64[..n], 1.0 / lsb_per_dps, horizon)?;
        let from_q = pow2(-(frac_bits as i32));
        let mean_scale = core::array::from_fn(|j| (from_q / (j + 1) as f64) as f32);
        let window = IntWindow {
            buf: [0; CAP],
            head: 0,
            len: 0,
            sum: 0,
        };
        Ok(Self {
            general,
            dps_per_lsb: (1.0 / lsb_per_dps) as f32,
            map,
            frac_bits,
            to_q: pow2(frac_bits as i32) as f32,
            mean_scale,
            variance: map64.variance.map(|v| v as f32),
            horizon,
            windows: [window; 3],
            last: [0.0; 3],
        })
    }

    /// F, the fractional bits of the fixed-point fused rate.
    pub fn frac_bits(&self) -> u32 {
        self.frac_bits
    }

    /// The number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.general.n_sensors()
    }

    /// The f32 chain of the general path (same calibration and filter configuration).
    pub fn general(&self) -> &FusionChain<f32, S, CAP> {
        &self.general
    }

    /// Runs one frame: `counts[i]` is sensor i's raw gyro (LSB, sensor frame), `valid[i]` its
    /// validity per sensor axis; both have [`Self::n_sensors`] entries. An axis with no valid
    /// sensor holds its previous filtered rate (`filtered` false), as in [`FusionChain`].
    pub fn process_counts(
        &mut self,
        counts: &[[i16; 3]],
        valid: &[[bool; 3]],
    ) -> Result<ChainOutput<f32>, ChainError> {
        let n = self.n_sensors();
        crate::fuse::check_len("counts", n, counts.len())?;
        crate::fuse::check_len("valid", n, valid.len())?;
        if valid.iter().all(|v| v[0] && v[1] && v[2]) {
            let q = counts.as_flattened();
            let mut rate = [0.0f32; 3];
            for a in 0..3 {
                let mut z = -self.map.offset[a];
                for t in &self.map.terms[a].as_flattened()[..self.map.len[a]] {
                    z += t.coef as i64 * q[t.index as usize] as i64;
                }
                rate[a] = times_pow2_neg(z as f32, self.frac_bits);
                self.filter(a, z);
            }
            let fused = Fused {
                rate,
                variance: self.variance,
                used: [n; 3],
            };
            return Ok(self.output(fused, [true; 3]));
        }
        self.process_general(counts, valid)
    }

    /// A frame with a masked sensor: f32 layer 1, converted into the fixed-point window.
    fn process_general(
        &mut self,
        counts: &[[i16; 3]],
        valid: &[[bool; 3]],
    ) -> Result<ChainOutput<f32>, ChainError> {
        let mut rates = [[0.0f32; 3]; S];
        for (r, q) in rates.iter_mut().zip(counts) {
            *r = q.map(|x| x as f32 * self.dps_per_lsb);
        }
        let fused = self.general.fuse(&rates[..counts.len()], valid)?;
        let mut filtered = [false; 3];
        for a in 0..3 {
            if fused.used[a] > 0 {
                let lim = self.map.limit[a];
                let z = (libm::roundf(fused.rate[a] * self.to_q) as Q).clamp(-lim, lim);
                self.filter(a, z);
                filtered[a] = true;
            }
        }
        Ok(self.output(fused, filtered))
    }

    /// Pushes `z` into axis `a`'s window and updates its filtered rate.
    #[inline]
    fn filter(&mut self, a: usize, z: Q) {
        let (sum, len) = self.windows[a].push(z, self.horizon);
        self.last[a] = sum as f32 * self.mean_scale[len - 1];
    }

    fn output(&self, fused: Fused<f32>, filtered: [bool; 3]) -> ChainOutput<f32> {
        ChainOutput {
            rate_dps: self.last,
            fused,
            filtered,
        }
    }

    /// Forgets the filters' history.
    pub fn reset(&mut self) {
        for w in &mut self.windows {
            w.head = 0;
            w.len = 0;
            w.sum = 0;
        }
        self.last = [0.0; 3];
    }
}

/// Quantises the f64 all-valid map with the LSB scale folded in, choosing F (module docs).
fn quantise<const S: usize>(
    map: &AllValidMap<f64, S>,
    cal: &[SensorCalib<f64>],
    dps_per_lsb: f64,
    horizon: usize,
) -> Result<(CountsMap<S>, u32), ChainError> {
    // The largest |z| (deg/s) any convex combination of the sensors' body rates reaches.
    let mut limit_dps = [0.0f64; 3];
    let mut max_coef = 0.0f64;
    for a in 0..3 {
        for (i, c) in cal.iter().enumerate() {
            let m = c.rotation.matrix();
            let reach: f64 = (0..3)
                .map(|k| m[a][k].abs() * (FULL_SCALE_LSB * dps_per_lsb + c.bias_dps[k].abs()))
                .sum();
            limit_dps[a] = limit_dps[a].max(reach);
            for k in 0..3 {
                max_coef = max_coef.max((map.coef[a][i][k] * dps_per_lsb).abs());
            }
        }
    }
    let max_limit = limit_dps.iter().fold(0.0f64, |m, &x| m.max(x));
    let fits = |f: u32| {
        let p = pow2(f as i32);
        max_coef * p < pow2(31) - 1.0 && (max_limit * p + 2.0) * horizon as f64 <= pow2(62)
    };
    let frac_bits = (0..=MAX_FRAC_BITS)
        .rev()
        .find(|&f| fits(f))
        .ok_or(ChainError::FixedPointRange)?;
    let p = pow2(frac_bits as i32);
    let mut out = CountsMap {
        terms: [[[Term::default(); 3]; S]; 3],
        len: [0; 3],
        offset: [0; 3],
        limit: [0; 3],
    };
    for a in 0..3 {
        let terms = out.terms[a].as_flattened_mut();
        for i in 0..cal.len() {
            for k in 0..3 {
                let coef = libm::round(map.coef[a][i][k] * dps_per_lsb * p) as i32;
                if coef != 0 {
                    terms[out.len[a]] = Term {
                        index: (3 * i + k) as u16,
                        coef,
                    };
                    out.len[a] += 1;
                }
            }
        }
        out.offset[a] = libm::round(map.offset[a] * p) as Q;
        out.limit[a] = libm::ceil(limit_dps[a] * p) as Q + 1;
    }
    Ok((out, frac_bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(bias: f32) -> SensorCalib<f32> {
        SensorCalib {
            bias_dps: [bias; 3],
            variance_dps2: [0.01; 3],
            rotation: Rotation::identity(),
        }
    }

    #[test]
    fn only_the_moving_average_and_a_valid_scale() {
        let s = [sensor(0.0)];
        let k2 = PolyConfig {
            order: 2,
            horizon: 10,
            shift: 0,
        };
        assert_eq!(
            CountsChain::<1, 16>::new(&s, k2, 16.4).unwrap_err(),
            ChainError::FixedPointOrder { order: 2 }
        );
        for bad in [0.0, -1.0, f64::NAN] {
            assert_eq!(
                CountsChain::<1, 16>::new(&s, PolyConfig::default(), bad).unwrap_err(),
                ChainError::FixedPointRange
            );
        }
    }

    #[test]
    fn the_exponent_shift_is_the_product_by_the_power_of_two() {
        for f in [0, 1, 20, 36, MAX_FRAC_BITS] {
            let p = pow2(-(f as i32)) as f32;
            for z in [
                0i64,
                1,
                -1,
                3,
                1 << 40,
                -(1 << 62) + 12345,
                i64::MAX,
                987_654_321_987,
            ] {
                let x = z as f32;
                assert_eq!(times_pow2_neg(x, f).to_bits(), (x * p).to_bits(), "{z} {f}");
            }
        }
    }

    #[test]
    fn the_window_is_exact_over_a_long_stream() {
        // one sensor, scale 1 LSB per deg/s: Z = q 2^F exactly, so after 10^5 frames the mean
        // of the last N counts comes out as the f32 rounding of the exact mean
        let mut c = CountsChain::<1, 32>::new(&[sensor(0.0)], PolyConfig::default(), 1.0).unwrap();
        let q = |i: usize| ((i * 7919) % 20011) as i16 - 10005;
        let mut out = None;
        for i in 0..100_000 {
            out = Some(c.process_counts(&[[q(i); 3]], &[[true; 3]]).unwrap());
        }
        let exact: i64 = (100_000 - 30..100_000).map(|i| q(i) as i64).sum();
        let out = out.unwrap();
        assert_eq!(out.rate_dps[0], exact as f32 * (1.0 / 30.0f64) as f32);
        assert_eq!(out.fused.rate[0], q(99_999) as f32);
    }

    #[test]
    fn an_axis_without_a_valid_sensor_holds() {
        let mut c =
            CountsChain::<2, 32>::new(&[sensor(0.0); 2], PolyConfig::default(), 1.0).unwrap();
        let a = c.process_counts(&[[5, 6, 7]; 2], &[[true; 3]; 2]).unwrap();
        let b = c
            .process_counts(
                &[[50, 60, 70]; 2],
                &[[true, false, true], [true, false, true]],
            )
            .unwrap();
        assert_eq!(b.filtered, [true, false, true]);
        assert_eq!(b.rate_dps[1], a.rate_dps[1]);
        assert_eq!(b.rate_dps[0], 27.5);
    }
}
