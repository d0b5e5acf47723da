//! [`FaultTolerantFuser`]: the MMSE fuser (eqs 8-9) with leave-one-out chi-squared fault
//! detection, isolation, hysteresis, classification and adaptive variances (see the module docs
//! of [`crate::fault`] for the equations).
//!
//! Memory is fixed by the type: per sensor and axis three rings of W values (the body-frame
//! reading, the normalised residual and its inverse scale) and a few dozen scalars, plus four
//! Student tables of 32 bounds; nothing allocates. Per sample
//! the cost is O(S) per axis; an exclusion costs O(S^2 W) once (the others' windows are
//! recomputed without the excluded sensor).
use super::stats::{chi2_upper_quantile, normal_upper_quantile, student_t_upper_quantile};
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

/// Sums of the weighted least-squares line through the residuals after a statistical
/// exclusion: the residual `r_k = c + b t_k` seen as `u_k = r_k / sigma_k`, i.e. the line
/// through the origin in the regressors `(w_k, t_k w_k)`, `w_k = 1 / sigma_k` (the model's
/// scale changes with the motion, so a constant residual does not give a constant u).
#[derive(Clone, Copy, Debug)]
struct Classifier<T> {
    remaining: u32,
    t: T,
    n: T,
    st: T,
    s11: T,
    s12: T,
    s22: T,
    s1u: T,
    s2u: T,
    suu: T,
}

/// The fitted line: level `c + b t_mean`, slope `b`, their variances and `v = rss / (n - 2)`.
struct Line<T> {
    level: T,
    var_level: T,
    slope: T,
    var_slope: T,
    v: T,
}

impl<T: Real> Classifier<T> {
    fn new(samples: u32) -> Self {
        let z = T::zero();
        Self {
            remaining: samples,
            t: z,
            n: z,
            st: z,
            s11: z,
            s12: z,
            s22: z,
            s1u: z,
            s2u: z,
            suu: z,
        }
    }

    fn push(&mut self, u: T, w: T) {
        if u.is_finite() && w.is_finite() {
            let t = self.t;
            self.n = self.n + T::one();
            self.st = self.st + t;
            self.s11 = self.s11 + w * w;
            self.s12 = self.s12 + t * w * w;
            self.s22 = self.s22 + t * t * w * w;
            self.s1u = self.s1u + w * u;
            self.s2u = self.s2u + t * w * u;
            self.suu = self.suu + u * u;
        }
        self.t = self.t + T::one();
        self.remaining = self.remaining.saturating_sub(1);
    }

