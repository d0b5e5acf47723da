//! The deviation kernels: one O(N) pass over the phase array per averaging factor, no allocation.
//!
//! All kernels take phase (angle) samples `x[0..np]` spaced by `tau0` and an averaging factor `m`
//! (tau = m tau0). Definitions follow NIST SP 1065 (Riley 2008), whose equation numbers are given:
//!
//! - ADEV (eq 7), non-overlapping:
//!   `sigma^2 = sum_{i = 0, m, 2m, ..} (x[i+2m] - 2x[i+m] + x[i])^2 / (2 n tau^2)`,
//!   `n = floor((np-1)/m) - 1`.
//! - OADEV (eq 11): the same sum over every i, `n = np - 2m` (the DESIGN.md formula).
//! - MDEV (eq 14):
//!   `sigma^2 = sum_j (sum_{i=j}^{j+m-1} x[i+2m] - 2x[i+m] + x[i])^2 / (2 m^2 tau^2 n)`,
//!   `n = np - 3m + 1`.
//! - TDEV (eq 15): `tau / sqrt(3) * MDEV` (same n).
//! - HDEV (eq 18), non-overlapping third differences:
//!   `sum (x[i+3m] - 3x[i+2m] + 3x[i+m] - x[i])^2 / (6 n tau^2)`, `n = floor((np-1)/m) - 2`.
//! - OHDEV (eq 20): every i, `n = np - 3m`.
//! - TOTDEV (eq 25): the OADEV sum over `i = 1..np-2` of the series reflected at both ends,
//!   `x*[-j] = 2x[0] - x[j]`, `x*[np-1+j] = 2x[np-1] - x[np-1-j]`; `n = np - 2`.
//!
//! `n` is the number of terms in the sum, which is Stable32's "#" column.
use serde::{Deserialize, Serialize};

/// One of the Allan-family deviations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Deviation {
    /// Allan deviation, non-overlapping (SP 1065 eq 7).
    Adev,
    /// Overlapping Allan deviation (SP 1065 eq 11).
    Oadev,
    /// Modified Allan deviation (SP 1065 eq 14).
    Mdev,
    /// Hadamard deviation, non-overlapping (SP 1065 eq 18).
    Hdev,
    /// Overlapping Hadamard deviation (SP 1065 eq 20).
    Ohdev,
    /// Time deviation, tau / sqrt(3) * MDEV (SP 1065 eq 15); its unit is the phase (angle) unit.
    Tdev,
    /// Total deviation (SP 1065 eq 25).
    Totdev,
}

impl Deviation {
    /// Every deviation, in the order of the command's `--dev` list.
    pub const ALL: [Deviation; 7] = [
        Deviation::Oadev,
        Deviation::Adev,
        Deviation::Mdev,
        Deviation::Hdev,
        Deviation::Ohdev,
        Deviation::Tdev,
        Deviation::Totdev,
    ];

    /// The lower-case name used on the command line and in JSON (`"oadev"`).
    pub fn name(self) -> &'static str {
        match self {
            Deviation::Adev => "adev",
            Deviation::Oadev => "oadev",
            Deviation::Mdev => "mdev",
            Deviation::Hdev => "hdev",
            Deviation::Ohdev => "ohdev",
            Deviation::Tdev => "tdev",
            Deviation::Totdev => "totdev",
        }
    }

    /// Parses a name as printed by [`Deviation::name`] (case-insensitive).
    pub fn from_name(name: &str) -> Option<Deviation> {
        Deviation::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(name.trim()))
    }

    /// Stable32's stop ratio: automatic grids stop at m <= np / ratio (Riley, "Evolution of
    /// frequency stability analysis software", Table III).
    pub fn stop_ratio(self) -> u64 {
        match self {
            Deviation::Adev | Deviation::Hdev => 5,
            Deviation::Oadev | Deviation::Mdev | Deviation::Tdev | Deviation::Ohdev => 4,
            Deviation::Totdev => 2,
        }
    }

    /// Number of terms `n` in the sum for `np` phase points at averaging factor `m`
    /// (Stable32's "#" column); 0 when the log is too short.
    pub fn terms(self, np: u64, m: u64) -> u64 {
        if m == 0 || np == 0 {
            return 0;
        }
        let blocks = (np - 1) / m;
        match self {
            Deviation::Adev => blocks.saturating_sub(1),
            Deviation::Oadev => np.saturating_sub(2 * m),
            Deviation::Mdev | Deviation::Tdev => (np + 1).saturating_sub(3 * m),
            Deviation::Hdev => blocks.saturating_sub(2),
            Deviation::Ohdev => np.saturating_sub(3 * m),
            Deviation::Totdev => {
                if m < np - 1 {
                    np.saturating_sub(2)
                } else {
                    0
                }
            }
        }
    }

    /// The smallest number of phase points for which `m` gives at least two terms
    /// (fewer terms are never reported).
    pub fn min_points(self, m: u64) -> u64 {
        match self {
            Deviation::Adev | Deviation::Mdev | Deviation::Tdev => 3 * m + 1,
            Deviation::Oadev => 2 * m + 2,
            Deviation::Hdev => 4 * m + 1,
            Deviation::Ohdev => 3 * m + 2,
            Deviation::Totdev => (m + 2).max(4),
        }
    }

    /// Number of phase differences the statistic takes (2 for Allan, 3 for Hadamard), Greenhall's d.
    pub fn differences(self) -> u32 {
        match self {
            Deviation::Hdev | Deviation::Ohdev => 3,
            _ => 2,
        }
    }
}

