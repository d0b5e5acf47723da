//! Power-law noise identification per averaging factor: the noise exponent alpha of
//! S_y(f) ~ f^alpha (2 white PM / quantization, 1 flicker PM, 0 white FM = angle random walk,
//! -1 flicker FM = bias instability, -2 random-walk FM = rate random walk; -3 and -4 only with
//! the three differences of the Hadamard statistics).
//!
//! # The statistic at one tau
//!
//! 1. **Lag-1 autocorrelation** (Riley & Greenhall 2004) when the decimated phase series
//!    `z_k = x[k m]` has at least 30 points. A quadratic is removed, then `D = (1 - B^m)^d x` is
//!    formed for d = 1 ..= dmax (dmax = 2 for Allan, 3 for Hadamard statistics) and its lag-1
//!    autocorrelation `r1_d` measured; `delta_d = r1_d / (1 + r1_d)`. Riley and Greenhall difference
//!    until `delta < 0.25` and round: `alpha = 2 - 2 d - round(2 delta)`. The rounding compares
//!    `delta` with the values the discrete power law `(1 - B)^(beta/2) x = w`, `beta = 2 - alpha`,
//!    has at m = 1: `delta = beta'/2` with `beta' = beta - 2 d` (0 for the type that d differences
//!    make white, -1/2 per type bluer, 1/2 for "difference once more").
//!
//!    After decimation those values move, and the fixed rounding then misreads two types
//!    systematically, with hundreds of points left (seeded Kasdin-Walter noise, n = 12800):
//!    - flicker FM at d = 2: `D` is the first difference of m-averaged flicker frequency, whose
//!      r1 goes from -1/3 (m = 1) to -0.2169 (m >= 32): delta = -0.277, just below the rounding
//!      boundary -0.25, so scatter reads it as random-walk FM (R&G's rounding: 76.2 % of the taus right in
//!      tests/noise_id.rs, octaves to 100 points, 10 seeds);
//!    - flicker PM: decimating without averaging aliases its high-frequency part into a white-like
//!      component (~ ln m against ln N), so at d = 0 its r1 falls from 0.78 (m = 1) to 0.2
//!      (m = 128, N = 100) and it is read as white PM from m = 16 on (R&G's rounding: 62.5 %);
//!    - random-walk FM at d = 2 has r1 = 1/4 for large m (delta = 0.2), close to the "difference
//!      again" boundary 0.25 that a Hadamard identification uses.
//!
//!    So mimu compares `delta_d` with the value each candidate has **at this m**,
//!    `delta(alpha, d, m) = r/(1 + r)` with the exact lag-1 autocorrelation of `D` for the discrete
//!    power law decimated by m ([`lag1_expected`]):
//!    `r = sum_l w_l s((l + 1) m) / sum_l w_l s(l m)`, `w_l = (-1)^l C(2d, d + l)`, l = -d ..= d,
//!    where `s` is the generalized autocovariance of the phase: white PM `s(0) = 1`; flicker PM
//!    `s(k) = -V(k)/2`, `V(k) = (2/pi) (2k/(2k-1) + O_(k-1) + O_k - 1)`, `O_k = sum_(j<=k) 1/(2j-1)`
//!    (the structure function of the ARFIMA(0, 1/2, 0) phase, whose increments have
//!    autocovariance `-(4/pi)/(4k^2 - 1)`); white FM `s(k) = -|k|/2`; RW FM `(|k|^3 - |k|)/12`; each
//!    further integration `s_(alpha-2)` solves `s(k+1) - 2 s(k) + s(k-1) = -s_alpha(k)`, s even.
//!    At level d the candidates are the types d differences make stationary,
//!    alpha = 4-2d, 3-2d, 2-2d (at most 2), and "one more difference" at R&G's delta = 1/2; the
//!    nearest in delta wins (the last level's "more" is alpha = 1 - 2d, at least -4). At m = 1 the
//!    boundaries are R&G's (-0.75, -0.25, 0.25). R&G's level d = 0 is not used: there flicker PM
//!    is non-stationary and its r1 depends on N as well as m, while at d = 1 white PM, flicker PM
//!    and white FM are all stationary with closed forms (r1 = -1/2, -0.333 .. -0.47, 0).
//!
//!    | d | alpha | r1 at m = 1 | m = 4 | m = 128 | m -> inf |
//!    |---|-------|-------------|-------|---------|----------|
//!    | 1 | 2     | -0.5        | -0.5  | -0.5    | -0.5     |
//!    | 1 | 1     | -0.3333     | -0.3969 | -0.4491 | -1/2 + ln2/(2 (ln m + c)) |
//!    | 1 | 0     | 0           | 0     | 0       | 0        |
//!    | 2 | -1    | -0.3333     | -0.2363 | -0.2170 | -0.2169 |
//!    | 2 | -2    | 0           | 0.2273 | 0.2500 | 1/4      |
//!    | 3 | -3    | -0.3333     | -0.0596 | -0.0354 | -0.0354 |
//!    | 3 | -4    | 0           | 0.3724 | 0.3939 | 0.3939   |
//!
//! 2. **B1 ratio** (Barnes; Howe 2000) of the standard variance to the Allan variance of the
//!    `M = (np-1)/m` averaged rates, with the ratio R(n) = MVAR / AVAR to separate white from
//!    flicker PM, when 10 <= M and the decimated series is too short for step 1.
//! 3. With fewer averages neither statistic can tell the types apart: the neighbour's type is
//!    carried ([`NoiseIdMethod::Carried`]), white FM when there is none.
//!
//! # Across taus: the neighbour's type unless the data reject it
//!
//! The standard error of r1 is about `1/sqrt(N)` (Bartlett's formula for white noise; smaller for
//! the negatively correlated differences), so with 100 points r1 is known to +-0.1 while at long
//! taus neighbouring types differ by less (white and flicker PM at d = 1 and m = 128: -0.5 and
//! -0.449). The shortest taus have the most points, and a power-law type does not change between
//! neighbouring taus unless another noise takes over. So [`Identifier`] runs along the octaves
//! m = 1, 2, 4, ...: at each the type of the octave below (the neighbour) is **kept when the
//! tau's own data do not reject it**, i.e. when the measured r1, shifted at every level by
//! `-EVIDENCE_SIGMAS` to `+EVIDENCE_SIGMAS` standard errors (`1/sqrt(N_d)`, N_d values at level
//! d), still gives the neighbour's type at some shift ([`NoiseIdMethod::Neighbour`] when that
//! differs from the tau's own estimate); otherwise the tau's own estimate is taken. A tau between
//! octaves has the octave below as its neighbour, so the type at a tau does not depend on which
//! other taus were asked for. B1 is treated alike: the neighbour is kept when `ln B1` moved by
//! up to `EVIDENCE_SIGMAS` standard deviations gives the neighbour's mu class, with
//! `sd(ln B1) = c / sqrt(M)` under the neighbour's type, c measured on seeded noise (1000 series
//! per type, M = 10 .. 29: 0.55-0.63 white PM, 0.59-0.72 flicker PM, 0.97-1.03 white FM,
//! 1.6-2.1 flicker FM, 2.1-3.9 RW FM; the largest is used). B1 does not separate white from
//! flicker PM, and R(n) over so few averages does not overrule a neighbour of that class.
//!
//! Why the boundary and not the neighbour's own expected value: a test "is the measured r1
//! within 2 standard errors of the neighbour's expected r1" rejects a correct neighbour at 5 %
//! of the taus and then takes the tau's own estimate, which with few points is the unreliable
//! one (in a numpy prototype of this rule on the same noise: white FM read as flicker PM at
//! 2.4 % of the taus of an every-third-m grid, 11 of 260 taus misread around a white/RW FM
//! crossover). Asking for the boundary to be 2 standard errors away left 0.0 % and 0 of 260.
//! Shifting r1 by 1 standard error instead of 2 let 2-3 % of the flicker and white PM taus
//! flip; 3 changed nothing on these tests.
//!
//! A real change of type along the curve is still found: once the newer noise dominates, the
//! old type's r1 is several standard errors away at the taus that still have many points. On
//! white FM plus random-walk FM crossing at m = 64 (2^17 samples), every tau up to m = 8 is
//! white FM and every tau from m = 512 on random-walk FM (30 seeds, 1320 taus, none wrong; the
//! fixed rounding got 215 wrong), with flicker FM in between where the mixture's r1 sits
//! (tests/noise_id.rs).
//!
//! The passes over the phase array do not allocate.
use std::collections::BTreeMap;

