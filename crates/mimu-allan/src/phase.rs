//! Phase (angle) series, the common input of every deviation.
use crate::AllanError;

/// Whether samples are rates (frequency, e.g. deg/s) or phases (angle, e.g. deg).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DataKind {
    /// Rate (fractional frequency, angular rate): integrated to phase.
    Rate,
    /// Phase (time error, angle): used as is.
    Phase,
}

/// A phase series `x[0..np]` sampled at `rate_hz`.
///
/// Built from rate samples `y[0..N]` in place, in the vector that held them (one extra element):
/// `x[0] = 0, x[k+1] = x[k] + (y[k] - r0) tau0` (DESIGN.md "Allan variance"), with `r0` the mean of
/// the first 4096 samples. Removing a constant rate changes no deviation (differences of a linear
/// phase ramp vanish, also after TOTDEV's odd reflection) and keeps the cumulative sum small (a
/// gyro's bias would otherwise dominate it), so a day-long log loses no precision.
#[derive(Debug, Clone)]
pub struct Phase {
    x: Vec<f64>,
    rate_hz: f64,
}

impl Phase {
    /// Integrates rate samples into phase, reusing `rate`'s allocation.
    ///
    /// # Examples
    /// ```
    /// use mimu_allan::Phase;
    /// let p = Phase::from_rate(vec![1.0, 3.0, 2.0], 2.0).unwrap();
    /// // reference rate 2 (the mean of the first 4096 samples) removed, tau0 = 0.5 s
    /// assert_eq!(p.samples(), &[0.0, -0.5, 0.0, 0.0]);
    /// ```
    pub fn from_rate(mut rate: Vec<f64>, rate_hz: f64) -> Result<Phase, AllanError> {
        check_rate(rate_hz)?;
        if rate.is_empty() {
            return Err(AllanError::TooShort {
                points: 0,
                needed: 2,
            });
        }
        let tau0 = 1.0 / rate_hz;
        let head = &rate[..BLOCK.min(rate.len())];
        let reference = head.iter().sum::<f64>() / head.len() as f64;
        rate.reserve_exact(1);
        let total = integrate(&mut rate, reference, tau0)?;
        rate.push(total);
        Ok(Phase { x: rate, rate_hz })
    }

    /// [`Phase::from_rate`] into a buffer of the caller's (`out.len() == rate.len() + 1`): the same
    /// phase values, written to memory the caller allocated (a numpy array, for instance), the
    /// rate samples left as they are.
    ///
    /// # Examples
    /// ```
    /// use mimu_allan::Phase;
    /// let mut x = [9.0; 4];
    /// Phase::rate_into_phase(&[1.0, 3.0, 2.0], 2.0, &mut x).unwrap();
    /// assert_eq!(x, [0.0, -0.5, 0.0, 0.0]);
    /// ```
    pub fn rate_into_phase(rate: &[f64], rate_hz: f64, out: &mut [f64]) -> Result<(), AllanError> {
        check_rate(rate_hz)?;
        if rate.is_empty() {
            return Err(AllanError::TooShort {
                points: 0,
                needed: 2,
            });
        }
        assert_eq!(
            out.len(),
            rate.len() + 1,
            "out must hold rate.len() + 1 points"
        );
        let head = &rate[..BLOCK.min(rate.len())];
        let reference = head.iter().sum::<f64>() / head.len() as f64;
        let (x, last) = out.split_at_mut(rate.len());
        x.copy_from_slice(rate);
        last[0] = integrate(x, reference, 1.0 / rate_hz)?;
        Ok(())
    }

    /// Wraps phase samples.
    pub fn from_phase(phase: Vec<f64>, rate_hz: f64) -> Result<Phase, AllanError> {
        check_rate(rate_hz)?;
        check_finite(&phase)?;
        Ok(Phase { x: phase, rate_hz })
    }

    /// Builds a phase series from either kind of samples.
    pub fn new(samples: Vec<f64>, kind: DataKind, rate_hz: f64) -> Result<Phase, AllanError> {
        match kind {
            DataKind::Rate => Phase::from_rate(samples, rate_hz),
            DataKind::Phase => Phase::from_phase(samples, rate_hz),
        }
    }

    /// The phase samples.
    pub fn samples(&self) -> &[f64] {
        &self.x
    }

