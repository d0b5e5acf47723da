//! [`AccelArrayFuser`]: bias removal, rotation into the body frame, lever-arm compensation with
//! the fused gyro, then inverse-variance fusion per axis (eqs 8-9).
use crate::fault::FaultError;
use crate::frame::Rotation;
use crate::fuse::{DiagonalFuser, FuseError, check_len};
use crate::real::{Real, lit};

use super::{RampDerivative, lever_arm};

/// One accelerometer of the array.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelSensor<T> {
    /// Position relative to the reference point O, body frame, m.
    pub position_m: [T; 3],
    /// Rotation sensor -> body.
    pub rotation: Rotation<T>,
    /// Bias per sensor axis, m/s^2 (subtracted first).
    pub bias_m_s2: [T; 3],
    /// Per-sample variance per body axis, (m/s^2)^2: VRW^2 fs with VRW in m/s/sqrt(s).
    pub variance_m2_s4: [T; 3],
}

/// One fused accelerometer sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelFused<T> {
    /// The specific force at the reference point O, body frame, m/s^2 (at the sensors'
    /// weighted centroid when compensation is off).
    pub specific_force_m_s2: [T; 3],
    /// Its variance R_t per axis, (m/s^2)^2 (accelerometer noise only).
    pub variance_m2_s4: [T; 3],
    /// Sensors used per axis.
    pub used: [usize; 3],
    /// The angular acceleration used, rad/s^2.
    pub omega_dot_rad_s2: [T; 3],
}

/// Accelerometer-array fuser for up to `S` sensors, domega/dt over up to `N` gyro samples.
///
/// # Examples
/// ```
/// use mimu_core::accel::{AccelArrayFuser, AccelSensor};
/// use mimu_core::frame::Rotation;
/// let s = |x: f64| AccelSensor { position_m: [x, 0.0, 0.0], rotation: Rotation::identity(),
///     bias_m_s2: [0.0; 3], variance_m2_s4: [1e-3; 3] };
/// let mut f = AccelArrayFuser::<f64, 4, 8>::new(&[s(0.05), s(0.10)], 5, 200.0, true).unwrap();
/// // turntable at 2 rad/s about z: each sensor sees g on z and -|w|^2 x on x
/// let w_dps = [0.0, 0.0, 2.0f64.to_degrees()];
/// let y = [[-0.2, 0.0, 9.81], [-0.4, 0.0, 9.81]];
/// let mut out = None;
/// for _ in 0..10 { out = Some(f.process_frame(&y, &[[true; 3]; 2], w_dps).unwrap()); }
/// let o = out.unwrap();
/// assert!(o.specific_force_m_s2[0].abs() < 1e-12 && (o.specific_force_m_s2[2] - 9.81).abs() < 1e-12);
/// assert!(f.compensated(0)[0].abs() < 1e-12 && f.compensated(1)[0].abs() < 1e-12);
/// ```
#[derive(Clone, Debug)]
pub struct AccelArrayFuser<T, const S: usize, const N: usize> {
    sensors: [AccelSensor<T>; S],
    n: usize,
    fuser: DiagonalFuser<T, S>,
    deriv: [RampDerivative<T, N>; 3],
    compensate: bool,
    body: [[T; 3]; S],
    body_valid: [[bool; 3]; S],
}

impl<T: Real, const S: usize, const N: usize> AccelArrayFuser<T, S, N> {
    /// A fuser for `sensors` (1..=S), domega/dt from the ramp slope over `derivative_horizon`
    /// (2..=N) gyro samples at `rate_hz`; `compensate = false` fuses the raw body-frame
    /// readings (the weighted centroid's specific force).
    pub fn new(
        sensors: &[AccelSensor<T>],
        derivative_horizon: usize,
        rate_hz: T,
        compensate: bool,
    ) -> Result<Self, FaultError> {
        let n = sensors.len();
        if n > S {
            return Err(FuseError::TooManySensors {
                n_sensors: n,
                capacity: S,
            }
            .into());
        }
        let mut var = [[T::one(); 3]; S];
        for (v, s) in var.iter_mut().zip(sensors) {
            *v = s.variance_m2_s4;
        }
        let fuser = DiagonalFuser::new(&var[..n])?;
        if sensors.iter().any(|s| {
            s.position_m
                .iter()
                .chain(&s.bias_m_s2)
                .any(|x| !x.is_finite())
        }) {
            return Err(FaultError::InvalidConfig {
                field: "position_m / bias_m_s2",
            });
        }
        let d = RampDerivative::new(derivative_horizon, rate_hz).map_err(|_| {
            FaultError::InvalidConfig {
                field: "derivative_horizon / rate_hz",
            }
        })?;
        let zero = AccelSensor {
            position_m: [T::zero(); 3],
            rotation: Rotation::identity(),
            bias_m_s2: [T::zero(); 3],
            variance_m2_s4: [T::one(); 3],
        };
        let mut all = [zero; S];
        all[..n].copy_from_slice(sensors);
        Ok(Self {
            sensors: all,
            n,
            fuser,
            deriv: [d.clone(), d.clone(), d],
            compensate,
            body: [[T::zero(); 3]; S],
            body_valid: [[false; 3]; S],
        })
    }