use crate::dev::{Deviation, deviation_at};

/// Smallest decimated length for the lag-1 autocorrelation method.
pub const ACF_MIN_POINTS: usize = 30;
/// Smallest number of averaged rates for the B1 ratio.
pub const B1_MIN_POINTS: usize = 10;
/// Standard errors by which a tau's statistic must miss the neighbour's type to replace it.
pub const EVIDENCE_SIGMAS: f64 = 2.0;
/// Lowest alpha identified (three differences).
pub const ALPHA_MIN: i32 = -4;

/// How the noise type at a tau was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoiseIdMethod {
    /// Lag-1 autocorrelation (this tau's own estimate).
    Lag1Acf,
    /// B1 ratio, with R(n) (this tau's own estimate).
    B1,
    /// The neighbour's (next shorter octave's) type, which this tau's statistic does not reject
    /// although its own estimate differs.
    Neighbour,
    /// Too few points for any statistic: carried from the next shorter octave (or white FM).
    Carried,
}

/// Identifies alpha at averaging factor `m` for statistics taking up to `dmax` differences
/// (2 Allan, 3 Hadamard), given the type `neighbour` identified at the next shorter octave
/// (None at the first tau): the neighbour's type is kept unless this tau's statistic rejects it
/// by [`EVIDENCE_SIGMAS`] standard errors (module docs). Use [`Identifier`] for a whole curve.
///
/// # Examples
/// ```
/// use mimu_allan::noise_id::{identify, NoiseIdMethod};
/// // white rate noise (alpha = 0): phase is a random walk of a simple LCG's uniform steps
/// let mut s = 1u64;
/// let mut x = vec![0.0];
/// for _ in 0..5000 {
///     s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
///     let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
///     x.push(x.last().unwrap() + u);
/// }
/// assert_eq!(identify(&x, 1, 2, None), (0, NoiseIdMethod::Lag1Acf));
/// // 5001 / 2000 = 3 points: nothing to measure, the neighbour's type is carried
/// assert_eq!(identify(&x, 2000, 2, Some(-1)), (-1, NoiseIdMethod::Carried));
/// ```
pub fn identify(x: &[f64], m: u64, dmax: u32, neighbour: Option<i32>) -> (i32, NoiseIdMethod) {
    let m_us = m.max(1) as usize;
    let dmax = dmax.clamp(1, 3);
    let len = x.len().div_ceil(m_us);
    if len >= ACF_MIN_POINTS {
        let Some(est) = lag1_estimate(x, m_us, len, dmax) else {
            // constant (or exactly polynomial) data: no noise to identify
            return (0, NoiseIdMethod::Lag1Acf);
        };
        let table = Candidates::new(m.max(1), dmax);
        let own = table.decide(&est, 0.0);
        if let Some(p) = neighbour
            && p != own
        {
            let redder = table.decide(&est, EVIDENCE_SIGMAS);
            let bluer = table.decide(&est, -EVIDENCE_SIGMAS);
            if redder <= p && p <= bluer {
                return (p, NoiseIdMethod::Neighbour);
            }
        }
        return (own, NoiseIdMethod::Lag1Acf);
    }
    let blocks = (x.len().saturating_sub(1)) / m_us;
    if blocks >= B1_MIN_POINTS
        && let Some(b) = b1_alpha(x, m)
    {
        if let Some(p) = neighbour
            && p != b.alpha
            && b.consistent_with(p)
        {
            return (p, NoiseIdMethod::Neighbour);
        }
        return (b.alpha, NoiseIdMethod::B1);
    }
    (neighbour.unwrap_or(0), NoiseIdMethod::Carried)
}

