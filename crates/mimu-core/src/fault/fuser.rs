//! [`FaultTolerantFuser`]: the MMSE fuser (eqs 8-9) with leave-one-out chi-squared fault
//! detection, isolation, hysteresis, classification and adaptive variances (see the module docs
//! of [`crate::fault`] for the equations).
//!
//! Memory is fixed by the type: per sensor and axis two rings of W values (the body-frame
//! reading and the normalised residual) and a few dozen scalars; nothing allocates. Per sample
//! the cost is O(S) per axis; an exclusion costs O(S^2 W) once (the others' windows are
//! recomputed without the excluded sensor).
mod trace;

pub use trace::{ChannelTrace, WindowTrace};

use super::stats::{chi2_upper_quantile, normal_upper_quantile};
use super::{FaultAction, FaultConfig, FaultError, FaultEvent, FaultKind};
use crate::fuse::{FuseError, Fused, SensorFrame, check_len, check_sensor_count};
use crate::process::Process;
use crate::real::{Real, count, lit, to_f64};

/// The state of one sensor axis as the detector sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelStatus {
    /// Whether the sensor axis enters the fusion.
    pub included: bool,
    /// The fault it is excluded for (`None` while included; provisional `None` while an
    /// exclusion is still being classified).
    pub kind: Option<FaultKind>,
    /// The effective (adapted) variance R_i, the input's unit squared.
    pub variance: f64,
    /// The calibrated variance it started from.
    pub calibrated_variance: f64,
}

/// Sums of the weighted least-squares line `r = c + b t` through the raw residuals r (weights
/// w = 1 / their variance) after a statistical exclusion.
#[derive(Clone, Copy, Debug)]
struct Classifier<T> {
    remaining: u32,
    t: T,
    n: T,
    sw: T,
    st: T,
    stt: T,
    sr: T,
    str: T,
    srr: T,
}

/// The weighted line of a [`Classifier`]: the weighted mean residual, the slope, the weighted
/// spread of the times, and the residual variance about the line in units of the weights'
/// variances (about 1 when the weights are right).
struct Line<T> {
    mean: T,
    slope: T,
    sxx: T,
    var: T,
}

impl<T: Real> Classifier<T> {
    fn new(samples: u32) -> Self {
        let z = T::zero();
        Self {
            remaining: samples,
            t: z,
            n: z,
            sw: z,
            st: z,
            stt: z,
            sr: z,
            str: z,
            srr: z,
        }
    }

    /// Adds the next sample: raw residual `r` with weight `w` (skipped where not finite).
    fn push(&mut self, r: T, w: T) {
        if r.is_finite() && w.is_finite() && w > T::zero() {
            let t = self.t;
            self.n = self.n + T::one();
            self.sw = self.sw + w;
            self.st = self.st + w * t;
            self.stt = self.stt + w * t * t;
            self.sr = self.sr + w * r;
            self.str = self.str + w * t * r;
            self.srr = self.srr + w * r * r;
        }
        self.t = self.t + T::one();
        self.remaining = self.remaining.saturating_sub(1);
    }