/// Computes one deviation at averaging factor `m` from phase `x` sampled every `tau0_s`.
/// Returns `(deviation, n)`; the deviation is 0 (not NaN) for constant data and `n == 0` when
/// the log is too short for `m`.
///
/// # Examples
/// ```
/// use mimu_allan::{deviation_at, Deviation};
/// // phase x = 0, 0, 1, 1, 2, 2, ... (rates alternate 0, 1, 0, 1, ...)
/// let x: Vec<f64> = (0..9).map(|i| (i / 2) as f64).collect();
/// let (dev, n) = deviation_at(&x, 1.0, Deviation::Oadev, 1);
/// assert_eq!(n, 7);
/// // every second difference is +-1: sigma^2 = 7 / (2 * 7 * 1^2)
/// assert!((dev - 0.5_f64.sqrt()).abs() < 1e-12);
/// ```
pub fn deviation_at(x: &[f64], tau0_s: f64, dev: Deviation, m: u64) -> (f64, u64) {
    let np = x.len() as u64;
    let n = dev.terms(np, m);
    if n == 0 {
        return (f64::NAN, 0);
    }
    let m_us = m as usize;
    let tau = m as f64 * tau0_s;
    let var = match dev {
        Deviation::Adev => {
            second_diff_strided(x, m_us, m_us, n as usize) / (2.0 * n as f64 * tau * tau)
        }
        Deviation::Oadev => second_diff_sq_sum(x, m_us, n as usize) / (2.0 * n as f64 * tau * tau),
        Deviation::Mdev => {
            mod_sum(x, m_us, n as usize) / (2.0 * (m * m) as f64 * tau * tau * n as f64)
        }
        Deviation::Tdev => {
            mod_sum(x, m_us, n as usize) / (2.0 * (m * m) as f64 * tau * tau * n as f64) * tau * tau
                / 3.0
        }
        Deviation::Hdev => {
            third_diff_strided(x, m_us, m_us, n as usize) / (6.0 * n as f64 * tau * tau)
        }
        Deviation::Ohdev => {
            third_diff_strided(x, m_us, 1, n as usize) / (6.0 * n as f64 * tau * tau)
        }
        Deviation::Totdev => total_sum(x, m_us) / (2.0 * n as f64 * tau * tau),
    };
    (var.max(0.0).sqrt(), n)
}

/// TOTDEV at any averaging factor `1 <= m <= np - 1`: `(deviation, n = np - 2)`, the range
/// allantools evaluates. [`Deviation::terms`] stops one short (m <= np - 2); at m = np - 1 the
/// series reflected at both ends still supplies every term, so the sum is the same one.
/// `(NaN, 0)` outside that range or for fewer than 3 points.
///
/// # Examples
/// ```
/// use mimu_allan::{deviation_at, dev::totdev_at_any, Deviation};
/// let x: Vec<f64> = (0..50).map(|i| ((i * 7919) % 101) as f64).collect();
/// assert_eq!(totdev_at_any(&x, 1.0, 10), deviation_at(&x, 1.0, Deviation::Totdev, 10));
/// let (dev, n) = totdev_at_any(&x, 1.0, 49);
/// assert!(dev > 0.0 && n == 48);
/// assert_eq!(totdev_at_any(&x, 1.0, 50).1, 0);
/// ```
pub fn totdev_at_any(x: &[f64], tau0_s: f64, m: u64) -> (f64, u64) {
    let np = x.len() as u64;
    if np < 3 || m == 0 || m >= np {
        return (f64::NAN, 0);
    }
    let n = np - 2;
    let tau = m as f64 * tau0_s;
    let var = total_sum(x, m as usize) / (2.0 * n as f64 * tau * tau);
    (var.max(0.0).sqrt(), n)
}

/// [`deviation_at`] for many averaging factors at once, on one thread; OADEV and OHDEV go
/// through the cache-blocked [`overlapping_sums`], which is several times faster on long logs.
///
/// # Examples
/// ```
/// use mimu_allan::{deviation_at, dev::deviations_at, Deviation};
/// let x: Vec<f64> = (0..5000).map(|i| ((i * 7919) % 1013) as f64).collect();
/// let many = deviations_at(&x, 0.01, Deviation::Oadev, &[1, 10, 100, 2000]);
/// for (k, &m) in [1u64, 10, 100, 2000].iter().enumerate() {
///     let one = deviation_at(&x, 0.01, Deviation::Oadev, m);
///     assert_eq!(many[k].1, one.1);
///     assert!((many[k].0 - one.0).abs() <= 1e-12 * one.0);
/// }
/// ```
pub fn deviations_at(x: &[f64], tau0_s: f64, dev: Deviation, ms: &[u64]) -> Vec<(f64, u64)> {
    deviations_at_threads(x, tau0_s, dev, ms, 1)
}