/// Noise identification along a curve: one result per averaging factor, each tau judged
/// against the type of the octave below it (module docs), cached, so every deviation kind of
/// an analysis shares the same type at the same tau.
///
/// # Examples
/// ```
/// use mimu_allan::noise_id::Identifier;
/// // white rate noise from a small LCG, 20000 samples
/// let mut s = 3u64;
/// let mut x = vec![0.0];
/// for _ in 0..20000 {
///     s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
///     x.push(x.last().unwrap() + (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
/// }
/// let mut id = Identifier::new(&x, 2);
/// for m in [1, 3, 10, 100, 300, 1000, 3000] {
///     assert_eq!(id.at(m).0, 0, "m = {m}");
/// }
/// ```
pub struct Identifier<'a> {
    x: &'a [f64],
    dmax: u32,
    known: BTreeMap<u64, (i32, NoiseIdMethod)>,
}

impl<'a> Identifier<'a> {
    /// An identifier over phase `x` for statistics taking up to `dmax` differences.
    pub fn new(x: &'a [f64], dmax: u32) -> Self {
        Identifier {
            x,
            dmax,
            known: BTreeMap::new(),
        }
    }

    /// Alpha and method at averaging factor `m` (m = 0 is taken as 1).
    pub fn at(&mut self, m: u64) -> (i32, NoiseIdMethod) {
        let m = m.max(1);
        if let Some(&r) = self.known.get(&m) {
            return r;
        }
        // the octaves up to the largest power of two <= m, each against the one below
        let top = 1u64 << (63 - m.leading_zeros());
        let mut neighbour = None;
        let mut o = 1u64;
        let last = loop {
            let r = match self.known.get(&o) {
                Some(&r) => r,
                None => {
                    let r = identify(self.x, o, self.dmax, neighbour);
                    self.known.insert(o, r);
                    r
                }
            };
            if o == top {
                break r;
            }
            neighbour = Some(r.0);
            o *= 2;
        };
        if m == top {
            return last;
        }
        let neighbour = Some(last.0);
        let r = identify(self.x, m, self.dmax, neighbour);
        self.known.insert(m, r);
        r
    }
}

/// Quadratic least-squares fit of z_k = x[k m], k < len, as coefficients in u = (k - c) / h.
struct Quad {
    c: f64,
    inv_h: f64,
    p: [f64; 3],
}

/// Chunk length of the noise-identification passes (stack buffers, no allocation).
const CHUNK: usize = 512;

impl Quad {
    fn fit(x: &[f64], m: usize, len: usize) -> Quad {
        let c = (len as f64 - 1.0) / 2.0;
        let inv_h = 1.0 / c.max(1.0);
        // four lanes of the sums of u^j (j < 5) and u^j z (j < 3)
        let mut s = [[0.0f64; 4]; 5];
        let mut t = [[0.0f64; 4]; 3];
        let add = |lane: usize, k: usize, s: &mut [[f64; 4]; 5], t: &mut [[f64; 4]; 3]| {
            let u = (k as f64 - c) * inv_h;
            let z = x[k * m];
            let u2 = u * u;
            s[0][lane] += 1.0;
            s[1][lane] += u;
            s[2][lane] += u2;
            s[3][lane] += u2 * u;
            s[4][lane] += u2 * u2;
            t[0][lane] += z;
            t[1][lane] += u * z;
            t[2][lane] += u2 * z;
        };
        let mut k = 0;
        while k + 4 <= len {
            add(0, k, &mut s, &mut t);
            add(1, k + 1, &mut s, &mut t);
            add(2, k + 2, &mut s, &mut t);
            add(3, k + 3, &mut s, &mut t);
            k += 4;
        }
        while k < len {
            add(0, k, &mut s, &mut t);
            k += 1;
        }
        let s: [f64; 5] = std::array::from_fn(|i| (s[i][0] + s[i][1]) + (s[i][2] + s[i][3]));
        let t: [f64; 3] = std::array::from_fn(|i| (t[i][0] + t[i][1]) + (t[i][2] + t[i][3]));
        let a = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
        let p = solve3(a, t).unwrap_or([t[0] / s[0].max(1.0), 0.0, 0.0]);
        Quad { c, inv_h, p }
    }
}