    /// The weighted least-squares line (normal equations of the 2x2 system).
    fn line(&self) -> Line<T> {
        let det = self.s11 * self.s22 - self.s12 * self.s12;
        let two = T::one() + T::one();
        if det.is_nan() || det <= T::zero() || self.n <= two {
            let z = T::zero();
            return Line {
                level: z,
                var_level: T::infinity(),
                slope: z,
                var_slope: T::infinity(),
                v: T::one(),
            };
        }
        let c = (self.s22 * self.s1u - self.s12 * self.s2u) / det;
        let b = (self.s11 * self.s2u - self.s12 * self.s1u) / det;
        let rss = (self.suu - c * self.s1u - b * self.s2u).max(T::zero());
        let v = rss / (self.n - two);
        let tm = self.st / self.n;
        let q = (self.s22 - two * tm * self.s12 + tm * tm * self.s11) / det;
        Line {
            level: c + b * tm,
            var_level: v * q,
            slope: b,
            var_slope: v * self.s11 / det,
            v,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Channel<T, const W: usize> {
    /// Body-frame readings, NaN where unusable.
    y: [T; W],
    /// Normalised leave-one-out residuals, NaN where none.
    u: [T; W],
    /// Their inverse scales `1 / sigma_k` (NaN where none).
    w: [T; W],
    sum_u: T,
    sum_u2: T,
    n_u: usize,
    last_y: T,
    run: u32,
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
    /// Block sums of D+ and of `R_i + R_-i` (the share's update).
    blk_d: T,
    blk_r: T,
    /// The sensor's share c_i of the common motion disagreement D_a.
    share: T,
    /// The mean-test inflation kappa_i (long-run variance of the window mean of u).
    kappa: T,
    /// The variance-test dispersion sigma_l^2: the mean square of `ln(sum u^2 / n)` over
    /// blocks (2 / n for white Gaussian residuals).
    lvar: T,
    /// Blocks of W that updated `kappa` and `lvar` so far.
    blocks: u32,
    /// Whether a test statistic exceeded its bound in the last frame (such a sensor does
    /// not enter D_a).
    alarm: bool,
}

impl<T: Real, const W: usize> Channel<T, W> {
    fn new(r_cal: T) -> Self {
        Self {
            y: [T::nan(); W],
            u: [T::nan(); W],
            w: [T::nan(); W],
            sum_u: T::zero(),
            sum_u2: T::zero(),
            n_u: 0,
            last_y: T::nan(),
            run: 0,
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
            blk_d: T::zero(),
            blk_r: T::zero(),
            share: T::one(),
            kappa: T::one(),
            lvar: lit(2.0 / W as f64),
            blocks: 0,
            alarm: false,
        }
    }

    /// Writes slot `slot` (dropping the value it held from the sums).
    fn put(&mut self, slot: usize, y: T, u: T, w: T) {
        self.w[slot] = w;
        let old = self.u[slot];
        if old.is_finite() {
            self.sum_u = self.sum_u - old;
            self.sum_u2 = self.sum_u2 - old * old;
            self.n_u -= 1;
        }
        self.y[slot] = y;
        self.u[slot] = u;
        if u.is_finite() {
            self.sum_u = self.sum_u + u;
            self.sum_u2 = self.sum_u2 + u * u;
            self.n_u += 1;
        }
    }

    /// The variance statistic over its bound: `ln(sum u^2 / n) / (ln(q / n) sqrt(sigma_l^2 n / 2) f)`
    /// for the chi2(n) quantile `q` and the Student factor `f` (above 1: alarm).
    fn var_ratio(&self, q: T, f: T) -> T {
        let n = count::<T>(self.n_u);
        let scale = (self.lvar * n / (T::one() + T::one())).sqrt();
        (self.sum_u2 / n).ln() / ((q / n).ln() * scale * f)
    }

    /// The degrees of freedom nu_i of the learned kappa_i and sigma_l^2 (0: nothing learned).
    fn dof(&self, nu_max: usize) -> usize {
        (self.blocks as usize).min(nu_max)
    }

    /// The mean statistic `T_mean = (sum u)^2 / (n kappa_i)`.
    #[inline]
    fn t_mean(&self) -> T {
        self.sum_u * self.sum_u / (count::<T>(self.n_u) * self.kappa)
    }

    /// One block of W samples ends: updates kappa_i and s_i^2 from the window (running mean
    /// over the first blocks, then exponential with `lam`; each input at most 9x the value).
    fn end_block(&mut self, lam: T, w: usize, lo_mean: T) {
        if !(self.included && self.pending.is_none() && self.n_u >= w / 2) {
            return;
        }
        self.blocks = self.blocks.saturating_add(1);
        let l = lam.max(count::<T>(self.blocks as usize).recip());
        let nine: T = lit(9.0);
        let n = count::<T>(self.n_u);
        let m = self.sum_u * self.sum_u / n;
        // a block whose mean already looks faulty (above the readmission bound) does not
        // teach kappa: a slow ramp is not absorbed
        if m <= lo_mean * self.kappa {
            self.kappa = (self.kappa + l * (m.min(nine * self.kappa) - self.kappa)).max(T::one());
        }
        let lv = (self.sum_u2 / n).ln();
        let floor = (T::one() + T::one()) / count::<T>(w);
        if lv.is_finite() {
            let d = (lv * lv).min(nine * self.lvar);
            self.lvar = (self.lvar + l * (d - self.lvar)).max(floor);
        }
    }

    /// Recomputes the window sums exactly (drops accumulated rounding).
    fn refresh(&mut self) {
        let (mut s, mut s2, mut n) = (T::zero(), T::zero(), 0usize);
        for &u in &self.u {
            if u.is_finite() {
                s = s + u;
                s2 = s2 + u * u;
                n += 1;
            }
        }
        self.sum_u = s;
        self.sum_u2 = s2;
        self.n_u = n;
    }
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
    /// `t_nu(p/2)^2` and `t_nu(p_r/2)^2` (the mean test's F(1, nu) bounds), nu = 1 ..= NU_MAX.
    thr_mean: [T; NU_MAX],
    lo_mean: [T; NU_MAX],
    /// `t_nu(p) / z(p)` and `t_nu(p_r) / z(p_r)`: the variance test's Student factors.
    fac_var: [T; NU_MAX],
    fac_lo: [T; NU_MAX],
    /// The effective degrees of freedom of the block averages, `(2 - lambda) / lambda`.
    nu_max: usize,
    thr_var: [T; W],
    lo_var: [T; W],
    cls_var: T,
    cls_z: T,
    saturation: T,
    events: [[[Option<FaultEvent>; 2]; 3]; S],
    /// The common motion disagreement D_a per axis (may dip below zero; D+ = max(D, 0)).
    motion: [T; 3],
    lam_motion: T,
    lam_share: T,
    /// The last two fused rates (NaN before), for |omega| and |d omega / dt|.
    last_rate: [[T; 3]; 2],
    /// This frame's bound on D_a: `(s |omega|)^2 + (tau |d omega / dt|)^2`.
    motion_cap: T,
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
            core::array::from_fn(|a| Channel::new(variances.get(i).map_or(T::one(), |v| v[a])))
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
            thr_mean: core::array::from_fn(|k| lit(sq(student_t_upper_quantile(k + 1, p / 2.0)))),
            lo_mean: core::array::from_fn(|k| lit(sq(student_t_upper_quantile(k + 1, pl / 2.0)))),
            fac_var: core::array::from_fn(|k| {
                lit(student_t_upper_quantile(k + 1, p) / normal_upper_quantile(p))
            }),
            fac_lo: core::array::from_fn(|k| {
                lit(student_t_upper_quantile(k + 1, pl) / normal_upper_quantile(pl))
            }),
            nu_max: {
                let lam = (W as f64 / (cfg.scale_time_s * cfg.rate_hz)).min(1.0);
                (((2.0 - lam) / lam) as usize).clamp(1, NU_MAX)
            },
            thr_var,
            lo_var,
            cls_var: lit(chi2_upper_quantile(W - 2, 1e-3) / (W - 2) as f64),
            cls_z: lit(normal_upper_quantile(0.5e-3)),
            saturation: lit(cfg.saturation_dps),
            events: [[[None; 2]; 3]; S],
            motion: [T::zero(); 3],
            lam_motion: lit(1.0 / (cfg.motion_time_s * cfg.rate_hz).max(1.0)),
            lam_share: lit(1.0 / (cfg.share_time_s * cfg.rate_hz).max(1.0)),
            last_rate: [[T::nan(); 3]; 2],
            motion_cap: T::zero(),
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
        self.motion_cap = self.motion_bound();
        let mut out = Fused {
            rate: [T::zero(); 3],
            variance: [T::infinity(); 3],
            used: [0; 3],
        };
        for a in 0..3 {
            self.axis(a, slot, rates, valid, &mut out);
        }
        self.last_rate = [self.last_rate[1], out.rate];
        self.head = (self.head + 1) % W;
        self.filled = (self.filled + 1).min(W);
        self.since_refresh += 1;
        if self.since_refresh >= W {
            self.since_refresh = 0;
            let lam: T = lit((W as f64 / (self.cfg.scale_time_s * self.cfg.rate_hz)).min(1.0));
            for c in self.ch[..self.n].iter_mut().flatten() {
                c.refresh();
                let lo = self.lo_mean[c.dof(self.nu_max).max(1) - 1];
                c.end_block(lam, W, lo);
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

    /// Sum of weights and weighted readings over the included sensors with a usable value
    /// in `slot`, leaving out `skip`.
    fn sums_at(&self, a: usize, slot: usize, skip: usize) -> (T, T) {
        let (mut sw, mut swy) = (T::zero(), T::zero());
        for (j, c) in self.ch[..self.n].iter().enumerate() {
            let c = &c[a];
            if j != skip && c.included && c.y[slot].is_finite() {
                let w = c.r_eff.recip();
                sw = sw + w;
                swy = swy + w * c.y[slot];
            }
        }
        (sw, swy)
    }

    /// Recomputes the residual windows of every sensor but `skip` on axis `a` against the
    /// current inclusion set and variances.
    fn recompute_axis(&mut self, a: usize, skip: usize) {
        let d = self.motion[a].max(T::zero()).min(self.motion_cap);
        for j in 0..self.n {
            if j == skip {
                continue;
            }
            for slot in 0..(self.filled + 1).min(W) {
                let (sw, swy) = self.sums_at(a, slot, j);
                let c = &self.ch[j][a];
                let y = c.y[slot];
                let (u, w) = if y.is_finite() && sw > T::zero() {
                    let sigma = (c.r_eff + sw.recip() + c.share * d).sqrt();
                    ((y - swy / sw) / sigma, sigma.recip())
                } else {
                    (T::nan(), T::nan())
                };
                self.ch[j][a].u[slot] = u;
                self.ch[j][a].w[slot] = w;
            }
            self.ch[j][a].refresh();
        }
    }

    fn gross(&self, c: &Channel<T, W>, ok: bool, sat: bool) -> Option<FaultKind> {
        if c.dead >= self.cfg.dead_samples {
            Some(FaultKind::Dead)
        } else if sat {
            Some(FaultKind::Saturation)
        } else if ok && c.run + 1 >= self.cfg.stuck_samples {
            Some(FaultKind::Stuck)
        } else {
            None
        }
    }

    fn axis(
        &mut self,
        a: usize,
        slot: usize,
        rates: &[[T; 3]],
        valid: &[[bool; 3]],
        out: &mut Fused<T>,
    ) {
        let n = self.n;
        let k = self.sample;
        let mut usable = [false; S];
        let mut gross = [None; S];
        // 1. raw checks
        for i in 0..n {
            let y = rates[i][a];
            let ok = valid[i][a] && y.is_finite();
            let c = &mut self.ch[i][a];
            c.dead = if ok { 0 } else { c.dead.saturating_add(1) };
            c.run = if ok && y == c.last_y {
                c.run.saturating_add(1)
            } else {
                0
            };
            if ok {
                c.last_y = y;
            }
            let sat = ok && y.abs() >= self.saturation;
            usable[i] = ok && !sat;
            gross[i] = self.gross(&self.ch[i][a], ok, sat);
        }
        // A frozen output is a fault only while some other sensor's output moves (identical
        // quantized readings on every sensor are the truth seen through a coarse quantizer).
        let moving = |j: usize| usable[j] && self.ch[j][a].run + 1 < self.cfg.stuck_samples;
        for i in 0..n {
            if gross[i] == Some(FaultKind::Stuck) && !(0..n).any(|j| j != i && moving(j)) {
                gross[i] = None;
            }
        }
        // 2. raw faults exclude at once
        for i in 0..n {
            if let Some(kind) = gross[i]
                && self.ch[i][a].included
            {
                let c = &mut self.ch[i][a];
                c.included = false;
                c.kind = Some(kind);
                c.excluded_at = k;
                c.pending = None;
                c.clean = 0;
                self.event(i, a, k, FaultAction::Excluded, kind);
                self.recompute_axis(a, i);
            }
        }
        // 3. the common motion disagreement, then the leave-one-out residuals, pushed into
        // the windows
        let d = self.update_motion(a, rates, &usable);
        let (mut sw, mut swy) = (T::zero(), T::zero());
        for i in 0..n {
            let c = &self.ch[i][a];
            if c.included && usable[i] {
                let w = c.r_eff.recip();
                sw = sw + w;
                swy = swy + w * rates[i][a];
            }
        }
        for i in 0..n {
            let y = rates[i][a];
            let c = &mut self.ch[i][a];
            let wi = if c.included && usable[i] {
                c.r_eff.recip()
            } else {
                T::zero()
            };
            let sw_o = sw - wi;
            let (mut u, mut w_inv) = (T::nan(), T::nan());
            if usable[i] && sw_o > T::zero() && sw_o.is_finite() {
                let r = y - (swy - wi * y) / sw_o;
                let r_o = sw_o.recip();
                let sigma = (c.r_eff + r_o + c.share * d).sqrt();
                u = r / sigma;
                w_inv = sigma.recip();
                if gross[i].is_none() && u.is_finite() {
                    c.blk_n += 1;
                    c.blk_s = c.blk_s + r;
                    c.blk_s2 = c.blk_s2 + r * r;
                    c.blk_ro = c.blk_ro + r_o + c.share * d;
                    c.blk_d = c.blk_d + d;
                    c.blk_r = c.blk_r + c.r_eff + r_o;
                }
            }
            c.put(slot, if usable[i] { y } else { T::nan() }, u, w_inv);
            if let Some(p) = c.pending.as_mut() {
                p.push(u, w_inv);
            }
        }
        // 4. statistical tests: exclude at most the worst included sensor
        let half = W / 2;
        if self.filled + 1 >= W {
            let mut worst: Option<(usize, T)> = None;
            let mut n_in = 0usize;
            for i in 0..n {
                let c = &self.ch[i][a];
                if !c.included {
                    continue;
                }
                n_in += 1;
                let dof = c.dof(self.nu_max);
                if c.n_u < half || dof == 0 {
                    continue;
                }
                let nu = c.n_u;
                let ratio = (c.t_mean() / self.thr_mean[dof - 1])
                    .max(c.var_ratio(self.thr_var[nu - 1], self.fac_var[dof - 1]));
                self.ch[i][a].alarm = ratio > T::one();
                if ratio > T::one() && worst.is_none_or(|(_, r)| ratio > r) {
                    worst = Some((i, ratio));
                }
            }
            if worst.is_some() {
                self.isolate(a, n_in, &gross, &usable);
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
            let dof = c.dof(self.nu_max);
            let clean = gross[i].is_none()
                && usable[i]
                && nu >= half
                && dof > 0
                && c.t_mean() < self.lo_mean[dof - 1]
                && c.var_ratio(self.lo_var[nu - 1], self.fac_lo[dof - 1]) < T::one();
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
                    let w = c.r_eff.recip();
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
            // the share, while the motion term dominates the block:
            // c_i <- c_i + lambda W (min((var - mean(R_i + R_-i)) / mean D+, 9 c_i + 1) - c_i)
            if c.included && c.pending.is_none() && c.blk_d > c.blk_r {
                let nine: T = lit(9.0);
                let x = ((var - c.blk_r / m) / (c.blk_d / m)).min(nine * c.share + T::one());
                let l = (self.lam_share * count::<T>(W)).min(T::one());
                let (s_lo, s_hi): (T, T) = (lit(SHARE_MIN), lit(SHARE_MAX));
                c.share = (c.share + l * (x - c.share)).max(s_lo).min(s_hi);
            }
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
            c.blk_d = T::zero();
            c.blk_r = T::zero();
        }
    }

    /// The bound on the motion disagreement from the last two fused rates:
    /// `D_max = (s |omega|)^2 + (tau f_s |omega_{k-1} - omega_{k-2}|)^2` (s = scale residue,
    /// tau = stamp error; 0 before two fused frames).
    fn motion_bound(&self) -> T {
        let (s, tau): (T, T) = (lit(self.cfg.scale_residue), lit(self.cfg.stamp_error_s));
        let fs: T = lit(self.cfg.rate_hz);
        let (mut w2, mut d2) = (T::zero(), T::zero());
        for a in 0..3 {
            let (p, q) = (self.last_rate[0][a], self.last_rate[1][a]);
            if p.is_finite() && q.is_finite() {
                w2 = w2 + q * q;
                d2 = d2 + (q - p) * (q - p) * fs * fs;
            }
        }
        s * s * w2 + tau * tau * d2
    }

    /// Updates the common motion disagreement D_a of axis `a` from the included, usable
    /// readings of this frame (at least 3 of them; otherwise D_a is kept) and returns D+:
    /// `D_a <- D_a + lambda (b_m MAD^2 / Phi^-1(3/4)^2 - mean R_i - D_a)`.
    fn update_motion(&mut self, a: usize, rates: &[[T; 3]], usable: &[bool; S]) -> T {
        let mut v = [T::zero(); S];
        let (mut m, mut r_sum) = (0usize, T::zero());
        for i in 0..self.n {
            let c = &self.ch[i][a];
            if c.included && usable[i] && !c.alarm {
                v[m] = rates[i][a];
                r_sum = r_sum + c.r_eff;
                m += 1;
            }
        }
        if m >= 3 {
            let v = &mut v[..m];
            let med = median(v);
            for x in v.iter_mut() {
                *x = (*x - med).abs();
            }
            let mad = median(v) / lit(MAD_NORMAL);
            let d_hat = lit::<T>(mad_consistency(m)) * mad * mad - r_sum / count::<T>(m);
            // a rise is followed 5x slower than a fall: a fault that spreads the sensors at
            // once is detected before it can inflate D_a, while vibration builds up over a
            // fraction of a second
            let lam = if d_hat > self.motion[a] {
                self.lam_motion / lit(5.0)
            } else {
                self.lam_motion
            };
            self.motion[a] = self.motion[a] + lam * (d_hat - self.motion[a]);
        }
        self.motion[a].max(T::zero()).min(self.motion_cap)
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
        let d = self.motion[a].max(T::zero()).min(self.motion_cap);
        let (mut c, mut dof) = (T::zero(), 0usize);
        for slot in 0..(self.filled + 1).min(W) {
            let (mut sw, mut swy, mut m) = (T::zero(), T::zero(), 0usize);
            for j in 0..self.n {
                let ch = &self.ch[j][a];
                if mask & (1 << j) != 0 && ch.y[slot].is_finite() {
                    let w = ch.r_eff.recip();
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
                    let e = ch.y[slot] - z;
                    c = c + e * e / (ch.r_eff + ch.share * d);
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

    /// An included sensor of axis `a` alarms: exclude the one whose removal leaves the most
    /// consistent set (solution separation). At [`FaultConfig::min_included`] instead try to
    /// swap an included sensor for a statistically excluded one when that at least halves the
    /// set's inconsistency (a healthy sensor excluded while two sensors failed at once).
    fn isolate(
        &mut self,
        a: usize,
        n_in: usize,
        gross: &[Option<FaultKind>; S],
        usable: &[bool; S],
    ) {
        let k = self.sample;
        let inc = self.included_mask(a);
        let mut best: Option<(usize, Option<usize>, T)> = None;
        if n_in > self.cfg.min_included {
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
        self.recompute_axis(a, if swap_in.is_some() { usize::MAX } else { i });
    }

    /// Burst, ramp, step or transient for sensor `i` on axis `a` (newest residual in `slot`).
    /// The variance ratio v comes from the line through the last W residuals, all taken after
    /// the exclusion and recomputed against the final inclusion set (so a second sensor that
    /// failed at the same time does not inflate it); the mean and the slope come from the line
    /// through every residual since the exclusion (`p`), whose longer span resolves slow ramps.
    fn classify(&self, p: &Classifier<T>, i: usize, a: usize, slot: usize) -> FaultKind {
        let c = &self.ch[i][a];
        let two = T::one() + T::one();
        let mut q = Classifier::<T>::new(0);
        for k in 0..W {
            let s = (slot + 1 + k) % W;
            q.push(c.u[s], c.w[s]);
        }
        if q.n < count::<T>(8) || p.n < count::<T>(8) {
            return FaultKind::Transient;
        }
        // the variance ratio against its chi2(W-2)/(W-2) bound, in the log domain widened by
        // the sensor's learned spread sigma_l (1 for white Gaussian residuals)
        let v = q.line().v;
        let spread = (c.lvar * count::<T>(W - 2) / two).sqrt();
        if v.ln() > self.cls_var.ln() * spread {
            return FaultKind::Burst;
        }
        let l = p.line();
        let v = v.max(lit(1e-24));
        // the whole-span line's variances, rescaled to the short window's residual variance
        let (se_b, se_l) = (
            (l.var_slope / l.v.max(lit(1e-24)) * v).sqrt(),
            (l.var_level / l.v.max(lit(1e-24)) * v).sqrt(),
        );
        if l.slope.abs() > self.cls_z * se_b && l.slope * l.level > T::zero() {
            return FaultKind::Ramp;
        }
        if l.level.abs() > self.cls_z * se_l {
            return FaultKind::Step;
        }
        FaultKind::Transient
    }
}

fn sq(x: f64) -> f64 {
    x * x
}

/// The largest degrees of freedom of the learned test scales (the Student tables' length).
const NU_MAX: usize = 32;
/// `Phi^-1(3/4)`: the MAD of the standard normal.
const MAD_NORMAL: f64 = 0.674_489_750_196_081_7;
/// The bounds of a sensor's share c_i of the common motion disagreement.
const SHARE_MIN: f64 = 0.1;
const SHARE_MAX: f64 = 100.0;

/// `b_m = 1 / E[(MAD / Phi^-1(3/4))^2]` for m standard normal values (MAD about their
/// median): makes the mean of the squared scaled MAD unbiased. Monte-Carlo, 4e5 draws per m
/// (2 .. 16); `1 + 0.4 / m` above.
fn mad_consistency(m: usize) -> f64 {
    const B: [f64; 15] = [
        0.909, 1.317, 1.393, 1.104, 1.153, 1.055, 1.086, 1.035, 1.057, 1.027, 1.040, 1.021, 1.032,
        1.017, 1.025,
    ];
    match m {
        0 | 1 => 1.0,
        2..=16 => B[m - 2],
        _ => 1.0 + 0.4 / m as f64,
    }
}

/// The median of `v` (sorted in place; insertion sort, `v` holds at most a few dozen values).
fn median<T: Real>(v: &mut [T]) -> T {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
    let m = v.len();
    if m % 2 == 1 {
        v[m / 2]
    } else {
        (v[m / 2 - 1] + v[m / 2]) / (T::one() + T::one())
    }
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