/// [`deviations_at`] on up to `threads` threads (see [`crate::threads`]): the same values to
/// the bit. OADEV and OHDEV through [`overlapping_sums_threads`]; the other deviations tau by
/// tau, the taus spread over the threads.
///
/// # Examples
/// ```
/// use mimu_allan::{dev::{deviations_at, deviations_at_threads}, Deviation};
/// let x: Vec<f64> = (0..300_000u64).map(|i| ((i * 7919) % 1013) as f64).collect();
/// let ms = [1, 7, 100, 5000, 40_000];
/// for d in Deviation::ALL {
///     assert_eq!(deviations_at_threads(&x, 0.01, d, &ms, 2), deviations_at(&x, 0.01, d, &ms));
/// }
/// ```
pub fn deviations_at_threads(
    x: &[f64],
    tau0_s: f64,
    dev: Deviation,
    ms: &[u64],
    threads: usize,
) -> Vec<(f64, u64)> {
    let np = x.len() as u64;
    let order = match dev {
        Deviation::Oadev => 2,
        Deviation::Ohdev => 3,
        _ => {
            let costs: Vec<f64> = ms.iter().map(|&m| dev.terms(np, m) as f64).collect();
            return crate::threads::map_costed(
                &costs,
                threads,
                || (),
                |_, i| deviation_at(x, tau0_s, dev, ms[i]),
            );
        }
    };
    let mus: Vec<usize> = ms
        .iter()
        .map(|&m| if dev.terms(np, m) > 0 { m as usize } else { 0 })
        .collect();
    let sums = overlapping_sums_threads(x, &mus, order, threads);
    ms.iter()
        .zip(sums)
        .map(|(&m, s)| {
            let n = dev.terms(np, m);
            if n == 0 {
                return (f64::NAN, 0);
            }
            let tau = m as f64 * tau0_s;
            let k = if order == 2 { 2.0 } else { 6.0 };
            ((s / (k * n as f64 * tau * tau)).max(0.0).sqrt(), n)
        })
        .collect()
}

/// [`totdev_at_any`] at each of `ms`, the taus spread over up to `threads` threads.
///
/// # Examples
/// ```
/// use mimu_allan::dev::{totdev_at_any, totdevs_at_any};
/// let x: Vec<f64> = (0..3000).map(|i| ((i * 7919) % 101) as f64).collect();
/// let ms = [1, 10, 2999, 3000];
/// let many = totdevs_at_any(&x, 1.0, &ms, 2);
/// for (k, &m) in ms.iter().enumerate() {
///     assert_eq!(many[k].1, totdev_at_any(&x, 1.0, m).1);
/// }
/// ```
pub fn totdevs_at_any(x: &[f64], tau0_s: f64, ms: &[u64], threads: usize) -> Vec<(f64, u64)> {
    let costs = vec![x.len() as f64; ms.len()];
    crate::threads::map_costed(
        &costs,
        threads,
        || (),
        |_, i| totdev_at_any(x, tau0_s, ms[i]),
    )
}

/// Sum of squared overlapping second differences, `sum_{i<n} (x[i+2m] - 2x[i+m] + x[i])^2`,
/// through the same SIMD kernels as [`overlapping_sums`].
pub fn second_diff_sq_sum(x: &[f64], m: usize, n: usize) -> f64 {
    overlapping_sums(&x[..n + 2 * m], &[m], 2)[0]
}

/// Block length (samples) of the cache-blocked multi-tau pass.
const BLOCK: usize = 2048;

/// Overlapping second- (`order == 2`, OADEV) or third-difference (`order == 3`, OHDEV) sums for
/// many averaging factors; entry k is the sum over `i < np - order * ms[k]` (0 when that is empty).
/// One thread; [`overlapping_sums_threads`] spreads the taus over several, with the same result.
///
/// Two schedules, chosen per tau by how far apart its streams lie (`order * m` samples):
/// - below [`sweep_span`], all such taus share one sweep over the phase array in blocks of
///   2048 samples: the `x[i]` stream comes from L1 for all of them, the other streams of short
///   taus from L1, of mid taus from L2 and of long ones from the last-level cache (the sweep's
///   farthest stream fetches each sample from memory once for all taus), and second
///   differences go four taus at a time so that the four also share the loads of `x[i]`;
/// - from there on, `column_walk` per tau, which reads the array from memory once per tau
///   instead of `order` times.
///
/// Measured on a 24 h, 100 Hz log and 100 log-spaced taus (`bench/allan/run.sh`): 0.16 s for
/// the second-difference sums on the machine of 2026-12-13, where one sweep for all taus with
/// one tau at a time took 0.20 s. On this project's machine of 2026-12-17 (memory at about
/// 9 GB/s a core, 32 MiB of L3; best of 5, load about 1.2): sweeping up to a span of 2^17
/// (the former fixed bound) 0.245-0.276 s, up to 2^21 = [`sweep_span`] there 0.17-0.22 s.
///
/// The passes run inside `pulp::Arch::dispatch`, so the kernels are compiled for the widest
/// SIMD the CPU has (AVX-512 where present, else AVX2 + FMA, detected at run time; SSE2 otherwise).
pub fn overlapping_sums(x: &[f64], ms: &[usize], order: usize) -> Vec<f64> {
    overlapping_sums_threads(x, ms, order, 1)
}