/// Solves a 3x3 system by Gaussian elimination with partial pivoting.
pub(crate) fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-300 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..3 {
            let f = a[r][col] / a[col][col];
            for c in col..3 {
                a[r][c] -= f * a[col][c];
            }
            b[r] -= f * b[col];
        }
    }
    let mut out = [0.0; 3];
    for r in (0..3).rev() {
        let mut v = b[r];
        for c in r + 1..3 {
            v -= a[r][c] * out[c];
        }
        out[r] = v / a[r][r];
    }
    Some(out)
}

/// Decimated series longer than this are identified from [`SEGMENTS`] evenly spread segments.
pub const ACF_MAX_POINTS: usize = 65536;
/// Number of segments (of `ACF_MAX_POINTS / SEGMENTS` points each) pooled for long series.
pub const SEGMENTS: usize = 16;

/// Measured lag-1 autocorrelations of the differenced decimated series.
struct Lag1 {
    /// r1 at level d (index d; 0 unused), d = 1 ..= dmax.
    r1: [f64; 4],
    /// Number of values at level d (pooled over segments for long series).
    points: [f64; 4],
    dmax: u32,
}

/// Lag-1 autocorrelations on the decimated series `x[k m]`, `k < len`, at difference levels
/// 1 ..= dmax; None for constant (or exactly polynomial) data. The lag-1 products and variances
/// of the detrended series and of its differences are pooled over 16 evenly spaced segments of
/// 4096 points (each detrended on its own) when `len` exceeds 65536: the estimate's standard
/// error (~1/sqrt(65536)) stays far below the gaps between candidates while a day-long log is
/// identified in milliseconds.
fn lag1_estimate(x: &[f64], m: usize, len: usize, dmax: u32) -> Option<Lag1> {
    let levels = dmax as usize + 1;
    let mut num = [0.0f64; 4];
    let mut den = [0.0f64; 4];
    let mut points = [0.0f64; 4];
    if len <= ACF_MAX_POINTS {
        let (n, d) = lag1_sums(x, m, len, levels);
        num = n;
        den = d;
        for (l, p) in points.iter_mut().enumerate() {
            *p = len.saturating_sub(l) as f64;
        }
    } else {
        let seg = ACF_MAX_POINTS / SEGMENTS;
        for s in 0..SEGMENTS {
            let k0 = s * (len - seg) / (SEGMENTS - 1);
            let (n, d) = lag1_sums(&x[k0 * m..], m, seg, levels);
            for l in 0..levels {
                num[l] += n[l];
                den[l] += d[l];
                points[l] += (seg - l) as f64;
            }
        }
    }
    let mut r1 = [0.0f64; 4];
    for d in 1..levels {
        if den[d] <= 0.0 || !den[d].is_finite() {
            return None;
        }
        r1[d] = num[d] / den[d];
    }
    Some(Lag1 { r1, points, dmax })
}

/// The candidates at each difference level and their expected `delta = r1 / (1 + r1)` at one m.
struct Candidates {
    /// Per level d (index d - 1): up to three stationary candidates `(alpha, delta)`, bluest
    /// first, then the "one more difference" entry at R&G's delta = 1/2 (`alpha = None`, or the
    /// last level's `1 - 2d`).
    levels: [[(Option<i32>, f64); 4]; 3],
    /// Entries used per level.
    used: [usize; 3],
    dmax: u32,
}

impl Candidates {
    fn new(m: u64, dmax: u32) -> Candidates {
        let mut levels = [[(None, 0.0); 4]; 3];
        let mut used = [0usize; 3];
        for d in 1..=dmax {
            let row = &mut levels[d as usize - 1];
            let mut k = 0;
            for alpha in [4 - 2 * d as i32, 3 - 2 * d as i32, 2 - 2 * d as i32] {
                if alpha <= 2 {
                    let r = lag1_expected(alpha, d, m);
                    row[k] = (Some(alpha), r / (1.0 + r));
                    k += 1;
                }
            }
            let more = if d < dmax {
                None
            } else {
                Some((1 - 2 * d as i32).max(ALPHA_MIN))
            };
            row[k] = (more, 0.5);
            used[d as usize - 1] = k + 1;
        }
        Candidates { levels, used, dmax }
    }

    /// The identified alpha with every measured r1 shifted by `shift` standard errors
    /// (positive: redder).
    fn decide(&self, est: &Lag1, shift: f64) -> i32 {
        let top = self.dmax.min(est.dmax);
        debug_assert!(top >= 1);
        for d in 1..=top {
            let r = est.r1[d as usize] + shift / est.points[d as usize].max(1.0).sqrt();
            let delta = if r > -1.0 {
                r / (1.0 + r)
            } else {
                f64::NEG_INFINITY
            };
            let row = &self.levels[d as usize - 1][..self.used[d as usize - 1]];
            let best = row
                .iter()
                .min_by(|a, b| (delta - a.1).abs().total_cmp(&(delta - b.1).abs()))
                .map_or((None, 0.0), |c| *c);
            match best.0 {
                Some(alpha) => return alpha,
                None if d < top => continue,
                None => return (1 - 2 * d as i32).max(ALPHA_MIN),
            }
        }
        ALPHA_MIN
    }
}

/// Beyond this m the expected r1 of alpha <= -1 is taken at this m (converged to 1e-6).
const EXPECTED_M_CAP: u64 = 1024;