    /// The weighted least-squares line (needs n >= 3).
    fn line(&self) -> Line<T> {
        let two = T::one() + T::one();
        let mt = self.st / self.sw;
        let mean = self.sr / self.sw;
        let sxx = self.stt - self.sw * mt * mt;
        let sxy = self.str - self.sw * mt * mean;
        let slope = if sxx > T::zero() {
            sxy / sxx
        } else {
            T::zero()
        };
        let rss = (self.srr - self.sw * mean * mean - slope * sxy).max(T::zero());
        Line {
            mean,
            slope,
            sxx,
            var: rss / (self.n - two),
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Channel<T, const W: usize> {
    /// Body-frame readings, NaN where unusable.
    y: [T; W],
    /// Normalised leave-one-out residuals `u = r q`, NaN where none.
    u: [T; W],
    /// The inverse residual std `q = 1 / sqrt(V_i + V_-i)` of each slot (NaN where none).
    q: [T; W],
    /// The inverse residual std of the mean test, `q' = 1 / sqrt(V'_i + V'_-i)` (NaN where
    /// none).
    qm: [T; W],
    sum_u2: T,
    /// The mean test's windows: the last W, W/2 and W/4 residuals.
    mw: [MeanWindow<T>; MEAN_WINDOWS],
    n_u: usize,
    last_y: T,
    run: u32,
    /// The range of the fused output since the current run of identical values began.
    run_lo: T,
    run_hi: T,
    dead: u32,
    included: bool,
    kind: Option<FaultKind>,
    excluded_at: u64,
    /// The residual line since a statistical exclusion, until it is classified.
    pending: Option<Classifier<T>>,
    clean: u32,
    r_cal: T,
    r_eff: T,
    blk_n: u32,
    blk_s: T,
    blk_s2: T,
    blk_ro: T,
}

impl<T: Real, const W: usize> Channel<T, W> {
    fn new(r_cal: T, margins: [f64; MEAN_WINDOWS]) -> Self {
        Self {
            y: [T::nan(); W],
            u: [T::nan(); W],
            q: [T::nan(); W],
            qm: [T::nan(); W],
            sum_u2: T::zero(),
            mw: margins.map(MeanWindow::new),
            n_u: 0,
            last_y: T::nan(),
            run: 0,
            run_lo: T::nan(),
            run_hi: T::nan(),
            dead: 0,
            included: true,
            kind: None,
            excluded_at: 0,
            pending: None,
            clean: 0,
            r_cal,
            r_eff: r_cal,
            blk_n: 0,
            blk_s: T::zero(),
            blk_s2: T::zero(),
            blk_ro: T::zero(),
        }
    }

    /// The raw residual `r = u / q` of `slot` (NaN where none).
    fn r(&self, slot: usize) -> T {
        self.u[slot] / self.q[slot]
    }

    /// Writes slot `slot` (dropping the value it held from the sums).
    fn put(&mut self, slot: usize, y: T, u: T, q: T, qm: T) {
        // the residual leaving each mean window (W: the slot overwritten; W >> j: that far back)
        for j in 0..MEAN_WINDOWS {
            let leaving = (slot + W - (W >> j)) % W;
            if self.u[leaving].is_finite() {
                let oqm = self.qm[leaving];
                self.mw[j].add(-self.r(leaving) * oqm * oqm, -(oqm * oqm));
            }
        }
        if self.u[slot].is_finite() {
            let old = self.u[slot];
            self.sum_u2 = self.sum_u2 - old * old;
            self.n_u -= 1;
        }
        self.y[slot] = y;
        self.u[slot] = u;
        self.q[slot] = q;
        self.qm[slot] = qm;
        if u.is_finite() {
            self.sum_u2 = self.sum_u2 + u * u;
            let r = self.r(slot);
            for w in &mut self.mw {
                w.add(r * qm * qm, qm * qm);
            }
            self.n_u += 1;
        }
    }

    /// The largest mean statistic of the windows, `max_j T_mean,j` (`e_w[j]`: the common
    /// disagreement of window j's means).
    fn t_mean(&self, e_w: &[T; MEAN_WINDOWS]) -> T {
        let mut t = T::zero();
        for (w, &e) in self.mw.iter().zip(e_w) {
            t = t.max(w.t(e));
        }
        t
    }

    /// Recomputes the window sums exactly (drops accumulated rounding); `newest` is the slot
    /// of the newest residual.
    fn refresh(&mut self, newest: usize) {
        let (mut s2, mut n) = (T::zero(), 0usize);
        for w in &mut self.mw {
            w.srq = T::zero();
            w.sq = T::zero();
        }
        for back in 0..W {
            let slot = (newest + W - back) % W;
            let u = self.u[slot];
            if u.is_finite() {
                let qm = self.qm[slot];
                s2 = s2 + u * u;
                let r = self.r(slot);
                for (j, w) in self.mw.iter_mut().enumerate() {
                    if back < W >> j {
                        w.add(r * qm * qm, qm * qm);
                    }
                }
                n += 1;
            }
        }
        self.sum_u2 = s2;
        self.n_u = n;
    }
}

/// The mean test's windows per channel: the last W, W/2 and W/4 residuals (a shorter one
/// reaches a step's full size sooner, a longer one averages more disagreement away).
const MEAN_WINDOWS: usize = 3;

/// One window of the mean test: its sums and the sensor's own disagreement of its means.
#[derive(Clone, Copy, Debug)]
struct MeanWindow<T> {
    /// `sum r q'^2`.
    srq: T,
    /// `sum q'^2`.
    sq: T,
    /// The sensor's own disagreement of window means (`m^2 - 1 / sum q'^2`, winsorised,
    /// smoothed over [`OWN_MEMORY_S`] while it does not alarm).
    own: T,
    /// The margin on the disagreement ([`FaultConfig::mean_margins`]).
    margin: T,
}

impl<T: Real> MeanWindow<T> {
    fn new(margin: f64) -> Self {
        Self {
            srq: T::zero(),
            sq: T::zero(),
            own: T::zero(),
            margin: lit(margin),
        }
    }

    fn add(&mut self, rq: T, q2: T) {
        self.srq = self.srq + rq;
        self.sq = self.sq + q2;
    }

    /// The weighted mean residual `m = sum r q'^2 / sum q'^2` (NaN if none).
    fn mean(&self) -> T {
        self.srq / self.sq
    }

    /// The variance of `m`: `1 / sum q'^2` plus the margin times the larger of the common
    /// disagreement `e_w` and the sensor's own.
    fn variance(&self, e_w: T) -> T {
        self.sq.recip() + self.margin * e_w.max(self.own)
    }

    /// `T_mean = m^2 / var(m)` (0 without residuals).
    fn t(&self, e_w: T) -> T {
        if self.sq > T::zero() {
            let m = self.mean();
            m * m / self.variance(e_w)
        } else {
            T::zero()
        }
    }

    /// Learns the own disagreement from this window's mean with gain `g`: the excess
    /// `m^2 - 1 / sum q'^2`, each value counted at most as one at `cap` times the window's
    /// variance without the margin and the common term, `1 / sum q'^2 + own`. So `own` grows
    /// by at most the factor `1 + g (cap - 1)` per frame (plus `g (cap - 1) / sum q'^2`),
    /// whatever the margin: a fault that builds up below the threshold is learnt no faster.
    fn learn(&mut self, cap: T, g: T) {
        let m = self.mean();
        let se2 = self.sq.recip();
        let own = ((m * m).min(cap * (se2 + self.own)) - se2).max(T::zero());
        if own.is_finite() {
            self.own = self.own + g * (own - self.own);
        }
    }
}

/// The learned relative model of one sensor: `y_i - z_-i ~ Theta_i z_-i` (relative scale and
/// misalignment against the raw leave-one-out consensus), by recursive least squares with one
/// covariance P for the three body axes (they share the regressor).
#[derive(Clone, Copy, Debug)]
struct Relative<T> {
    theta: [[T; 3]; 3],
    p: [[T; 3]; 3],
}

/// The fault-tolerant MMSE fuser for up to `S` sensors with a test window of `W` samples.
///
/// Input per frame: body-frame rates (bias removed and rotated, e.g. by
/// [`crate::calib::SensorCalib::correct`]) and the reader's validity mask; output: the fused
/// [`Fused`] sample over the included sensors (eqs 8-9 with the adapted variances), and the
/// frame's [`FaultEvent`]s through [`Self::events`].
///
/// # Examples
/// ```
/// use mimu_core::fault::{FaultAction, FaultConfig, FaultKind, FaultTolerantFuser};
/// let mut ft = FaultTolerantFuser::<f32, 4, 32>::new(&[[0.02; 3]; 4], FaultConfig::new(100.0)).unwrap();
/// let mut valid = [[true; 3]; 4];
/// let mut dead_event = None;
/// for k in 0..100u32 {
///     let e = (k % 7) as f32 * 0.05 - 0.15;
///     let y = [[1.0 + e, 0.0, 0.0], [1.0 - e, 0.0, 0.0], [1.0 + e, 0.0, 0.0], [1.0 - e, 0.0, 0.0]];
///     if k == 50 { valid[3] = [false; 3]; } // sensor 3 stops answering
///     let f = ft.process_frame(&y, &valid).unwrap();
///     if let Some(ev) = ft.events().find(|ev| ev.axis == 0) { dead_event = Some(ev); }
///     if k > 50 { assert_eq!(f.used[0], 3); }
/// }
/// let ev = dead_event.unwrap();
/// assert_eq!((ev.sensor, ev.kind, ev.action), (3, FaultKind::Dead, FaultAction::Excluded));
/// assert_eq!(ev.sample, 69); // after dead_samples = 20 missing samples (0.2 s)
/// assert!(!ft.status(3, 0).unwrap().included);
/// ```
#[derive(Clone, Debug)]
pub struct FaultTolerantFuser<T, const S: usize, const W: usize> {
    cfg: FaultConfig,
    n: usize,
    ch: [[Channel<T, W>; 3]; S],
    head: usize,
    filled: usize,
    since_refresh: usize,
    sample: u64,
    thr_mean: T,
    lo_mean: T,
    thr_var: [T; W],
    lo_var: [T; W],
    cls_var: T,
    cls_z: T,
    saturation: T,
    events: [[[Option<FaultEvent>; 2]; 3]; S],
    /// The common disagreement variance per axis as of each slot, `E_a + (tau |d omega/dt|)^2`.
    extra: [[T; W]; 3],
    /// The common disagreement variance E_a per axis as of each slot (the mean test's term).
    common_at: [[T; W]; 3],
    /// The smoothed squared robust spread of the included sensors' window means per axis.
    window_spread2: [[[T; S]; 3]; MEAN_WINDOWS],
    /// The common disagreement of window means E_w per mean window and axis.
    window_common: [[[T; S]; 3]; MEAN_WINDOWS],
    /// The smoothed squared robust spread of the corrected readings per axis.
    spread2: [T; 3],
    /// The common disagreement variance E_a per axis.
    common: [T; 3],
    /// The last fused output (NaN before the first).
    z_prev: [T; 3],
    rel: [Relative<T>; S],
    /// The stamp-error term `tau^2 rate^2` (`tau` = [`FaultConfig::stamp_error_s`]).
    tau2_rate2: T,
    /// The prior variance of each relative-model coefficient.
    p0: T,
    /// The forgetting factor of the relative model.
    lambda: T,
    /// The smoothing gain of each sensor's own disagreement of window means per frame.
    own_gain: T,
    /// The share of E_a in the mean test's variance ([`FaultConfig::mean_common_share`]).
    common_share: T,
    /// The weight of E_w under the margin ([`FaultConfig::window_common_weight`]).
    window_weight: T,
}

impl<T: Real, const S: usize, const W: usize> FaultTolerantFuser<T, S, W> {
    /// A detector for `variances.len()` sensors with calibrated per-sample variances R_i per
    /// body axis (the input's unit squared, e.g. [`crate::calib::sample_variance_from_arw`]).
    /// Needs 1 <= n <= S, every variance finite and positive, W >= 16, a valid `cfg`.
    pub fn new(variances: &[[T; 3]], cfg: FaultConfig) -> Result<Self, FaultError> {
        cfg.validate()?;
        if W < 16 {
            return Err(FaultError::WindowTooShort { window: W });
        }
        let n = variances.len();
        check_sensor_count(n, S.min(64))?;
        for (i, v) in variances.iter().enumerate() {
            for (a, &r) in v.iter().enumerate() {
                if !(r > T::zero() && r.is_finite()) {
                    return Err(FuseError::InvalidVariance { sensor: i, axis: a }.into());
                }
            }
        }
        let ch = core::array::from_fn(|i| {
            core::array::from_fn(|a| {
                Channel::new(
                    variances.get(i).map_or(T::one(), |v| v[a]),
                    cfg.mean_margins,
                )
            })
        });
        let p = cfg.false_alarm_probability;
        let pl = cfg.readmit_probability;
        let thr_var = core::array::from_fn(|k| lit(chi2_upper_quantile(k + 1, p)));
        let lo_var = core::array::from_fn(|k| lit(chi2_upper_quantile(k + 1, pl)));
        Ok(Self {
            cfg,
            n,
            ch,
            head: 0,
            filled: 0,
            since_refresh: 0,
            sample: 0,
            // any of the mean windows may alarm: p / MEAN_WINDOWS each (Bonferroni)
            thr_mean: lit(chi2_upper_quantile(1, p / MEAN_WINDOWS as f64)),
            lo_mean: lit(chi2_upper_quantile(1, pl)),
            thr_var,
            lo_var,
            cls_var: lit(chi2_upper_quantile(W - 2, 1e-3) / (W - 2) as f64),
            cls_z: lit(normal_upper_quantile(0.5e-3)),
            saturation: lit(cfg.saturation_dps),
            events: [[[None; 2]; 3]; S],
            extra: [[T::zero(); W]; 3],
            common_at: [[T::zero(); W]; 3],
            spread2: [T::nan(); 3],
            window_spread2: [[[T::nan(); S]; 3]; MEAN_WINDOWS],
            window_common: [[[T::zero(); S]; 3]; MEAN_WINDOWS],
            common: [T::zero(); 3],
            z_prev: [T::nan(); 3],
            rel: [Relative {
                theta: [[T::zero(); 3]; 3],
                p: core::array::from_fn(|r| {
                    core::array::from_fn(|c| {
                        if r == c {
                            lit(cfg.relative_prior * cfg.relative_prior)
                        } else {
                            T::zero()
                        }
                    })
                }),
            }; S],
            tau2_rate2: lit((cfg.stamp_error_s * cfg.rate_hz) * (cfg.stamp_error_s * cfg.rate_hz)),
            p0: lit(cfg.relative_prior * cfg.relative_prior),
            lambda: lit(1.0 - 1.0 / (cfg.relative_memory_s * cfg.rate_hz).max(1.0)),
            own_gain: lit(1.0 / (OWN_MEMORY_S * cfg.rate_hz).max(1.0)),
            common_share: lit(cfg.mean_common_share),
            window_weight: lit(cfg.window_common_weight),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &FaultConfig {
        &self.cfg
    }

    /// The number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.n
    }

    /// Frames processed so far (the index the next frame gets).
    pub fn samples(&self) -> u64 {
        self.sample
    }

    /// The status of sensor `sensor`, axis `axis` (`None` out of range).
    pub fn status(&self, sensor: usize, axis: usize) -> Option<ChannelStatus> {
        if sensor >= self.n || axis >= 3 {
            return None;
        }
        let c = &self.ch[sensor][axis];
        Some(ChannelStatus {
            included: c.included,
            kind: c.kind,
            variance: to_f64(c.r_eff),
            calibrated_variance: to_f64(c.r_cal),
        })
    }

    /// The events of the last frame (at most two per sensor axis: a wrongly excluded sensor
    /// swapped back in reports its classified exclusion and its readmission together).
    pub fn events(&self) -> impl Iterator<Item = FaultEvent> + '_ {
        self.events[..self.n]
            .iter()
            .flatten()
            .flatten()
            .flatten()
            .copied()
    }

    /// Processes one frame: `rates[i]` is sensor i's body-frame rate, `valid[i]` its mask.
    /// Both have [`Self::n_sensors`] entries. Returns the fused sample over the included,
    /// usable sensors (eqs 8-9 with the adapted variances).
    pub fn process_frame(
        &mut self,
        rates: &[[T; 3]],
        valid: &[[bool; 3]],
    ) -> Result<Fused<T>, FuseError> {
        check_len("rates", self.n, rates.len())?;
        check_len("valid", self.n, valid.len())?;
        for e in &mut self.events {
            *e = [[None; 2]; 3];
        }
        let slot = self.head;
        let mut out = Fused {
            rate: [T::zero(); 3],
            variance: [T::infinity(); 3],
            used: [0; 3],
        };
        let mut usable = [[false; 3]; S];
        let mut gross = [[None; 3]; S];
        for a in 0..3 {
            self.raw_checks(a, rates, valid, &mut usable, &mut gross);
        }
        let (consensus, corrected) = self.correct(rates, &usable);
        self.stamp_term(slot, &corrected, &usable);
        let mut calm = true;
        for a in 0..3 {
            calm &= self.axis(a, slot, &corrected, &usable, &gross, &mut out);
        }
        self.update_common(&corrected, &usable);
        if calm {
            self.learn_relative(rates, &consensus, &usable, slot);
        }
        for a in 0..3 {
            if out.used[a] > 0 {
                self.z_prev[a] = out.rate[a];
            }
        }
        self.head = (self.head + 1) % W;
        self.filled = (self.filled + 1).min(W);
        self.since_refresh += 1;
        if self.since_refresh >= W {
            self.since_refresh = 0;
            let newest = (self.head + W - 1) % W;
            for c in self.ch[..self.n].iter_mut().flatten() {
                c.refresh(newest);
            }
        }
        self.sample += 1;
        Ok(out)
    }

    fn event(&mut self, i: usize, a: usize, sample: u64, action: FaultAction, kind: FaultKind) {
        let slot = &mut self.events[i][a];
        let free = if slot[0].is_none() { 0 } else { 1 };
        slot[free] = Some(FaultEvent {
            sensor: i,
            axis: a,
            sample,
            reported_sample: self.sample,
            action,
            kind,
            variance: to_f64(self.ch[i][a].r_eff),
        });
    }

    /// The variance test's statistic of channel `c` over its threshold, `sum u^2 / chi2_n(p_fa)`
    /// over its n residuals (NaN without any).
    fn variance_ratio(&self, c: &Channel<T, W>) -> T {
        match c.n_u {
            0 => T::nan(),
            n => c.sum_u2 / self.thr_var[n - 1],
        }
    }

    /// The common disagreement of window means of window `j` on axis `a` as the mean test
    /// weighs it, `c E_w` ([`FaultConfig::window_common_weight`]).
    fn e_w(&self, j: usize, a: usize, i: usize) -> T {
        self.window_common[j][a][i] * self.window_weight
    }

    /// The variance V_i of channel `c` of axis `a` in `slot`: its own R_i plus the common
    /// disagreement of that slot.
    fn v(&self, c: &Channel<T, W>, a: usize, slot: usize) -> T {
        c.r_eff + self.extra[a][slot]
    }

    /// The mean test's variance V'_i of channel `c` of axis `a` in `slot`: R_i plus E_a.
    fn v_mean(&self, c: &Channel<T, W>, a: usize, slot: usize) -> T {
        c.r_eff + self.common_at[a][slot]
    }

    /// Sum of weights, weighted readings and the mean test's weights `1 / V'_j` over the
    /// included sensors with a usable value in `slot`, leaving out `skip`.
    fn sums_at(&self, a: usize, slot: usize, skip: usize) -> (T, T, T) {
        let (mut sw, mut swy, mut swm) = (T::zero(), T::zero(), T::zero());
        for (j, c) in self.ch[..self.n].iter().enumerate() {
            let c = &c[a];
            if j != skip && c.included && c.y[slot].is_finite() {
                let w = self.v(c, a, slot).recip();
                sw = sw + w;
                swy = swy + w * c.y[slot];
                swm = swm + self.v_mean(c, a, slot).recip();
            }
        }
        (sw, swy, swm)
    }

    /// Recomputes the residual windows of every sensor but `skip` on axis `a` against the
    /// current inclusion set and variances; `newest` is the slot of the newest residual.
    fn recompute_axis(&mut self, a: usize, skip: usize, newest: usize) {
        for j in 0..self.n {
            if j == skip {
                continue;
            }
            for slot in 0..(self.filled + 1).min(W) {
                let (sw, swy, swm) = self.sums_at(a, slot, j);
                let c = &self.ch[j][a];
                let y = c.y[slot];
                let (u, q, qm) = if y.is_finite() && sw > T::zero() {
                    let q = (self.v(c, a, slot) + sw.recip()).sqrt().recip();
                    let qm = (self.v_mean(c, a, slot) + swm.recip()).sqrt().recip();
                    ((y - swy / sw) * q, q, qm)
                } else {
                    (T::nan(), T::nan(), T::nan())
                };
                self.ch[j][a].u[slot] = u;
                self.ch[j][a].q[slot] = q;
                self.ch[j][a].qm[slot] = qm;
            }
            self.ch[j][a].refresh(newest);
        }
    }

    fn gross(&self, c: &Channel<T, W>, ok: bool, sat: bool) -> Option<FaultKind> {
        if c.dead >= self.cfg.dead_samples {
            Some(FaultKind::Dead)
        } else if sat {
            Some(FaultKind::Saturation)
        } else if ok && c.run + 1 >= self.cfg.stuck_samples && c.run_hi - c.run_lo > c.r_cal.sqrt()
        {
            Some(FaultKind::Stuck)
        } else {
            None
        }
    }

    /// Raw checks of axis `a` (dead, saturation, stuck) and the exclusions they cause.
    fn raw_checks(
        &mut self,
        a: usize,
        rates: &[[T; 3]],
        valid: &[[bool; 3]],
        usable: &mut [[bool; 3]; S],
        gross: &mut [[Option<FaultKind>; 3]; S],
    ) {
        let n = self.n;
        let k = self.sample;
        let z = self.z_prev[a];
        for i in 0..n {
            let y = rates[i][a];
            let ok = valid[i][a] && y.is_finite();
            let c = &mut self.ch[i][a];
            c.dead = if ok { 0 } else { c.dead.saturating_add(1) };
            if ok && y == c.last_y {
                c.run = c.run.saturating_add(1);
                if z.is_finite() {
                    // min and max take the other operand where one is NaN (no range yet)
                    c.run_lo = c.run_lo.min(z);
                    c.run_hi = c.run_hi.max(z);
                }
            } else {
                c.run = 0;
                c.run_lo = z;
                c.run_hi = z;
            }
            if ok {
                c.last_y = y;
            }
            let sat = ok && y.abs() >= self.saturation;
            usable[i][a] = ok && !sat;
            gross[i][a] = self.gross(&self.ch[i][a], ok, sat);
        }
        // A frozen output is a fault only while some other sensor's output moves (identical
        // quantized readings on every sensor are the truth seen through a coarse quantizer).
        let moving = |j: usize| usable[j][a] && self.ch[j][a].run + 1 < self.cfg.stuck_samples;
        for i in 0..n {
            if gross[i][a] == Some(FaultKind::Stuck) && !(0..n).any(|j| j != i && moving(j)) {
                gross[i][a] = None;
            }
        }
        for i in 0..n {
            if let Some(kind) = gross[i][a]
                && self.ch[i][a].included
            {
                let c = &mut self.ch[i][a];
                c.included = false;
                c.kind = Some(kind);
                c.excluded_at = k;
                c.pending = None;
                c.clean = 0;
                self.event(i, a, k, FaultAction::Excluded, kind);
                // before this frame's residuals are written: the newest is the last frame's
                self.recompute_axis(a, i, (self.head + W - 1) % W);
            }
        }
    }

    /// The raw leave-one-out consensus `z_-i` of every sensor (included, usable others,
    /// weights `1 / (R_j + E_a)`; NaN where none) and the corrected readings
    /// `y_i - Theta_i z_-i` (the learned relative model; missing consensus axes count as 0).
    #[allow(clippy::type_complexity)]
    fn correct(&self, rates: &[[T; 3]], usable: &[[bool; 3]; S]) -> ([[T; 3]; S], [[T; 3]; S]) {
        let n = self.n;
        let mut zr = [[T::nan(); 3]; S];
        for a in 0..3 {
            let (mut sw, mut swy) = (T::zero(), T::zero());
            let mut w = [T::zero(); S];
            for i in 0..n {
                let c = &self.ch[i][a];
                if c.included && usable[i][a] {
                    w[i] = (c.r_eff + self.common[a]).recip();
                    sw = sw + w[i];
                    swy = swy + w[i] * rates[i][a];
                }
            }
            for i in 0..n {
                let so = sw - w[i];
                if so > T::zero() {
                    zr[i][a] = (swy - w[i] * rates[i][a]) / so;
                }
            }
        }
        let mut yh = [[T::nan(); 3]; S];
        for i in 0..n {
            let th = &self.rel[i].theta;
            for a in 0..3 {
                let mut c = T::zero();
                for b in 0..3 {
                    if zr[i][b].is_finite() {
                        c = c + th[a][b] * zr[i][b];
                    }
                }
                yh[i][a] = rates[i][a] - c;
            }
        }
        (zr, yh)
    }

    /// The common disagreement of this frame, per axis into `extra[a][slot]`:
    /// `E_a + tau^2 |d omega / dt|^2`, the rate of change from a preliminary fusion of the
    /// corrected readings and the last output.
    fn stamp_term(&mut self, slot: usize, yh: &[[T; 3]; S], usable: &[[bool; 3]; S]) {
        let mut d2 = T::zero();
        if self.tau2_rate2 > T::zero() {
            for a in 0..3 {
                let (mut sw, mut swy) = (T::zero(), T::zero());
                for i in 0..self.n {
                    let c = &self.ch[i][a];
                    if c.included && usable[i][a] {
                        let w = (c.r_eff + self.common[a]).recip();
                        sw = sw + w;
                        swy = swy + w * yh[i][a];
                    }
                }
                let z = self.z_prev[a];
                if sw > T::zero() && z.is_finite() {
                    let d = swy / sw - z;
                    d2 = d2 + d * d;
                }
            }
        }
        for a in 0..3 {
            self.extra[a][slot] = self.common[a] + self.tau2_rate2 * d2;
            self.common_at[a][slot] = self.common[a] * self.common_share;
        }
    }

    /// One axis: residuals, tests, isolation, classification, readmission, the fused sample
    /// and the variance adaptation. Returns whether no included sensor of the axis alarms
    /// (and no residual exceeds 5 sigma): the relative model learns only then.
    fn axis(
        &mut self,
        a: usize,
        slot: usize,
        rates: &[[T; 3]; S],
        usable: &[[bool; 3]; S],
        gross: &[[Option<FaultKind>; 3]; S],
        out: &mut Fused<T>,
    ) -> bool {
        let n = self.n;
        let k = self.sample;
        let mut calm = true;
        let usable: [bool; S] = core::array::from_fn(|i| usable[i][a]);
        let gross: [Option<FaultKind>; S] = core::array::from_fn(|i| gross[i][a]);
        let extra = self.extra[a][slot];
        let common = self.common_at[a][slot];
        // 3. leave-one-out residuals, pushed into the windows
        let (mut sw, mut swy, mut swm) = (T::zero(), T::zero(), T::zero());
        for i in 0..n {
            let c = &self.ch[i][a];
            if c.included && usable[i] {
                let w = (c.r_eff + extra).recip();
                sw = sw + w;
                swy = swy + w * rates[i][a];
                swm = swm + (c.r_eff + common).recip();
            }
        }
        let five: T = lit(5.0);
        for i in 0..n {
            let y = rates[i][a];
            let c = &mut self.ch[i][a];
            let vi = c.r_eff + extra;
            let vm = c.r_eff + common;
            let (wi, wm) = if c.included && usable[i] {
                (vi.recip(), vm.recip())
            } else {
                (T::zero(), T::zero())
            };
            let sw_o = sw - wi;
            let (mut u, mut q, mut qm) = (T::nan(), T::nan(), T::nan());
            if usable[i] && sw_o > T::zero() && sw_o.is_finite() {
                let r = y - (swy - wi * y) / sw_o;
                let r_o = sw_o.recip();
                q = (vi + r_o).sqrt().recip();
                qm = (vm + (swm - wm).recip()).sqrt().recip();
                u = r * q;
                if c.included && u.abs() > five {
                    calm = false;
                }
                if gross[i].is_none() && u.is_finite() {
                    c.blk_n += 1;
                    c.blk_s = c.blk_s + r;
                    c.blk_s2 = c.blk_s2 + r * r;
                    c.blk_ro = c.blk_ro + r_o + extra;
                }
            }
            c.put(slot, if usable[i] { y } else { T::nan() }, u, q, qm);
            if let Some(p) = c.pending.as_mut() {
                p.push(u / q, qm * qm);
            }
        }
        // 4. statistical tests: exclude at most the worst included sensor
        let half = W / 2;
        self.update_window_common(a);
        if self.filled + 1 >= W {
            // the worst alarming sensor, and whether its mean test raised the alarm
            let mut worst: Option<(usize, T, bool)> = None;
            let mut n_in = 0usize;
            for i in 0..n {
                let c = &self.ch[i][a];
                if !c.included {
                    continue;
                }
                n_in += 1;
                if c.n_u < half {
                    continue;
                }
                let e_w: [T; MEAN_WINDOWS] = core::array::from_fn(|j| self.e_w(j, a, i));
                let by_mean = c.t_mean(&e_w) / self.thr_mean;
                let ratio = by_mean.max(self.variance_ratio(c));
                if ratio > T::one() {
                    if worst.is_none_or(|(_, r, _)| ratio > r) {
                        worst = Some((i, ratio, by_mean >= ratio));
                    }
                } else {
                    // winsorised: a window mean counts at most as a value at the readmission
                    // quantile of its variance without the margin, so that a fault building
                    // up below the threshold is learnt slowly (MeanWindow::learn)
                    let (g, lo) = (self.own_gain, self.lo_mean);
                    for w in &mut self.ch[i][a].mw {
                        w.learn(lo, g);
                    }
                }
            }
            if let Some((i, _, by_mean)) = worst {
                calm = false;
                self.isolate(a, n_in, by_mean.then_some(i), &gross, &usable);
            }
        }
        // 5. classification of pending exclusions, readmission of clean ones
        for i in 0..n {
            let c = &self.ch[i][a];
            if c.included {
                continue;
            }
            if let Some(p) = c.pending
                && p.remaining == 0
            {
                let kind = gross[i].unwrap_or_else(|| self.classify(&p, i, a, slot));
                let c = &mut self.ch[i][a];
                c.pending = None;
                c.kind = Some(kind);
                let at = c.excluded_at;
                self.event(i, a, at, FaultAction::Excluded, kind);
                continue;
            }
            if c.pending.is_some() {
                continue;
            }
            let nu = c.n_u;
            let clean = gross[i].is_none()
                && usable[i]
                && nu >= half
                && c.t_mean(&core::array::from_fn(|j| self.e_w(j, a, i))) < self.lo_mean
                && c.sum_u2 < self.lo_var[nu - 1];
            let c = &mut self.ch[i][a];
            c.clean = if clean { c.clean.saturating_add(1) } else { 0 };
            if c.clean >= self.cfg.readmit_samples {
                c.included = true;
                c.clean = 0;
                let kind = c.kind.take().unwrap_or(FaultKind::Transient);
                self.event(i, a, k, FaultAction::Readmitted, kind);
            }
        }
        // 6. the fused sample over the included, usable sensors (eqs 8-9); if none of them has
        // a reading in this frame, over the usable sensors excluded only statistically (with
        // their adapted variances) rather than no output at all
        let (mut sw, mut swy, mut used) = (T::zero(), T::zero(), 0usize);
        for fallback in [false, true] {
            for i in 0..n {
                let c = &self.ch[i][a];
                let take = if fallback {
                    !c.included && gross[i].is_none() && !is_raw(c.kind)
                } else {
                    c.included
                };
                if take && usable[i] {
                    let w = (c.r_eff + extra).recip();
                    sw = sw + w;
                    swy = swy + w * rates[i][a];
                    used += 1;
                }
            }
            if used > 0 {
                break;
            }
        }
        if used > 0 {
            out.variance[a] = sw.recip();
            out.rate[a] = swy / sw;
            out.used[a] = used;
        }
        // 7. variance adaptation, one block of W residuals at a time
        let g: T = lit(self.cfg.adapt_gain);
        let lo: T = lit(self.cfg.adapt_min_ratio);
        let hi: T = lit(self.cfg.adapt_max_ratio);
        let ln4: T = lit(core::f64::consts::LN_2 * 2.0);
        let bias: T = lit(1.0 / (W as f64 - 1.0));
        for i in 0..n {
            let c = &mut self.ch[i][a];
            if (c.blk_n as usize) < W {
                continue;
            }
            let m = count::<T>(c.blk_n as usize);
            let var = (c.blk_s2 - c.blk_s * c.blk_s / m) / (m - T::one());
            let target = (var - c.blk_ro / m).max(c.r_cal * lo);
            let step = ((target / c.r_eff).ln() + bias).max(-ln4).min(ln4);
            let r = c.r_eff * (g * step).exp();
            if r.is_finite() {
                c.r_eff = r.max(c.r_cal * lo).min(c.r_cal * hi);
            }
            c.blk_n = 0;
            c.blk_s = T::zero();
            c.blk_s2 = T::zero();
            c.blk_ro = T::zero();
        }
        calm
    }

    /// The common disagreement E_a: the squared robust spread of the corrected readings of
    /// the included, usable sensors (`MAD^2 (1.4826 c_m)^2`, m sensors), smoothed, minus their
    /// mean R (never below 0).
    fn update_common(&mut self, yh: &[[T; 3]; S], usable: &[[bool; 3]; S]) {
        let g: T = lit(COMMON_GAIN);
        for a in 0..3 {
            let mut v = [T::zero(); S];
            let (mut m, mut r_sum) = (0usize, T::zero());
            for i in 0..self.n {
                let c = &self.ch[i][a];
                if c.included && usable[i][a] && yh[i][a].is_finite() {
                    v[m] = yh[i][a];
                    r_sum = r_sum + c.r_eff;
                    m += 1;
                }
            }
            if m < 2 {
                continue;
            }
            let floor = lit::<T>(COMMON_FLOOR) * r_sum / count::<T>(m);
            self.common[a] = smoothed_spread(&mut v[..m], &mut self.spread2[a], g, floor);
        }
    }

    /// The common disagreement of window means E_w of axis `a`, per tested sensor: the squared
    /// robust spread of the included sensors' weighted window means `m_j` (at least 3 with half
    /// a window of residuals), smoothed, minus twice their mean squared standard error (never
    /// below 0). Where [`OWN_OUT_SENSORS`] or more means are there, each sensor's E_w leaves its
    /// own mean out: a faulty sensor's mean would widen the allowance it is tested against.
    fn update_window_common(&mut self, a: usize) {
        let g: T = lit(WINDOW_GAIN);
        for j in 0..MEAN_WINDOWS {
            let (mut means, mut se2, mut who) = ([T::zero(); S], [T::zero(); S], [0usize; S]);
            let mut m = 0usize;
            for (i, c) in self.ch[..self.n].iter().map(|c| &c[a]).enumerate() {
                let w = &c.mw[j];
                if c.included && c.n_u >= W / 2 && w.sq > T::zero() {
                    (means[m], se2[m], who[m]) = (w.mean(), w.sq.recip(), i);
                    m += 1;
                }
            }
            if m < 3 {
                continue;
            }
            let all = window_spread::<T, S>(&means[..m], &se2[..m], None);
            for t in 0..self.n {
                let own = who[..m].iter().position(|&i| i == t);
                let (s2, floor) = match own {
                    Some(k) if m >= OWN_OUT_SENSORS => {
                        window_spread::<T, S>(&means[..m], &se2[..m], Some(k))
                    }
                    _ => all,
                };
                self.window_common[j][a][t] =
                    smooth(&mut self.window_spread2[j][a][t], s2, g, floor);
            }
        }
    }

    /// One recursive least-squares step of every sensor's relative model with the raw
    /// readings and the raw leave-one-out consensus (`z_-i` on all three axes needed),
    /// `P <- (P - K phi^T P) / lambda`, each variance capped at the prior's.
    fn learn_relative(
        &mut self,
        rates: &[[T; 3]],
        zr: &[[T; 3]; S],
        usable: &[[bool; 3]; S],
        slot: usize,
    ) {
        if self.p0 <= T::zero() {
            return;
        }
        let lam = self.lambda;
        let excite: T = lit(RELATIVE_EXCITATION * RELATIVE_EXCITATION);
        for i in 0..self.n {
            let raw = zr[i];
            if !(0..3).all(|a| raw[a].is_finite() && usable[i][a] && self.ch[i][a].included) {
                continue;
            }
            let q = [0, 1, 2].map(|a| self.ch[i][a].qm[slot]);
            if !q.iter().all(|q| q.is_finite()) {
                continue;
            }
            // Only the consensus axes well above their noise enter the regressor: noise in a
            // regressor biases its coefficient toward -1 (errors in variables).
            let phi = [0, 1, 2].map(|b| {
                if raw[b] * raw[b] * q[b] * q[b] > excite {
                    raw[b]
                } else {
                    T::zero()
                }
            });
            if phi.iter().all(|&p| p == T::zero()) {
                continue;
            }
            // the mean residual variance of the three axes
            let v =
                ((q[0] * q[0]).recip() + (q[1] * q[1]).recip() + (q[2] * q[2]).recip()) / lit(3.0);
            let rel = &mut self.rel[i];
            let mut pp = [T::zero(); 3];
            for r in 0..3 {
                pp[r] = rel.p[r][0] * phi[0] + rel.p[r][1] * phi[1] + rel.p[r][2] * phi[2];
            }
            let den = v + phi[0] * pp[0] + phi[1] * pp[1] + phi[2] * pp[2];
            if den.is_nan() || den <= T::zero() {
                continue;
            }
            let kg = [pp[0] / den, pp[1] / den, pp[2] / den];
            for a in 0..3 {
                let th = rel.theta[a];
                let e = rates[i][a] - raw[a] - (th[0] * phi[0] + th[1] * phi[1] + th[2] * phi[2]);
                for b in 0..3 {
                    rel.theta[a][b] = th[b] + kg[b] * e;
                }
            }
            for r in 0..3 {
                for c in 0..3 {
                    rel.p[r][c] = (rel.p[r][c] - kg[r] * pp[c]) / lam;
                }
            }
            // Cap the variances at the prior (D P D with D diagonal keeps P positive definite).
            for r in 0..3 {
                if rel.p[r][r] > self.p0 {
                    let d = (self.p0 / rel.p[r][r]).sqrt();
                    for c in 0..3 {
                        rel.p[r][c] = rel.p[r][c] * d;
                        rel.p[c][r] = rel.p[c][r] * d;
                    }
                }
            }
        }
    }

    /// The included sensors of axis `a` as a bit mask.
    fn included_mask(&self, a: usize) -> u64 {
        (0..self.n)
            .filter(|&i| self.ch[i][a].included)
            .fold(0u64, |m, i| m | (1 << i))
    }

    /// The window inconsistency of the sensor set `mask` on axis `a`: the chi-squared of the
    /// readings about their own fusion, `sum_k sum_{j in set} (y_j - z_set)^2 / R_j`, per degree
    /// of freedom (`sum_k (m_k - 1)`; +infinity with none).
    fn inconsistency(&self, a: usize, mask: u64) -> T {
        let (mut c, mut dof) = (T::zero(), 0usize);
        for slot in 0..(self.filled + 1).min(W) {
            let (mut sw, mut swy, mut m) = (T::zero(), T::zero(), 0usize);
            for j in 0..self.n {
                let ch = &self.ch[j][a];
                if mask & (1 << j) != 0 && ch.y[slot].is_finite() {
                    let w = self.v(ch, a, slot).recip();
                    sw = sw + w;
                    swy = swy + w * ch.y[slot];
                    m += 1;
                }
            }
            if m < 2 {
                continue;
            }
            let z = swy / sw;
            for j in 0..self.n {
                let ch = &self.ch[j][a];
                if mask & (1 << j) != 0 && ch.y[slot].is_finite() {
                    let d = ch.y[slot] - z;
                    c = c + d * d / self.v(ch, a, slot);
                }
            }
            dof += m - 1;
        }
        if dof == 0 {
            T::infinity()
        } else {
            c / count::<T>(dof)
        }
    }

    /// An included sensor of axis `a` alarms: exclude `by_mean` (the worst sensor, when its
    /// mean test raised the alarm), else the one whose removal leaves the most consistent set
    /// (solution separation). At [`FaultConfig::min_included`] instead try to
    /// swap an included sensor for a statistically excluded one when that at least halves the
    /// set's inconsistency (a healthy sensor excluded while two sensors failed at once).
    fn isolate(
        &mut self,
        a: usize,
        n_in: usize,
        by_mean: Option<usize>,
        gross: &[Option<FaultKind>; S],
        usable: &[bool; S],
    ) {
        let k = self.sample;
        let inc = self.included_mask(a);
        let mut best: Option<(usize, Option<usize>, T)> = None;
        if let Some(i) = by_mean.filter(|_| n_in > self.cfg.min_included) {
            // a bias: the sensor with the largest normalised window mean (a step pulls every
            // other residual by only w_i / sum w of it, while vibration of another sensor can
            // dominate the per-sample consistency of the window)
            best = Some((i, None, T::zero()));
        } else if n_in > self.cfg.min_included {
            for i in 0..self.n {
                if inc & (1 << i) != 0 {
                    let c = self.inconsistency(a, inc & !(1 << i));
                    if best.is_none_or(|(_, _, b)| c < b) {
                        best = Some((i, None, c));
                    }
                }
            }
        } else {
            let now = self.inconsistency(a, inc);
            for j in 0..self.n {
                let cj = &self.ch[j][a];
                let statistical = !is_raw(cj.kind);
                if cj.included || !statistical || gross[j].is_some() || !usable[j] {
                    continue;
                }
                for i in 0..self.n {
                    if inc & (1 << i) != 0 {
                        let c = self.inconsistency(a, (inc & !(1 << i)) | (1 << j));
                        if c + c < now && best.is_none_or(|(_, _, b)| c < b) {
                            best = Some((i, Some(j), c));
                        }
                    }
                }
            }
        }
        let Some((i, swap_in, _)) = best else {
            return;
        };
        if let Some(j) = swap_in {
            if self.ch[j][a].pending.take().is_some() {
                let at = self.ch[j][a].excluded_at;
                self.event(j, a, at, FaultAction::Excluded, FaultKind::Transient);
            }
            let c = &mut self.ch[j][a];
            c.included = true;
            c.clean = 0;
            let kind = c.kind.take().unwrap_or(FaultKind::Transient);
            self.event(j, a, k, FaultAction::Readmitted, kind);
        }
        let c = &mut self.ch[i][a];
        c.included = false;
        c.kind = None;
        c.excluded_at = k;
        c.clean = 0;
        c.pending = Some(Classifier::new(self.cfg.classify_samples.max(W as u32)));
        let skip = if swap_in.is_some() { usize::MAX } else { i };
        self.recompute_axis(a, skip, self.head);
    }

    /// Burst, ramp, step or transient for sensor `i` on axis `a` (newest residual in `slot`).
    /// The variance ratio v comes from the line through the last W residuals, all taken after
    /// the exclusion and recomputed against the final inclusion set (so a second sensor that
    /// failed at the same time does not inflate it); the mean and the slope come from the line
    /// through every residual since the exclusion (`p`), whose longer span resolves slow ramps.
    fn classify(&self, p: &Classifier<T>, i: usize, a: usize, slot: usize) -> FaultKind {
        let c = &self.ch[i][a];
        // the last W residuals with the variance test's weights q^2 (the full V_i + V_-i)
        let mut last = Classifier::<T>::new(0);
        for k in 0..W {
            let s = (slot + 1 + k) % W;
            last.push(c.r(s), c.q[s] * c.q[s]);
        }
        if last.n < count::<T>(8) || p.n < count::<T>(8) {
            return FaultKind::Transient;
        }
        if last.line().var > self.cls_var {
            return FaultKind::Burst;
        }
        // every residual since the exclusion with the mean test's weights q'^2; the scatter
        // about the line is measured, so the significance does not rest on V'
        let l = p.line();
        let v = l.var.max(lit(1e-24));
        if l.slope.abs() > self.cls_z * (v / l.sxx).sqrt() && l.slope * l.mean > T::zero() {
            return FaultKind::Ramp;
        }
        if l.mean.abs() * p.sw.sqrt() > self.cls_z * v.sqrt() {
            return FaultKind::Step;
        }
        FaultKind::Transient
    }
}

/// Gain of the exponential smoothing of the squared robust spread per frame (1/8: a time
/// constant of 8 frames, so the common disagreement follows the onset of vibration within a few
/// samples; unbiased, unlike a fast-rise slow-fall filter, which settles on a high quantile).
const COMMON_GAIN: f64 = 0.125;
/// The smoothed spread counts as common disagreement only above this multiple of the sensors'
/// mean variance: on white noise it stays below (its relative std is about 0.4), so sensors that
/// agree as calibrated keep their calibrated tolerance.
const COMMON_FLOOR: f64 = 2.0;

/// Memory of each sensor's own disagreement of window means, s: long against a fault's onset
/// (which it must not learn) and short against the log.
const OWN_MEMORY_S: f64 = 10.0;
/// Gain of the exponential smoothing of the squared spread of window means per frame.
const WINDOW_GAIN: f64 = 0.125;

/// From this many window means on, a sensor's E_w is the spread of the others' (at least 4:
/// the MAD of 3 values is too unsteady to set an allowance by); below it, of all of them.
const OWN_OUT_SENSORS: usize = 5;

/// `1 / E[(1.4826 MAD_m)^2]` for m standard normal values: makes the squared MAD of m sensors
/// an unbiased variance estimate. Monte Carlo, 4e5 draws per m (seeded); m >= 10 uses 1 (the
/// asymptotic consistency, off by under 4 %).
fn mad2_consistency(m: usize) -> f64 {
    match m {
        2 => 0.906,
        3 => 1.316,
        4 => 1.397,
        5 => 1.105,
        6 => 1.160,
        7 => 1.055,
        8 => 1.090,
        9 => 1.036,
        _ => 1.0,
    }
}

/// A consensus axis enters the relative model's regressor only above this many residual
/// standard deviations (the errors-in-variables bias of its coefficient is then under 1 %).
const RELATIVE_EXCITATION: f64 = 10.0;

/// The median of `v` (sorted in place; the mean of the middle two for an even count).
fn median<T: Real>(v: &mut [T]) -> T {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
    let m = v.len();
    if m == 0 {
        T::nan()
    } else if m % 2 == 1 {
        v[m / 2]
    } else {
        (v[m / 2 - 1] + v[m / 2]) / (T::one() + T::one())
    }
}

/// One step of a smoothed robust spread of the m values `v` (reordered): [`smooth`] of
/// [`robust_spread2`].
fn smoothed_spread<T: Real>(v: &mut [T], e: &mut T, g: T, floor: T) -> T {
    let s2 = robust_spread2(v);
    smooth(e, s2, g, floor)
}

/// The squared robust spread `(1.4826 MAD)^2 c_m` of the m values `v` (reordered), an unbiased
/// variance estimate for normal values.
fn robust_spread2<T: Real>(v: &mut [T]) -> T {
    let med = median(v);
    for x in v.iter_mut() {
        *x = (*x - med).abs();
    }
    let mad = median(v) * lit(1.482_602_218_505_602);
    mad * mad * lit(mad2_consistency(v.len()))
}

/// Exponential smoothing of a squared spread, `e <- e + g (s2 - e)` (the first value taken as
/// it is); returns `e - floor`, never below 0.
fn smooth<T: Real>(e: &mut T, s2: T, g: T, floor: T) -> T {
    *e = if e.is_finite() {
        *e + g * (s2 - *e)
    } else {
        s2
    };
    (*e - floor).max(T::zero())
}

/// The squared robust spread of window means `means` (standard errors squared `se2`), without
/// the one at `leave` if given, and its floor: twice the mean squared standard error.
fn window_spread<T: Real, const S: usize>(means: &[T], se2: &[T], leave: Option<usize>) -> (T, T) {
    let (mut v, mut m, mut se2_sum) = ([T::zero(); S], 0usize, T::zero());
    for (k, (&x, &e)) in means.iter().zip(se2).enumerate() {
        if Some(k) != leave {
            (v[m], m, se2_sum) = (x, m + 1, se2_sum + e);
        }
    }
    let floor = lit::<T>(COMMON_FLOOR) * se2_sum / count::<T>(m);
    (robust_spread2(&mut v[..m]), floor)
}

/// Whether `kind` is a raw fault (dead, saturation, stuck), found without comparison.
fn is_raw(kind: Option<FaultKind>) -> bool {
    matches!(
        kind,
        Some(FaultKind::Dead | FaultKind::Saturation | FaultKind::Stuck)
    )
}

impl<'a, T: Real, const S: usize, const W: usize>
    Process<SensorFrame<'a, T>, Result<Fused<T>, FuseError>> for FaultTolerantFuser<T, S, W>
{
    fn process(&mut self, x: SensorFrame<'a, T>) -> Result<Fused<T>, FuseError> {
        self.process_frame(x.rates, x.valid)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sensor's own window mean, far from the others', leaves the spread it is tested
    /// against as the others' alone, floor included; counted, it widens it.
    #[test]
    fn own_window_mean_left_out_of_the_spread() {
        let means = [0.001, -0.002, 0.0015, 0.0, -0.05];
        let se2 = [1e-8, 2e-8, 1e-8, 2e-8, 9e-8];
        let (with_own, floor_all) = window_spread::<f64, 5>(&means, &se2, None);
        let (without, floor) = window_spread::<f64, 5>(&means, &se2, Some(4));
        let (others, others_floor) = window_spread::<f64, 5>(&means[..4], &se2[..4], None);
        assert_eq!((without, floor), (others, others_floor));
        assert!(with_own > 1.5 * without, "{with_own} {without}");
        assert!((floor - 2.0 * 1.5e-8).abs() < 1e-20 && floor_all > floor);
        // the four others: median 0.0005, deviations 0.0005, 0.0025, 0.001, 0.0005, so the
        // MAD is 0.00075; times 1.4826, squared, times c_4
        let mad = 0.000_75 * 1.482_602_218_505_602;
        assert!((without - mad * mad * 1.397).abs() < 1e-15, "{without}");
    }
}