/// [`overlapping_sums`] on up to `threads` threads, bit for bit the same sums.
///
/// The work items are the shared sweep, cut into `threads` runs of consecutive taus of about
/// equal estimated cost (the cost of a tau: its number of terms times [`tau_cost_weight`]), and
/// the column walks, one tau each; the threads take them costliest first through
/// [`crate::threads::map_costed`]. Every tau is summed by the same kernel over the same blocks
/// in the same order as on one thread (runs start at multiples of four in the sorted list, so
/// the four-tau kernel pairs the same taus), hence the equality to the bit.
///
/// Why not more, smaller runs: each one reads the whole array from memory once more (its
/// farthest stream fetches it, the others find it in the caches). On this project's 2-core
/// machine (24 h at 100 Hz, 100 taus, `oadev_speed`, best of 5, load 0.7-1.0), two threads:
/// the sweep in 1 run 0.152-0.158 s, 2 runs 0.092-0.102 s, 3 runs 0.107-0.121 s, 4 runs
/// 0.092-0.100 s; one thread 0.17-0.19 s. (Before [`sweep_span`] followed the cache, with 74
/// swept taus and 26 column walks: the sweep in runs of 4/8/16/24 taus 0.18/0.15-0.19/0.14-0.16/
/// 0.15-0.16 s, in 1 run beside the walks 0.135-0.155 s; one thread 0.24-0.28 s.)
///
/// # Examples
/// ```
/// use mimu_allan::dev::{overlapping_sums, overlapping_sums_threads};
/// let x: Vec<f64> = (0..400_000u64).map(|i| ((i * 7919) % 1013) as f64).collect();
/// let ms = [1, 2, 3, 10, 100, 1000, 30_000, 70_000, 99_000];
/// for order in [2, 3] {
///     assert_eq!(overlapping_sums_threads(&x, &ms, order, 2), overlapping_sums(&x, &ms, order));
/// }
/// ```
pub fn overlapping_sums_threads(x: &[f64], ms: &[usize], order: usize, threads: usize) -> Vec<f64> {
    sums_with_span(x, ms, order, threads, sweep_span())
}

/// [`overlapping_sums_threads`] with taus up to `span` swept (the rest walked).
fn sums_with_span(x: &[f64], ms: &[usize], order: usize, threads: usize, span: usize) -> Vec<f64> {
    let np = x.len();
    let n_of = |m: usize| np.saturating_sub(order * m);
    let mut idx: Vec<usize> = (0..ms.len())
        .filter(|&k| ms[k] > 0 && n_of(ms[k]) > 0)
        .collect();
    idx.sort_by_key(|&k| ms[k]);
    let split = idx.partition_point(|&k| order * ms[k] < span);
    let (swept, walked) = idx.split_at(split);
    let cost = |k: usize| n_of(ms[k]) as f64 * tau_cost_weight(order * ms[k]);
    let items: Vec<Item<'_>> = balanced_groups(swept, threads, cost)
        .into_iter()
        .map(Item::Sweep)
        .chain(walked.iter().map(|&k| Item::Walk(k)))
        .collect();
    let costs: Vec<f64> = items
        .iter()
        .map(|item| item.taus().iter().map(|&k| cost(k)).sum())
        .collect();
    let sums = crate::threads::map_costed(&costs, threads, pulp::Arch::new, |arch, i| {
        arch.dispatch(Sums {
            x,
            ms,
            order,
            item: items[i],
        })
    });
    let mut out = vec![0.0; ms.len()];
    for (item, s) in items.iter().zip(sums) {
        for (&k, v) in item.taus().iter().zip(s) {
            out[k] = v;
        }
    }
    out
}

/// `taus` cut into at most `groups` runs of consecutive taus of about equal cost, each run a
/// multiple of 4 long but the last (so that the four-tau kernel pairs the taus as in one run).
fn balanced_groups(taus: &[usize], groups: usize, cost: impl Fn(usize) -> f64) -> Vec<&[usize]> {
    let total: f64 = taus.iter().map(|&k| cost(k)).sum();
    let mut out = Vec::new();
    let (mut start, mut acc) = (0, 0.0);
    for (q, quad) in taus.chunks(4).enumerate() {
        acc += quad.iter().map(|&k| cost(k)).sum::<f64>();
        let end = (q * 4 + quad.len()).min(taus.len());
        if out.len() + 1 < groups && acc >= total * (out.len() + 1) as f64 / groups as f64 {
            out.push(&taus[start..end]);
            start = end;
        }
    }
    if start < taus.len() {
        out.push(&taus[start..]);
    }
    out
}

/// Relative cost of one difference term of a tau whose streams lie `span = order * m` samples
/// apart, to cut the sweep into groups of equal cost and to order the work. Measured on one
/// core of this project's 2-core machine (24 h at 100 Hz, 100 taus): 0.15 ns when the streams
/// come from L1 (span below a block), 0.20 ns from L2, about 0.25 ns from L3, 0.9 ns for a
/// column walk from memory (about 9 GB/s; the machine of the README's 2026-12-13 runs read
/// 27 GB/s, 0.27 ns). The ratios depend on the machine, so they only order the work and cut
/// the sweep: the threads take the items from one shared list, whatever each really costs.
pub fn tau_cost_weight(span: usize) -> f64 {
    if span < BLOCK {
        1.0
    } else if span < COLUMN_MIN_SPAN {
        1.4
    } else if span < sweep_span() {
        1.7
    } else {
        6.0
    }
}

/// One work item of [`overlapping_sums_threads`]: sorted tau indices that share a sweep, or
/// one tau's column walk.
#[derive(Clone, Copy)]
enum Item<'a> {
    Sweep(&'a [usize]),
    Walk(usize),
}

impl Item<'_> {
    fn taus(&self) -> &[usize] {
        match self {
            Item::Sweep(k) => k,
            Item::Walk(k) => core::slice::from_ref(k),
        }
    }
}