/// The lag-1 autocorrelation that power-law noise of exponent `alpha` (2 ..= -4) has after the
/// phase is decimated by `m` and differenced `d` times (1 ..= 3), i.e. of `D_k = (1 - B^m)^d x`
/// at lag m, for the discrete power law `(1 - B)^((2 - alpha)/2) x = w` (Kasdin & Walter 1992;
/// Riley & Greenhall 2004) with the phase generalized autocovariance `s` of the module docs:
/// `r = sum_l w_l s((l+1) m) / sum_l w_l s(l m)`, `w_l = (-1)^l C(2d, d+l)`. NaN where d
/// differences do not make the noise stationary (`alpha <= 1 - 2d`).
///
/// # Examples
/// ```
/// use mimu_allan::noise_id::lag1_expected;
/// // m = 1: Riley & Greenhall's delta = r1 / (1 + r1) = -1/2 for flicker FM at d = 2
/// assert!((lag1_expected(-1, 2, 1) + 1.0 / 3.0).abs() < 1e-12);
/// // decimated flicker FM: the first difference of m-averaged flicker frequency
/// assert!((lag1_expected(-1, 2, 4096) + 0.216917).abs() < 1e-5);
/// // random-walk FM at d = 2: 1/4 for large m (second differences of a twice-integrated walk)
/// assert!((lag1_expected(-2, 2, 100_000) - 0.25).abs() < 1e-6);
/// ```
pub fn lag1_expected(alpha: i32, d: u32, m: u64) -> f64 {
    let d = d.clamp(1, 3);
    if alpha <= 1 - 2 * d as i32 || !(ALPHA_MIN..=2).contains(&alpha) {
        return f64::NAN;
    }
    let m = if alpha <= -1 {
        m.clamp(1, EXPECTED_M_CAP)
    } else {
        m.max(1)
    };
    let s = gacv_at_multiples(alpha, m, d as usize + 1);
    let w = |l: i32| -> f64 {
        let sign = if l % 2 == 0 { 1.0 } else { -1.0 };
        sign * binomial(2 * d as i32, d as i32 + l)
    };
    let (mut num, mut den) = (0.0, 0.0);
    for l in -(d as i32)..=d as i32 {
        num += w(l) * s[(l + 1).unsigned_abs() as usize];
        den += w(l) * s[l.unsigned_abs() as usize];
    }
    num / den
}

fn binomial(n: i32, k: i32) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// `s(j m)` for j = 0 ..= jmax (jmax <= 4) of the phase generalized autocovariance of alpha.
fn gacv_at_multiples(alpha: i32, m: u64, jmax: usize) -> [f64; 5] {
    let mut out = [0.0; 5];
    // closed forms, and the number of double summations from one for the others
    let (base, sums) = match alpha {
        -1 => (1, 1),
        -3 => (1, 2),
        -4 => (-2, 1),
        a => (a, 0),
    };
    if sums == 0 {
        for (j, o) in out.iter_mut().enumerate().take(jmax + 1) {
            *o = gacv_closed(base, j as u64 * m);
        }
        return out;
    }
    // s_(a-2)(k+1) = 2 s_(a-2)(k) - s_(a-2)(k-1) - s_a(k), s(0) = s(1) = 0 (even solution:
    // s(1) - 2 s(0) + s(-1) = -s_a(0) = 0 for the bases used here)
    let kmax = jmax as u64 * m;
    let mut prev = [0.0f64; 2]; // s_level(k-1)
    let mut cur = [0.0f64; 2]; // s_level(k)
    for k in 0..=kmax {
        if k % m == 0 {
            out[(k / m) as usize] = cur[sums - 1];
        }
        if k == kmax {
            break;
        }
        let mut below = gacv_closed(base, k);
        for l in 0..sums {
            let next = if k == 0 {
                cur[l] - below / 2.0
            } else {
                2.0 * cur[l] - prev[l] - below
            };
            below = cur[l];
            prev[l] = cur[l];
            cur[l] = next;
        }
    }
    out
}

/// Closed-form phase generalized autocovariance at lag k >= 0 for alpha = 2, 1, 0, -2.
fn gacv_closed(alpha: i32, k: u64) -> f64 {
    let kf = k as f64;
    match alpha {
        2 => f64::from(u8::from(k == 0)),
        1 => -flicker_structure(k) / 2.0,
        0 => -kf / 2.0,
        _ => (kf * kf * kf - kf) / 12.0,
    }
}

/// `V(k) = E (x_k - x_0)^2` of the ARFIMA(0, 1/2, 0) phase with unit innovations:
/// `(2/pi) (2k/(2k-1) + O_(k-1) + O_k - 1)`, `O_k = sum_(j=1..k) 1/(2j-1)`.
fn flicker_structure(k: u64) -> f64 {
    if k == 0 {
        return 0.0;
    }
    let kf = k as f64;
    2.0 / std::f64::consts::PI
        * (2.0 * kf / (2.0 * kf - 1.0) + odd_harmonic(k - 1) + odd_harmonic(k) - 1.0)
}

/// `O_k = sum_(j=1..k) 1/(2j-1) = H_(2k) - H_k / 2`, summed for small k, else from the
/// asymptotic series of the harmonic numbers (error < 1e-15).
fn odd_harmonic(k: u64) -> f64 {
    if k <= 64 {
        return (1..=k).map(|j| 1.0 / (2 * j - 1) as f64).sum();
    }
    let h = |n: f64| {
        let i2 = 1.0 / (n * n);
        n.ln() + 0.577_215_664_901_532_9 + 0.5 / n
            - i2 * (1.0 / 12.0 - i2 * (1.0 / 120.0 - i2 / 252.0))
    };
    let kf = k as f64;
    h(2.0 * kf) - h(kf) / 2.0
}