    /// Sample rate in Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Sample interval tau0 in seconds.
    pub fn tau0_s(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Number of phase points (rate samples + 1 for rate input).
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Samples per block of the integration (32 KiB: a block stays in L1/L2 between its two passes).
const BLOCK: usize = 4096;
/// Independent chains per block.
const CHAINS: usize = 4;

/// Replaces `v[k]` by `sum_{j<k} (v[j] - reference) tau0` and returns the sum over all of `v`,
/// or the first sample that is NaN or infinite.
///
/// One pass over memory: each block is read once from memory for its [`CHAINS`] segment sums
/// (eight accumulators each, with a branch-free finiteness test, so it vectorizes) and then
/// integrated from the cache as [`CHAINS`] independent chains, whose start values come from the
/// segment sums, so that the additions do not wait on each other.
fn integrate(v: &mut [f64], reference: f64, tau0: f64) -> Result<f64, AllanError> {
    let step = |acc: &mut f64, s: &mut f64| {
        let y = *s;
        *s = *acc;
        *acc += (y - reference) * tau0;
    };
    let mut total = 0.0;
    for (b, block) in v.chunks_mut(BLOCK).enumerate() {
        let mut bad = 0u64;
        let seg = block.len().div_ceil(CHAINS);
        let mut starts = [0.0f64; CHAINS];
        for (q, part) in block.chunks(seg).enumerate() {
            starts[q] = total;
            let mut acc = [0.0f64; 8];
            let (c8, rest) = part.as_chunks::<8>();
            for c in c8 {
                for k in 0..8 {
                    acc[k] += c[k];
                    bad |= non_finite(c[k]);
                }
            }
            for (k, &y) in rest.iter().enumerate() {
                acc[k] += y;
                bad |= non_finite(y);
            }
            let sum =
                ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
            total += (sum - reference * part.len() as f64) * tau0;
        }
        if bad != 0 {
            return Err(first_non_finite(block, b * BLOCK));
        }
        if block.len() == BLOCK {
            let [mut a0, mut a1, mut a2, mut a3] = starts;
            let (q01, q23) = block.split_at_mut(2 * seg);
            let (q0, q1) = q01.split_at_mut(seg);
            let (q2, q3) = q23.split_at_mut(seg);
            for (((s0, s1), s2), s3) in q0
                .iter_mut()
                .zip(q1.iter_mut())
                .zip(q2.iter_mut())
                .zip(q3.iter_mut())
            {
                step(&mut a0, s0);
                step(&mut a1, s1);
                step(&mut a2, s2);
                step(&mut a3, s3);
            }
        } else {
            let mut acc = starts[0];
            for s in block.iter_mut() {
                step(&mut acc, s);
            }
        }
    }
    Ok(total)
}

fn check_rate(rate_hz: f64) -> Result<(), AllanError> {
    if rate_hz.is_finite() && rate_hz > 0.0 {
        Ok(())
    } else {
        Err(AllanError::BadRate { rate_hz })
    }
}

fn check_finite(v: &[f64]) -> Result<(), AllanError> {
    // the branch-free test over a block vectorizes; the first bad sample is looked for only in
    // a block that has one
    for (b, block) in v.chunks(BLOCK).enumerate() {
        if block.iter().fold(0u64, |bad, &s| bad | non_finite(s)) != 0 {
            return Err(first_non_finite(block, b * BLOCK));
        }
    }
    Ok(())
}

/// 1 when `s` is NaN or infinite (an all-ones exponent), else 0: branch-free, so that a pass
/// over a block vectorizes.
#[inline(always)]
fn non_finite(s: f64) -> u64 {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    (s.to_bits() & EXP == EXP) as u64
}

/// The error for the first NaN or infinite sample of `block`, which starts at sample `offset`
/// (a block known to have one).
fn first_non_finite(block: &[f64], offset: usize) -> AllanError {
    let i = block.iter().position(|y| !y.is_finite()).unwrap_or(0);
    AllanError::NotFinite {
        index: offset + i,
        value: block[i],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocked_integration_equals_one_serial_sum() {
        // 9 full 4-block groups' worth and a partial block, so every path runs
        let n = 9 * BLOCK + 1234;
        let y: Vec<f64> = (0..n)
            .map(|i| 0.3 + ((i * 7919) % 1013) as f64 * 1e-3)
            .collect();
        // the reference rate, as from_rate takes it (the mean of the first block): a different
        // reference would only add a linear ramp, but that ramp would count here
        let mean = y[..BLOCK].iter().sum::<f64>() / BLOCK as f64;
        let p = Phase::from_rate(y.clone(), 50.0).unwrap();
        let x = p.samples();
        assert_eq!(x.len(), n + 1);
        let mut acc = 0.0;
        let mut worst: f64 = 0.0;
        for k in 0..=n {
            worst = worst.max((x[k] - acc).abs());
            if k < n {
                acc += (y[k] - mean) / 50.0;
            }
        }
        // blocked and serial sums differ by rounding only (a serial sum's error grows with n)
        let span = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(worst < 1e-12 * span, "worst {worst} of {span}");
    }

    #[test]
    fn rate_into_phase_equals_from_rate() {
        let n = 9 * BLOCK + 1234;
        let y: Vec<f64> = (0..n)
            .map(|i| 0.3 + ((i * 7919) % 1013) as f64 * 1e-3)
            .collect();
        let mut out = vec![0.0; n + 1];
        Phase::rate_into_phase(&y, 50.0, &mut out).unwrap();
        assert_eq!(out, Phase::from_rate(y.clone(), 50.0).unwrap().samples());
        let mut bad = y;
        bad[5000] = f64::NAN;
        assert!(matches!(
            Phase::rate_into_phase(&bad, 50.0, &mut out),
            Err(AllanError::NotFinite { index: 5000, .. })
        ));
    }

    #[test]
    fn non_finite_sample_is_named_in_any_block() {
        for bad_at in [0, 5, BLOCK - 1, BLOCK, 3 * BLOCK + 17] {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut y = vec![1.0; 4 * BLOCK];
                y[bad_at] = bad;
                match Phase::from_rate(y.clone(), 100.0) {
                    Err(AllanError::NotFinite { index, .. }) => assert_eq!(index, bad_at),
                    other => panic!("{bad_at} {bad}: {other:?}"),
                }
                match Phase::from_phase(y, 100.0) {
                    Err(AllanError::NotFinite { index, .. }) => assert_eq!(index, bad_at),
                    other => panic!("phase {bad_at} {bad}: {other:?}"),
                }
            }
        }
    }
}