/// One work item as a `pulp` operation: `with_simd` is inlined into the target-feature
/// function pulp selects, and the kernels (all `#[inline(always)]`) with it.
struct Sums<'a> {
    x: &'a [f64],
    ms: &'a [usize],
    order: usize,
    item: Item<'a>,
}

impl pulp::WithSimd for Sums<'_> {
    type Output = Vec<f64>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Vec<f64> {
        let n_of = |m: usize| self.x.len().saturating_sub(self.order * m);
        match self.item {
            Item::Walk(k) => {
                let m = self.ms[k];
                vec![column_walk(simd, self.x, m, self.order, n_of(m))]
            }
            Item::Sweep(taus) => {
                let ms: Vec<usize> = taus.iter().map(|&k| self.ms[k]).collect();
                sweep(simd, self.x, &ms, self.order)
            }
        }
    }
}

/// Independent SIMD accumulators per kernel loop (enough to cover the FMA latency).
const ACC: usize = 8;

/// `sum (c + a - 2b)^2` over equal-length slices with explicit SIMD lanes of `S` ([`ACC`]
/// independent accumulators, fused multiply-add where the CPU has it).
#[inline(always)]
fn second_diff_simd<S: pulp::Simd>(simd: S, a: &[f64], b: &[f64], c: &[f64]) -> f64 {
    let (ah, at) = S::as_simd_f64s(a);
    let (bh, bt) = S::as_simd_f64s(b);
    let (ch, ct) = S::as_simd_f64s(c);
    let two = simd.splat_f64s(2.0);
    let zero = simd.splat_f64s(0.0);
    let mut acc = [zero; ACC];
    let (a8, ar) = ah.as_chunks::<ACC>();
    let (b8, br) = bh[..ah.len()].as_chunks::<ACC>();
    let (c8, cr) = ch[..ah.len()].as_chunks::<ACC>();
    for ((va, vb), vc) in a8.iter().zip(b8).zip(c8) {
        for l in 0..ACC {
            let d = simd.negate_mul_add_f64s(two, vb[l], simd.add_f64s(vc[l], va[l]));
            acc[l] = simd.mul_add_f64s(d, d, acc[l]);
        }
    }
    for ((va, vb), vc) in ar.iter().zip(br).zip(cr) {
        let d = simd.negate_mul_add_f64s(two, *vb, simd.add_f64s(*vc, *va));
        acc[0] = simd.mul_add_f64s(d, d, acc[0]);
    }
    let mut h = ACC;
    while h > 1 {
        h /= 2;
        for l in 0..h {
            acc[l] = simd.add_f64s(acc[l], acc[l + h]);
        }
    }
    let mut tail = 0.0;
    for ((x0, x1), x2) in at.iter().zip(bt).zip(ct) {
        let d = (x2 + x0) - 2.0 * x1;
        tail += d * d;
    }
    simd.reduce_sum_f64s(acc[0]) + tail
}

/// `sum ((e - a) - 3 (c - b))^2` over equal-length slices, as [`second_diff_simd`].
#[inline(always)]
fn third_diff_simd<S: pulp::Simd>(simd: S, a: &[f64], b: &[f64], c: &[f64], e: &[f64]) -> f64 {
    let (ah, at) = S::as_simd_f64s(a);
    let (bh, bt) = S::as_simd_f64s(b);
    let (ch, ct) = S::as_simd_f64s(c);
    let (eh, et) = S::as_simd_f64s(e);
    let three = simd.splat_f64s(3.0);
    let zero = simd.splat_f64s(0.0);
    let mut acc = [zero; 4];
    let n4 = ah.len() / 4 * 4;
    let mut i = 0;
    while i < n4 {
        for l in 0..4 {
            let k = i + l;
            let d = simd.negate_mul_add_f64s(
                three,
                simd.sub_f64s(ch[k], bh[k]),
                simd.sub_f64s(eh[k], ah[k]),
            );
            acc[l] = simd.mul_add_f64s(d, d, acc[l]);
        }
        i += 4;
    }
    while i < ah.len() {
        let d = simd.negate_mul_add_f64s(
            three,
            simd.sub_f64s(ch[i], bh[i]),
            simd.sub_f64s(eh[i], ah[i]),
        );
        acc[0] = simd.mul_add_f64s(d, d, acc[0]);
        i += 1;
    }
    let total = simd.add_f64s(simd.add_f64s(acc[0], acc[1]), simd.add_f64s(acc[2], acc[3]));
    let mut tail = 0.0;
    for (((x0, x1), x2), x3) in at.iter().zip(bt).zip(ct).zip(et) {
        let d = (x3 - x0) - 3.0 * (x2 - x1);
        tail += d * d;
    }
    simd.reduce_sum_f64s(total) + tail
}