/// Lag-1 products and variances (numerator, denominator of r1 per difference level) of the
/// quadratic-detrended `x[k m]`, `k < len`, and of its first differences, in one chunked pass
/// from raw sums (the detrended series has mean ~0, so no cancellation):
/// `num = sum z_k z_{k+1} - mu (2 S - z_0 - z_last) + (n-1) mu^2`, `den = sum z^2 - n mu^2`.
fn lag1_sums(x: &[f64], m: usize, len: usize, levels: usize) -> ([f64; 4], [f64; 4]) {
    let q = Quad::fit(x, m, len);
    let mut s1 = [0.0f64; 4];
    let mut s2 = [0.0f64; 4];
    let mut s12 = [0.0f64; 4];
    let mut first = [0.0f64; 4];
    let mut last = [0.0f64; 4];
    let mut count = [0usize; 4];
    // buf[0..3] carries the previous chunk's last three values of the level below
    let mut cur = [0.0f64; CHUNK + 3];
    let mut next = [0.0f64; CHUNK + 3];
    let mut carry = [[0.0f64; 3]; 4];
    let mut k0 = 0;
    while k0 < len {
        let l = (len - k0).min(CHUNK);
        // level 0: residuals
        cur[..3].copy_from_slice(&carry[0]);
        for j in 0..l {
            let k = k0 + j;
            let u = (k as f64 - q.c) * q.inv_h;
            cur[3 + j] = x[k * m] - (q.p[0] + u * (q.p[1] + u * q.p[2]));
        }
        carry[0].copy_from_slice(&cur[l..l + 3]);
        for d in 0..levels {
            // cur[3..3+l] holds level d for global indices k0..k0+l; level d exists for k >= d
            let start = d.saturating_sub(k0).min(l);
            if start < l {
                let vals = &cur[3 + start..3 + l];
                let (mut a1, mut a2, mut a12) = ([0.0f64; 4], [0.0f64; 4], [0.0f64; 4]);
                let mut i = 0;
                while i + 4 <= vals.len() {
                    for lane in 0..4 {
                        let v = vals[i + lane];
                        a1[lane] += v;
                        a2[lane] += v * v;
                    }
                    i += 4;
                }
                while i < vals.len() {
                    a1[0] += vals[i];
                    a2[0] += vals[i] * vals[i];
                    i += 1;
                }
                let mut i = 0;
                while i + 5 <= vals.len() {
                    for lane in 0..4 {
                        a12[lane] += vals[i + lane] * vals[i + lane + 1];
                    }
                    i += 4;
                }
                while i + 1 < vals.len() {
                    a12[0] += vals[i] * vals[i + 1];
                    i += 1;
                }
                if count[d] == 0 {
                    first[d] = vals[0];
                } else {
                    a12[1] += last[d] * vals[0];
                }
                s1[d] += a1.iter().sum::<f64>();
                s2[d] += a2.iter().sum::<f64>();
                s12[d] += a12.iter().sum::<f64>();
                last[d] = vals[vals.len() - 1];
                count[d] += vals.len();
            }
            if d + 1 < levels {
                // level d+1 = first difference of level d
                next[..3].copy_from_slice(&carry[d + 1]);
                for j in 0..l {
                    next[3 + j] = cur[3 + j] - cur[2 + j];
                }
                carry[d + 1].copy_from_slice(&next[l..l + 3]);
                std::mem::swap(&mut cur, &mut next);
            }
        }
        k0 += l;
    }
    let mut num = [0.0f64; 4];
    let mut den = [0.0f64; 4];
    for d in 0..levels {
        let n = count[d] as f64;
        if count[d] < 2 {
            continue;
        }
        let mu = s1[d] / n;
        num[d] = s12[d] - mu * (2.0 * s1[d] - first[d] - last[d]) + (n - 1.0) * mu * mu;
        den[d] = s2[d] - n * mu * mu;
    }
    (num, den)
}

/// A B1-ratio identification: the type, and what is needed to test a neighbour's type.
struct B1Id {
    alpha: i32,
    b1: f64,
    averages: f64,
}

/// The Allan-variance tau exponent mu of a type (white and flicker PM share -2).
fn mu_of(alpha: i32) -> i32 {
    match alpha {
        a if a >= 1 => -2,
        0 => -1,
        -1 => 0,
        _ => 1,
    }
}

impl B1Id {
    /// Whether `alpha` is consistent with this B1: its mu class is what B1 gives when `ln B1`
    /// is moved by up to [`EVIDENCE_SIGMAS`] standard deviations `c / sqrt(M)` of `ln B1` under
    /// that type (the same mu class included: B1 does not separate white from flicker PM, and
    /// R(n) over so few averages does not overrule a neighbour).
    fn consistent_with(&self, alpha: i32) -> bool {
        // sd(ln B1) * sqrt(M), the largest measured over M = 10 .. 29 (module docs)
        let c = match alpha {
            a if a >= 2 => 0.65,
            1 => 0.75,
            0 => 1.05,
            -1 => 2.1,
            _ => 4.0,
        };
        let spread = (EVIDENCE_SIGMAS * c / self.averages.sqrt()).exp();
        let bluer = b1_mu(self.b1 / spread, self.averages);
        let redder = b1_mu(self.b1 * spread, self.averages);
        (bluer..=redder).contains(&mu_of(alpha))
    }
}