    /// The number of sensors.
    pub fn n_sensors(&self) -> usize {
        self.n
    }

    /// Sensor `i`'s last body-frame specific force (compensated to O if compensation is on),
    /// m/s^2; zeros out of range.
    pub fn compensated(&self, i: usize) -> [T; 3] {
        if i < self.n {
            self.body[i]
        } else {
            [T::zero(); 3]
        }
    }

    /// Sensor `i`'s last validity per body axis.
    pub fn compensated_valid(&self, i: usize) -> [bool; 3] {
        if i < self.n {
            self.body_valid[i]
        } else {
            [false; 3]
        }
    }

    /// One frame: `accel_m_s2[i]` sensor i's raw specific force (sensor frame, m/s^2), `valid[i]`
    /// its mask, `omega_dps` the fused gyro rate of the same instant (body frame, deg/s).
    ///
    /// domega/dt is the causal ramp slope over the last `derivative_horizon` rates, which
    /// estimates it (N - 1) / 2 samples back (a lag of (N - 1) / (2 fs)); to compensate without
    /// that lag, estimate domega/dt centred on the frame and call
    /// [`AccelArrayFuser::process_frame_with`].
    pub fn process_frame(
        &mut self,
        accel_m_s2: &[[T; 3]],
        valid: &[[bool; 3]],
        omega_dps: [T; 3],
    ) -> Result<AccelFused<T>, FuseError> {
        let d2r: T = lit(core::f64::consts::PI / 180.0);
        let mut wdot = [T::zero(); 3];
        for a in 0..3 {
            let x = omega_dps[a] * d2r;
            wdot[a] = self.deriv[a].push(if x.is_finite() { x } else { T::zero() });
        }
        self.process_frame_with(accel_m_s2, valid, omega_dps, wdot)
    }

    /// One frame with the angular acceleration given (`omega_dot_rad_s2`, body frame, rad/s^2,
    /// of the same instant as `omega_dps`): the compensation and fusion of
    /// [`AccelArrayFuser::process_frame`] without its own derivative.
    pub fn process_frame_with(
        &mut self,
        accel_m_s2: &[[T; 3]],
        valid: &[[bool; 3]],
        omega_dps: [T; 3],
        omega_dot_rad_s2: [T; 3],
    ) -> Result<AccelFused<T>, FuseError> {
        check_len("accel", self.n, accel_m_s2.len())?;
        check_len("valid", self.n, valid.len())?;
        let d2r: T = lit(core::f64::consts::PI / 180.0);
        let w = omega_dps.map(|x| x * d2r);
        let wdot = omega_dot_rad_s2;
        for i in 0..self.n {
            let s = &self.sensors[i];
            let y = accel_m_s2[i];
            let f = s.rotation.apply([
                y[0] - s.bias_m_s2[0],
                y[1] - s.bias_m_s2[1],
                y[2] - s.bias_m_s2[2],
            ]);
            let m = s.rotation.matrix();
            let l = if self.compensate {
                lever_arm(w, wdot, s.position_m)
            } else {
                [T::zero(); 3]
            };
            for a in 0..3 {
                self.body[i][a] = f[a] - l[a];
                self.body_valid[i][a] = (0..3)
                    .all(|k| m[a][k] == T::zero() || (valid[i][k] && y[k].is_finite()))
                    && l[a].is_finite();
            }
        }
        let f = self
            .fuser
            .fuse(&self.body[..self.n], &self.body_valid[..self.n])?;
        Ok(AccelFused {
            specific_force_m_s2: f.rate,
            variance_m2_s4: f.variance,
            used: f.used,
            omega_dot_rad_s2: wdot,
        })
    }
}