/// `sum (c_k + a - 2 b_k)^2` for four taus at once over one block: the `a` stream (`x[i]`) is
/// loaded once for all four, so a term costs 2.25 loads instead of 3. All slices have `a`'s length.
#[inline(always)]
fn second_diff_simd4<S: pulp::Simd>(
    simd: S,
    a: &[f64],
    b: [&[f64]; 4],
    c: [&[f64]; 4],
) -> [f64; 4] {
    let (ah, at) = S::as_simd_f64s(a);
    let two = simd.splat_f64s(2.0);
    let zero = simd.splat_f64s(0.0);
    let bh: [&[S::f64s]; 4] = core::array::from_fn(|k| &S::as_simd_f64s(b[k]).0[..ah.len()]);
    let ch: [&[S::f64s]; 4] = core::array::from_fn(|k| &S::as_simd_f64s(c[k]).0[..ah.len()]);
    let mut acc = [[zero; 2]; 4];
    let pairs = ah.len() / 2 * 2;
    let mut i = 0;
    while i < pairs {
        for l in 0..2 {
            let va = ah[i + l];
            for k in 0..4 {
                let d =
                    simd.negate_mul_add_f64s(two, bh[k][i + l], simd.add_f64s(ch[k][i + l], va));
                acc[k][l] = simd.mul_add_f64s(d, d, acc[k][l]);
            }
        }
        i += 2;
    }
    if i < ah.len() {
        for k in 0..4 {
            let d = simd.negate_mul_add_f64s(two, bh[k][i], simd.add_f64s(ch[k][i], ah[i]));
            acc[k][0] = simd.mul_add_f64s(d, d, acc[k][0]);
        }
    }
    let head = a.len() - at.len();
    let mut out = [0.0; 4];
    for k in 0..4 {
        let mut tail = 0.0;
        for (j, x0) in at.iter().enumerate() {
            let d = (c[k][head + j] + x0) - 2.0 * b[k][head + j];
            tail += d * d;
        }
        out[k] = simd.reduce_sum_f64s(simd.add_f64s(acc[k][0], acc[k][1])) + tail;
    }
    out
}

/// The order-2 or order-3 difference sum of one tau over `i in lo..hi`.
#[inline(always)]
fn diff_block<S: pulp::Simd>(
    simd: S,
    x: &[f64],
    m: usize,
    order: usize,
    lo: usize,
    hi: usize,
) -> f64 {
    if order == 2 {
        second_diff_simd(
            simd,
            &x[lo..hi],
            &x[lo + m..hi + m],
            &x[lo + 2 * m..hi + 2 * m],
        )
    } else {
        third_diff_simd(
            simd,
            &x[lo..hi],
            &x[lo + m..hi + m],
            &x[lo + 2 * m..hi + 2 * m],
            &x[lo + 3 * m..hi + 3 * m],
        )
    }
}

/// The least [`sweep_span`]: 2^17 samples, 1 MiB of f64, what an L2 holds (the bound where the
/// last-level cache's size is not known).
const COLUMN_MIN_SPAN: usize = 1 << 17;

/// Taus whose streams lie farther apart than this (`order * m` samples) are summed by
/// `column_walk` instead of the shared sweep: half the last-level cache in samples of f64
/// (Linux: `/sys/devices/system/cpu/cpu0/cache`, the largest level; 2^21 for 32 MiB of L3),
/// at least `COLUMN_MIN_SPAN`, which is also the value where the size cannot be read. Within
/// it, the sweep's streams come from the caches and each sample from memory once; beyond it a
/// column walk's one read of the array per tau is the cheaper. Read once per process.
pub fn sweep_span() -> usize {
    static SPAN: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *SPAN.get_or_init(|| {
        last_level_cache_bytes().map_or(COLUMN_MIN_SPAN, |b| (b / 16).max(COLUMN_MIN_SPAN))
    })
}

/// The size of the highest-level data or unified cache of cpu0, from Linux's sysfs.
fn last_level_cache_bytes() -> Option<usize> {
    let mut best: Option<(u32, usize)> = None;
    for k in 0..16 {
        let dir = format!("/sys/devices/system/cpu/cpu0/cache/index{k}");
        let read = |f: &str| std::fs::read_to_string(format!("{dir}/{f}")).ok();
        let (Some(level), Some(kind), Some(size)) = (read("level"), read("type"), read("size"))
        else {
            continue;
        };
        if kind.trim() == "Instruction" {
            continue;
        }
        let size = size.trim();
        let (digits, unit) = size.split_at(
            size.find(|c: char| !c.is_ascii_digit())
                .unwrap_or(size.len()),
        );
        let factor = match unit {
            "" => 1,
            "K" => 1 << 10,
            "M" => 1 << 20,
            "G" => 1 << 30,
            _ => continue,
        };
        let (Ok(level), Ok(n)) = (level.trim().parse::<u32>(), digits.parse::<usize>()) else {
            continue;
        };
        if best.is_none_or(|(l, _)| level > l) {
            best = Some((level, n * factor));
        }
    }
    best.map(|(_, bytes)| bytes)
}
/// Width (samples) of a column of `column_walk`.
const COLUMN_WIDTH: usize = 256;

/// The difference sum of one tau over its terms `i < n`, in columns: the array is seen as rows
/// of `m` samples, so the `order + 1` points of a term, `x[i + j m]`, sit in one column of
/// consecutive rows. Walking a column of [`COLUMN_WIDTH`] samples down the rows, each row is
/// loaded once and reused from L1 by the next `order` rows, where a sweep along `i` would load
/// the array `order` times for this tau from wherever it is (the rows of a long tau do not stay
/// in the caches between the streams).
#[inline(always)]
fn column_walk<S: pulp::Simd>(simd: S, x: &[f64], m: usize, order: usize, n: usize) -> f64 {
    let mut s = 0.0;
    let mut c0 = 0;
    while c0 < m.min(n) {
        let w = COLUMN_WIDTH.min(m - c0);
        let mut r = c0;
        while r < n {
            s += diff_block(simd, x, m, order, r, (r + w).min(n));
            r += m;
        }
        c0 += w;
    }
    s
}