/// The Allan-variance tau exponent mu that a B1 ratio over `nn` averages gives: the nearest
/// of Howe's expected values, geometric midpoints as boundaries.
fn b1_mu(b1: f64, nn: f64) -> i32 {
    // mu candidates from white PM (mu = -2) to random walk FM (mu = 1)
    let mus = [-2i32, -1, 0, 1];
    for w in mus.windows(2) {
        let lo = b1_theory(nn, w[0]);
        let hi = b1_theory(nn, w[1]);
        if b1 < (lo * hi).sqrt() {
            return w[0];
        }
    }
    1
}

/// B1 ratio identification (with R(n) for mu = -2); None when the Allan variance is 0.
fn b1_alpha(x: &[f64], m: u64) -> Option<B1Id> {
    let m_us = m as usize;
    let blocks = (x.len() - 1) / m_us;
    let tau0 = 1.0;
    // averaged rates ybar_k = (x[(k+1)m] - x[km]) / m
    let yb = |k: usize| (x[(k + 1) * m_us] - x[k * m_us]) / m as f64;
    let mean = (x[blocks * m_us] - x[0]) / (m as f64 * blocks as f64);
    let var: f64 = (0..blocks).map(|k| (yb(k) - mean).powi(2)).sum::<f64>() / (blocks as f64 - 1.0);
    let (adev, _) = deviation_at(x, tau0, Deviation::Adev, m);
    let avar = adev * adev;
    if avar <= 0.0 || !avar.is_finite() {
        return None;
    }
    let b1 = var / avar;
    let nn = blocks as f64;
    let mu = b1_mu(b1, nn);
    let alpha = match mu {
        -2 => {
            // white PM (alpha 2) or flicker PM (alpha 1): R(n) = MVAR / AVAR
            let (md, n) = deviation_at(x, tau0, Deviation::Mdev, m);
            let (od, _) = deviation_at(x, tau0, Deviation::Oadev, m);
            if n == 0 || od <= 0.0 {
                2
            } else {
                let rn = (md / od).powi(2);
                let af = m as f64;
                let white = 1.0 / af;
                let avar_f = (1.038 + 3.0 * (2.0 * std::f64::consts::PI * 0.5 * af).ln())
                    / (4.0 * std::f64::consts::PI.powi(2));
                let mvar_f = 3.0 * (256.0f64 / 27.0).ln() / (8.0 * std::f64::consts::PI.powi(2));
                let flicker = mvar_f / avar_f;
                if rn < (white * flicker).sqrt() { 2 } else { 1 }
            }
        }
        -1 => 0,
        0 => -1,
        _ => -2,
    };
    Some(B1Id {
        alpha,
        b1,
        averages: nn,
    })
}

