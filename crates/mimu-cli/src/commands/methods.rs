//! The `--kalman-*` options of `fuse` and `compare`; the methods are [`mimu::methods`].
pub use mimu::methods::*;

/// Tuning of the Kalman baseline beyond what the calibration gives (R from ARW, bias walk from
/// RRW, bias prior from the calibration's standard error).
#[derive(Debug, Clone, clap::Args)]
pub struct KalmanArgs {
    /// Kalman: equal correlation rho between the IMUs' white noise, R_ij = rho N_i N_j fs.
    #[arg(long, default_value_t = 0.0)]
    pub correlation: f64,
    /// Kalman: density of the body-rate random walk, gyro unit/s/sqrt(s) (default: matched to
    /// --horizon, i.e. the noise power gain 1/N of the N-sample moving average).
    #[arg(long)]
    pub kalman_rate_walk: Option<f64>,
    /// Kalman: model the body rate as first-order Markov with this correlation time, s.
    #[arg(long, requires = "kalman_rate_std")]
    pub kalman_markov_tau_s: Option<f64>,
    /// Kalman: stationary std of the Markov body rate, gyro unit.
    #[arg(long, requires = "kalman_markov_tau_s")]
    pub kalman_rate_std: Option<f64>,
    /// Kalman: constrain the residual biases to sum to zero (their common mode is not
    /// observable; without this, part of every rate change can settle in it).
    #[arg(long)]
    pub kalman_zero_mean_bias: bool,
}

impl KalmanArgs {
    /// The library's tuning from the options.
    pub fn tuning(&self) -> KalmanTuning {
        KalmanTuning {
            correlation: self.correlation,
            kalman_rate_walk: self.kalman_rate_walk,
            kalman_markov_tau_s: self.kalman_markov_tau_s,
            kalman_rate_std: self.kalman_rate_std,
            kalman_zero_mean_bias: self.kalman_zero_mean_bias,
        }
    }
}