/// The shared sweep over the phase array for taus `ms` (ascending, each with at least one
/// term), in blocks of [`BLOCK`] samples, the shortest tau's range first. A block's `x[i]` stream
/// is shared by all taus; four taus at a time also share its loads (second differences).
#[inline(always)]
fn sweep<S: pulp::Simd>(simd: S, x: &[f64], ms: &[usize], order: usize) -> Vec<f64> {
    let np = x.len();
    let n_of = |m: usize| np.saturating_sub(order * m);
    let mut out = vec![0.0; ms.len()];
    let nmax = ms.first().map_or(0, |&m| n_of(m));
    let mut lo = 0;
    while lo < nmax {
        let hi = lo + BLOCK;
        let mut j = 0;
        while j < ms.len() {
            if order == 2 && j + 4 <= ms.len() && n_of(ms[j + 3]) >= hi {
                let q: [usize; 4] = core::array::from_fn(|t| ms[j + t]);
                let r = second_diff_simd4(
                    simd,
                    &x[lo..hi],
                    core::array::from_fn(|t| &x[lo + q[t]..hi + q[t]]),
                    core::array::from_fn(|t| &x[lo + 2 * q[t]..hi + 2 * q[t]]),
                );
                for t in 0..4 {
                    out[j + t] += r[t];
                }
                j += 4;
                continue;
            }
            let h = hi.min(n_of(ms[j]));
            if lo < h {
                out[j] += diff_block(simd, x, ms[j], order, lo, h);
            }
            j += 1;
        }
        lo = hi;
    }
    out
}

fn second_diff_strided(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    let mut s = 0.0;
    for k in 0..n {
        let i = k * stride;
        let d = x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        s += d * d;
    }
    s
}

fn third_diff_strided(x: &[f64], m: usize, stride: usize, n: usize) -> f64 {
    if stride == 1 {
        return overlapping_sums(&x[..n + 3 * m], &[m], 3)[0];
    }
    let mut s = 0.0;
    for k in 0..n {
        let i = k * stride;
        let d = x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i];
        s += d * d;
    }
    s
}

/// `sum_{j<n} v_j^2` with `v_j = sum_{i=j}^{j+m-1} (x[i+2m] - 2x[i+m] + x[i])`, updated by
/// `v_{j+1} = v_j + x[j+3m] - 3x[j+2m] + 3x[j+m] - x[j]` and recomputed exactly every
/// `max(65536, 4m)` steps so that rounding cannot accumulate over a long log.
fn mod_sum(x: &[f64], m: usize, n: usize) -> f64 {
    let exact = |j: usize| -> f64 {
        let mut v = 0.0;
        for i in j..j + m {
            v += x[i + 2 * m] - 2.0 * x[i + m] + x[i];
        }
        v
    };
    let refresh = (4 * m).max(65536);
    let mut s = 0.0;
    let mut j = 0;
    while j < n {
        let end = (j + refresh).min(n);
        let mut v = exact(j);
        let mut part = v * v;
        for k in j..end - 1 {
            v += x[k + 3 * m] - 3.0 * x[k + 2 * m] + 3.0 * x[k + m] - x[k];
            part += v * v;
        }
        s += part;
        j = end;
    }
    s
}