/// Expected B1 ratio for N averages and Allan-variance tau exponent mu (Howe 2000, Table 3).
fn b1_theory(n: f64, mu: i32) -> f64 {
    match mu {
        2 => n * (n + 1.0) / 6.0,
        1 => n / 2.0,
        0 => n * n.ln() / (2.0 * (n - 1.0) * 2f64.ln()),
        -1 => 1.0,
        -2 => (n * n - 1.0) / (1.5 * n * (n - 1.0)),
        _ => {
            let mu = mu as f64;
            n * (1.0 - n.powf(mu)) / (2.0 * (n - 1.0) * (1.0 - 2f64.powf(mu)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (alpha, d, m, r1) from an independent computation: the ARFIMA autocovariance of the
    /// fractional part convolved with the discrete B-spline of the m-sums (numpy, float64).
    const GOLDEN: [(i32, u32, u64, f64); 65] = [
        (2, 1, 1, -0.500000000000),
        (2, 1, 3, -0.500000000000),
        (2, 1, 16, -0.500000000000),
        (2, 1, 128, -0.500000000000),
        (2, 1, 2000, -0.500000000000),
        (1, 1, 1, -0.333333333333),
        (1, 1, 3, -0.387539996236),
        (1, 1, 16, -0.426838369323),
        (1, 1, 128, -0.449149664948),
        (1, 1, 2000, -0.463764257708),
        (0, 1, 1, 0.000000000000),
        (0, 1, 3, 0.000000000000),
        (0, 1, 16, 0.000000000000),
        (0, 1, 128, 0.000000000000),
        (0, 1, 2000, 0.000000000000),
        (1, 2, 1, -0.600000000000),
        (1, 2, 3, -0.622909725683),
        (1, 2, 16, -0.638936092416),
        (1, 2, 128, -0.647688308303),
        (1, 2, 2000, -0.653277778045),
        (0, 2, 1, -0.500000000000),
        (0, 2, 3, -0.500000000000),
        (0, 2, 16, -0.500000000000),
        (0, 2, 128, -0.500000000000),
        (0, 2, 2000, -0.500000000000),
        (-1, 2, 1, -0.333333333333),
        (-1, 2, 3, -0.246935824421),
        (-1, 2, 16, -0.218838295896),
        (-1, 2, 128, -0.216962774373),
        (-1, 2, 2000, -0.216917457042),
        (-2, 2, 1, 0.000000000000),
        (-2, 2, 3, 0.210526315789),
        (-2, 2, 16, 0.248538011696),
        (-2, 2, 128, 0.249977112515),
        (-2, 2, 2000, 0.249999906250),
        (2, 3, 1, -0.750000000000),
        (2, 3, 3, -0.750000000000),
        (2, 3, 16, -0.750000000000),
        (2, 3, 128, -0.750000000000),
        (2, 3, 2000, -0.750000000000),
        (1, 3, 1, -0.714285714286),
        (1, 3, 3, -0.726745478197),
        (1, 3, 16, -0.735393588852),
        (1, 3, 128, -0.740056375701),
        (1, 3, 2000, -0.743008665958),
        (-1, 3, 1, -0.600000000000),
        (-1, 3, 3, -0.553186056829),
        (-1, 3, 16, -0.535981153701),
        (-1, 3, 128, -0.534783590392),
        (-1, 3, 2000, -0.534754361643),
        (-2, 3, 1, -0.500000000000),
        (-2, 3, 3, -0.366666666667),
        (-2, 3, 16, -0.334630350195),
        (-2, 3, 128, -0.333353677144),
        (-2, 3, 2000, -0.333333416667),
        (-3, 3, 1, -0.333333333333),
        (-3, 3, 3, -0.078619346719),
        (-3, 3, 16, -0.036859688785),
        (-3, 3, 128, -0.035409514830),
        (-3, 3, 2000, -0.035386697506),
        (-4, 3, 1, 0.000000000000),
        (-4, 3, 3, 0.354609929078),
        (-4, 3, 16, 0.392644493063),
        (-4, 3, 128, 0.393919216151),
        (-4, 3, 2000, 0.393939311295),
    ];

    #[test]
    fn expected_lag1_matches_an_independent_computation() {
        for &(alpha, d, m, want) in &GOLDEN {
            let got = lag1_expected(alpha, d, m);
            // alpha <= -1 beyond m = 1024 is the m = 1024 value
            let tol = if alpha <= -1 && m > EXPECTED_M_CAP {
                1e-5
            } else {
                1e-9
            };
            assert!(
                (got - want).abs() < tol,
                "alpha {alpha} d {d} m {m}: {got} vs {want}"
            );
        }
        assert!(lag1_expected(-1, 1, 4).is_nan());
        assert!(lag1_expected(-3, 2, 4).is_nan());
    }

    fn est(r1: [f64; 4], dmax: u32) -> Lag1 {
        Lag1 {
            r1,
            points: [1e12; 4],
            dmax,
        }
    }

    /// r1 giving delta = r1 / (1 + r1).
    fn r(delta: f64) -> f64 {
        delta / (1.0 - delta)
    }

    #[test]
    fn at_m_1_the_boundaries_are_riley_and_greenhalls() {
        let c = Candidates::new(1, 3);
        // level 1: alpha = 2 - 2 - round(2 delta)
        for (delta, alpha) in [(-0.9, 2), (-0.7, 1), (-0.3, 1), (-0.2, 0), (0.2, 0)] {
            assert_eq!(
                c.decide(&est([0.0, r(delta), 0.0, 0.0], 3), 0.0),
                alpha,
                "{delta}"
            );
        }
        // level 2 after delta_1 >= 0.25
        for (delta, alpha) in [(-0.8, 0), (-0.7, -1), (-0.3, -1), (-0.2, -2), (0.2, -2)] {
            let e = est([0.0, 0.9, r(delta), 0.0], 3);
            assert_eq!(c.decide(&e, 0.0), alpha, "{delta}");
        }
        // level 3
        for (delta, alpha) in [(-0.8, -2), (-0.7, -3), (-0.2, -4), (0.4, -4)] {
            let e = est([0.0, 0.9, 0.9, r(delta)], 3);
            assert_eq!(c.decide(&e, 0.0), alpha, "{delta}");
        }
        // two differences only: "more" at level 2 is alpha = -3
        let c2 = Candidates::new(1, 2);
        assert_eq!(c2.decide(&est([0.0, 0.9, r(0.3), 0.0], 2), 0.0), -3);
    }

    #[test]
    fn decimated_flicker_fm_is_not_read_as_random_walk() {
        // r1 = -0.2169 at d = 2 for m >= 32: R&G's delta = -0.277 is within scatter of -0.25
        let c = Candidates::new(128, 2);
        for r1 in [-0.30, -0.2169, -0.15, -0.05] {
            assert_eq!(c.decide(&est([0.0, 0.7, r1, 0.0], 2), 0.0), -1, "{r1}");
        }
        // and random-walk FM, r1 = 1/4, is not "difference once more"
        let c3 = Candidates::new(128, 3);
        assert_eq!(c3.decide(&est([0.0, 0.95, 0.25, -0.33], 3), 0.0), -2);
        assert_eq!(c3.decide(&est([0.0, 0.95, 0.36, -0.33], 3), 0.0), -2);
    }

    #[test]
    fn the_neighbour_is_kept_only_within_the_evidence() {
        // level-1 r1 of -0.47 at m = 128: white PM (-0.5) or flicker PM (-0.449)
        let c = Candidates::new(128, 2);
        let at = |points: f64| Lag1 {
            r1: [0.0, -0.47, -0.64, 0.0],
            points: [points, points - 1.0, points - 2.0, 0.0],
            dmax: 2,
        };
        let e = at(100.0);
        let (redder, bluer) = (
            c.decide(&e, EVIDENCE_SIGMAS),
            c.decide(&e, -EVIDENCE_SIGMAS),
        );
        assert_eq!((redder, bluer), (0, 2));
        // the white FM / flicker PM boundary (r1 = -0.29) is 1.8 standard errors away with 100
        // points, 3.6 with 400: white FM is then rejected
        let e = at(400.0);
        let (redder, bluer) = (
            c.decide(&e, EVIDENCE_SIGMAS),
            c.decide(&e, -EVIDENCE_SIGMAS),
        );
        assert_eq!((redder, bluer), (1, 2));
    }
}
