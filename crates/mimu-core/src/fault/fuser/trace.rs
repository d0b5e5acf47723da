//! What the detector computed for one sensor axis in the last frame, for a user who wants to
//! see why a sensor was or was not excluded (`mimu fuse --fault-trace`): the leave-one-out
//! residual, the variance test and each mean window's location, standard error, disagreement
//! terms and statistic, all as of the end of the frame (the module docs of [`crate::fault`]
//! give the equations).
use super::{FaultTolerantFuser, MEAN_WINDOWS};
use crate::real::{Real, to_f64};

/// One mean window (W, W/2 or W/4) of a sensor axis as of the end of a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowTrace {
    /// The weighted window mean of the residuals `m` \[input unit\] (NaN without residuals).
    pub mean: f64,
    /// Its standard error for white residuals, `sqrt(1 / sum q'^2)` \[input unit\].
    pub std_error: f64,
    /// The common disagreement of window means as the test of this sensor weighs it,
    /// `sqrt(c E_w)` \[input unit\] (from 5 window means on, without this sensor's own;
    /// [`crate::fault::FaultConfig::window_common_weight`]).
    pub common: f64,
    /// The sensor's own learnt disagreement of window means, `sqrt(O_i)` \[input unit\].
    pub own: f64,
    /// The mean statistic over its alarm threshold, `T_mean / chi2_1(p_fa / 3)`: the window
    /// alarms above 1.
    pub ratio: f64,
}

/// One sensor axis as the detector saw it in the last frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelTrace {
    /// Whether the sensor axis is in the fusion.
    pub included: bool,
    /// The leave-one-out residual `r` of this frame \[input unit\] (NaN without one).
    pub residual: f64,
    /// The variance test over its threshold, `sum u^2 / chi2_n(p_fa)` over the window's n
    /// residuals (NaN without any): alarms above 1.
    pub variance_ratio: f64,
    /// The mean windows W, W/2 and W/4.
    pub windows: [WindowTrace; MEAN_WINDOWS],
}

impl<T: Real, const S: usize, const W: usize> FaultTolerantFuser<T, S, W> {
    /// The detector's view of sensor `sensor`, axis `axis` after the last frame (`None` out
    /// of range or before the first frame). A test alarms only with at least half a window
    /// of residuals; the ratios are given from the first.
    ///
    /// # Examples
    /// ```
    /// use mimu_core::fault::{FaultConfig, FaultTolerantFuser};
    /// let mut ft = FaultTolerantFuser::<f64, 4, 32>::new(&[[1e-4; 3]; 4], FaultConfig::new(100.0)).unwrap();
    /// assert!(ft.trace(0, 0).is_none()); // no frame yet
    /// for k in 0..200 {
    ///     let e = [0.01, -0.01, 0.005, -0.005].map(|v| v * if k % 2 == 0 { 1.0 } else { -1.0 });
    ///     // sensor 2 reads 0.5 too high on x from frame 100 on
    ///     let step = if k >= 100 { 0.5 } else { 0.0 };
    ///     let y: Vec<[f64; 3]> = (0..4).map(|i| [e[i] + if i == 2 { step } else { 0.0 }, 0.0, 0.0]).collect();
    ///     ft.process_frame(&y, &[[true; 3]; 4]).unwrap();
    ///     let t = ft.trace(2, 0).unwrap();
    ///     if k == 99 {
    ///         assert!(t.included && t.windows.iter().all(|w| w.ratio < 1.0));
    ///     }
    ///     if !t.included {
    ///         // excluded in this frame: a statistic over its threshold, the residual the step
    ///         assert!(k >= 100 && (t.windows.iter().any(|w| w.ratio > 1.0) || t.variance_ratio > 1.0));
    ///         assert!((t.residual - 0.5).abs() < 0.05, "{t:?}");
    ///         return;
    ///     }
    /// }
    /// panic!("never excluded");
    /// ```
    pub fn trace(&self, sensor: usize, axis: usize) -> Option<ChannelTrace> {
        if sensor >= self.n || axis >= 3 || self.sample == 0 {
            return None;
        }
        let c = &self.ch[sensor][axis];
        let newest = (self.head + W - 1) % W;
        let windows = core::array::from_fn(|j| {
            let w = &c.mw[j];
            let e_w = self.e_w(j, axis, sensor);
            WindowTrace {
                mean: to_f64(w.mean()),
                std_error: to_f64(w.sq.recip().sqrt()),
                common: to_f64(e_w.sqrt()),
                own: to_f64(w.own.sqrt()),
                ratio: to_f64(w.t(e_w) / self.thr_mean),
            }
        });
        Some(ChannelTrace {
            included: c.included,
            residual: to_f64(c.r(newest)),
            variance_ratio: to_f64(self.variance_ratio(c)),
            windows,
        })
    }
}