/// The TOTVAR sum over i = 1..np-2 of `(x*[i-m] - 2x[i] + x*[i+m])^2` with the reflected
/// extension; the interior (where no reflection is needed) runs through the fast kernel.
fn total_sum(x: &[f64], m: usize) -> f64 {
    let np = x.len();
    let last = np - 1;
    let get = |j: isize| -> f64 {
        if j < 0 {
            2.0 * x[0] - x[(-j) as usize]
        } else if j as usize > last {
            2.0 * x[last] - x[2 * last - j as usize]
        } else {
            x[j as usize]
        }
    };
    let mut s = 0.0;
    // interior: i - m >= 0 and i + m <= last, i in 1..=np-2
    let lo = m.max(1);
    let hi = last.saturating_sub(m).min(np - 2); // inclusive
    if lo <= hi {
        s += second_diff_sq_sum(&x[lo - m..], m, hi - lo + 1);
    }
    for i in 1..=np - 2 {
        if i >= lo && i <= hi {
            continue;
        }
        let ii = i as isize;
        let mi = m as isize;
        let d = get(ii - mi) - 2.0 * x[i] + get(ii + mi);
        s += d * d;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive_oadev_sum(x: &[f64], m: usize) -> f64 {
        (0..x.len() - 2 * m)
            .map(|i| (x[i + 2 * m] - 2.0 * x[i + m] + x[i]).powi(2))
            .sum()
    }

    /// The order-2 or order-3 difference sum of `m`, term by term.
    fn direct_sum(x: &[f64], m: usize, order: usize) -> f64 {
        (0..x.len().saturating_sub(order * m))
            .map(|i| {
                let d = if order == 2 {
                    x[i + 2 * m] - 2.0 * x[i + m] + x[i]
                } else {
                    x[i + 3 * m] - 3.0 * x[i + 2 * m] + 3.0 * x[i + m] - x[i]
                };
                d * d
            })
            .sum()
    }

    #[test]
    fn fast_kernel_equals_naive_sum() {
        let x: Vec<f64> = (0..1003).map(|i| ((i * 7919) % 101) as f64 * 0.1).collect();
        for m in [1, 2, 7, 100, 333, 501] {
            let n = x.len() - 2 * m;
            let a = second_diff_sq_sum(&x, m, n);
            let b = naive_oadev_sum(&x, m);
            assert!((a - b).abs() <= 1e-12 * b, "m {m}: {a} {b}");
        }
    }

    #[test]
    fn blocked_sums_equal_direct_sums() {
        let x: Vec<f64> = (0..300_000)
            .map(|i| ((i * 7919) % 1013) as f64 * 0.01)
            .collect();
        let ms = [1usize, 2, 3, 50, 1000, 20_000, 40_000, 70_000, 99_999];
        for order in [2, 3] {
            let blocked = overlapping_sums(&x, &ms, order);
            for (k, &m) in ms.iter().enumerate() {
                let direct = direct_sum(&x, m, order);
                assert!(
                    (blocked[k] - direct).abs() <= 1e-11 * direct,
                    "order {order} m {m}"
                );
            }
        }
    }

    #[test]
    fn threads_and_any_sweep_bound_give_the_serial_sums_and_the_direct_ones() {
        // the bound moves taus between the sweep and the column walks, whatever this
        // machine's cache: each schedule on 1..4 threads against one thread and a direct sum
        let mut s = 12345u64;
        let mut acc = 0.0;
        let x: Vec<f64> = (0..600_000)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                acc += (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                acc
            })
            .collect();
        let ms = [
            1usize, 2, 3, 4, 5, 7, 9, 13, 40, 300, 1024, 1025, 5000, 33_000, 150_000, 199_999,
        ];
        for order in [2, 3] {
            for span in [BLOCK, COLUMN_MIN_SPAN, 1 << 19, 1 << 22] {
                let one = sums_with_span(&x, &ms, order, 1, span);
                for threads in 2..=4 {
                    let par = sums_with_span(&x, &ms, order, threads, span);
                    assert!(
                        par.iter()
                            .zip(&one)
                            .all(|(a, b)| a.to_bits() == b.to_bits()),
                        "order {order} span {span} threads {threads}"
                    );
                }
                for (k, &m) in ms.iter().enumerate() {
                    let direct = direct_sum(&x, m, order);
                    assert!(
                        (one[k] - direct).abs() <= 1e-11 * direct,
                        "order {order} span {span} m {m}"
                    );
                }
            }
        }
    }

    #[test]
    fn balanced_groups_cut_at_multiples_of_four_and_cover_every_tau() {
        let taus: Vec<usize> = (0..23).collect();
        for groups in 1..6 {
            let g = balanced_groups(&taus, groups, |k| (k + 1) as f64);
            assert!(g.len() <= groups && !g.is_empty());
            assert_eq!(g.concat(), taus);
            for run in &g[..g.len() - 1] {
                assert_eq!(run.len() % 4, 0);
            }
        }
        assert!(balanced_groups(&[], 3, |_| 1.0).is_empty());
    }

    #[test]
    fn four_tau_kernel_equals_naive_sums_at_any_length() {
        let x: Vec<f64> = (0..2000)
            .map(|i| ((i * 7919) % 1013) as f64 * 0.01)
            .collect();
        let ms = [1usize, 5, 17, 300];
        let check = |got: [f64; 4], lo: usize, len: usize| {
            for (t, &m) in ms.iter().enumerate() {
                let want: f64 = (lo..lo + len)
                    .map(|i| (x[i + 2 * m] - 2.0 * x[i + m] + x[i]).powi(2))
                    .sum();
                assert!((got[t] - want).abs() <= 1e-12 * want, "m {m} len {len}");
            }
        };
        for (lo, len) in [(0, 1), (3, 7), (11, 37), (0, 64), (5, 250)] {
            let b = core::array::from_fn(|t| &x[lo + ms[t]..lo + ms[t] + len]);
            let c = core::array::from_fn(|t| &x[lo + 2 * ms[t]..lo + 2 * ms[t] + len]);
            let a = &x[lo..lo + len];
            check(second_diff_simd4(pulp::Scalar::new(), a, b, c), lo, len);
            #[cfg(target_arch = "x86_64")]
            if let Some(simd) = pulp::x86::V3::try_new() {
                check(second_diff_simd4(simd, a, b, c), lo, len);
            }
        }
    }

    #[test]
    fn modified_sum_refresh_matches_direct() {
        let x: Vec<f64> = (0..200_000)
            .map(|i| ((i * 31337) % 977) as f64 * 1e-3)
            .collect();
        let m = 3;
        let n = x.len() + 1 - 3 * m;
        let direct: f64 = (0..n)
            .map(|j| {
                (j..j + m)
                    .map(|i| x[i + 2 * m] - 2.0 * x[i + m] + x[i])
                    .sum::<f64>()
                    .powi(2)
            })
            .sum();
        let fast = mod_sum(&x, m, n);
        assert!((fast - direct).abs() <= 1e-10 * direct);
    }

    #[test]
    fn constant_phase_slope_gives_zero_not_nan() {
        let x: Vec<f64> = (0..100).map(|i| 3.0 * i as f64).collect();
        for d in Deviation::ALL {
            let (v, n) = deviation_at(&x, 1.0, d, 4);
            assert!(n > 0);
            assert!(v.abs() < 1e-9, "{d:?} {v}");
        }
    }
}
