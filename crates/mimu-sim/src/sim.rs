//! The array simulator: frames of every sensor's three gyro axes, generated one block at a time.
//!
//! For sensor `i` at frame `k` (nominal time `t_k = k / fs`) the simulator
//! 1. evaluates the true body rate at the sensor's own sampling time `t_k + skew_i`,
//! 2. maps it through the mounting rotation, misalignment and scale factor
//!    ([`crate::geometry::sensor_matrix`]),
//! 3. adds the channel noise of every axis ([`crate::noise::ChannelNoise`]), whose white part is
//!    `sigma_i sum_j L_ij z_j` with `L` the Cholesky factor of the configured correlation matrix and
//!    `z_j` the unit white stream of sensor `j` (so `Cov(v_i, v_j) = rho_ij sigma_i sigma_j`),
//! 4. saturates and quantizes ([`crate::digitize::Digitizer`]).
//!
//! With a filter stage ([`crate::lowpass`]) steps 1-3 run at the internal rate `f_int = D fs`:
//! frame `k` is the filtered value of internal sample `k D` (time `t_k`), after the internal
//! samples at `t_k - (D - 1 - j) / f_int`, `j = 0 .. D - 1` (frame 0: only `t_0`; the filter
//! starts in the steady state of its first input). The internal white noise is divided by the
//! filter's aliasing gain `g` so that the output's ARW is the configured one; the truth is the
//! body rate at `t_k`, so the filter's delay shows as an error, as on a real sensor.
//!
//! Every random number is a pure function of (seed, channel, sample index) ([`crate::rng`]), and
//! each sensor's state is advanced only by its own samples, so [`ArraySimulator::fill_block`] gives
//! the same values on any number of threads, and the same as [`ArraySimulator::next_frame`].
//!
//! # Examples
//! ```
//! use mimu_sim::{ArrayConfig, ArraySimulator, ProfileSpec};
//! let cfg = ArrayConfig::paper();
//! let mut sim = ArraySimulator::new(&cfg, &ProfileSpec::Static, 1.0, 7).unwrap();
//! assert_eq!(sim.frame_count(), 200);
//! let f = sim.next_frame().unwrap().unwrap();
//! assert_eq!(f.gyro_dps.len(), 4);
//! // Quantized to the MPU9150's LSB of 1/16.4 deg/s.
//! let c = f.gyro_dps[0][0] * 16.4;
//! assert!((c - c.round()).abs() < 1e-9);
//! ```
use crate::config::ArrayConfig;
use crate::digitize::Digitizer;
use crate::error::SimError;
use crate::geometry::{Mat3, cholesky, mat_vec, sensor_matrix};
use crate::lowpass::Filter;
use crate::noise::{ChannelNoise, white_stream};
use crate::profile::{Motion, ProfileSpec};
use crate::rng::NormalStream;

/// One frame of the array.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Frame number, from 0.
    pub index: u64,
    /// Nominal time, s.
    pub t_s: f64,
    /// The true body rate at `t_s`, deg/s.
    pub truth_dps: [f64; 3],
    /// Each sensor's output (sensor frame), deg/s.
    pub gyro_dps: Vec<[f64; 3]>,
}

/// A block of consecutive frames, stored frame-major.
#[derive(Debug, Clone, Default)]
pub struct Block {
    /// Number of sensors per frame.
    pub n_imus: usize,
    /// Index of the first frame.
    pub first_index: u64,
    /// Nominal times, s.
    pub t_s: Vec<f64>,
    /// True body rates at `t_s`, deg/s.
    pub truth_dps: Vec<[f64; 3]>,
    /// Sensor outputs, deg/s: frame `f`, sensor `i` at `f * n_imus + i`.
    pub gyro_dps: Vec<[f64; 3]>,
}

impl Block {
    /// Number of frames in the block.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Whether the block holds no frame.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// The output of sensor `imu` in frame `frame` of the block, deg/s.
    pub fn gyro(&self, frame: usize, imu: usize) -> [f64; 3] {
        self.gyro_dps[frame * self.n_imus + imu]
    }
}

/// The channel number of axis `axis` of sensor `imu` (for [`crate::noise::ChannelNoise`] streams).
pub fn channel_id(imu: usize, axis: usize) -> u64 {
    (imu * 3 + axis) as u64
}

/// The state of one simulated sensor.
#[derive(Debug, Clone)]
struct SensorSim {
    matrix: Mat3,
    skew_s: f64,
    digitizer: Digitizer,
    channels: [ChannelNoise; 3],
    /// Per axis: (L_ij, unit white stream of sensor j).
    white: [Vec<(f64, NormalStream)>; 3],
    /// Per axis: the low-pass filter, and whether it has seen its first sample.
    filter: Option<([Filter; 3], bool)>,
    saturated_samples: u64,
}

impl SensorSim {
    /// The analog rate of every axis at one (internal) sample: signal plus noise.
    #[inline]
    fn sense(&mut self, body_rate_dps: [f64; 3]) -> [f64; 3] {
        let w = mat_vec(&self.matrix, body_rate_dps);
        std::array::from_fn(|a| {
            let z: f64 = self.white[a]
                .iter_mut()
                .map(|(c, s)| *c * s.next_normal())
                .sum();
            w[a] + self.channels[a].next_with_white(z)
        })
    }

    /// One output frame from the body rates at its internal samples (one without a filter).
    #[inline]
    fn step(&mut self, body_rates_dps: &[[f64; 3]]) -> [f64; 3] {
        let mut r = [0.0; 3];
        for &w in body_rates_dps {
            r = self.sense(w);
            if let Some((filters, started)) = &mut self.filter {
                for a in 0..3 {
                    if !*started {
                        filters[a].reset_to(r[a]);
                    }
                    r[a] = filters[a].step(r[a]);
                }
                *started = true;
            }
        }
        let mut sat = false;
        let y = r.map(|v| {
            let (v, s) = self.digitizer.apply(v);
            sat |= s;
            v
        });
        self.saturated_samples += u64::from(sat);
        y
    }
}

/// A seeded, streaming simulation of an array of gyros following a motion profile.
#[derive(Debug)]
pub struct ArraySimulator {
    rate_hz: f64,
    seed: u64,
    motion: Motion,
    sensors: Vec<SensorSim>,
    /// Sensor indices sorted by skew, so a streamed truth file is read forward.
    by_skew: Vec<usize>,
    next_index: u64,
    frame_count: u64,
    /// Internal samples per frame (1 without a filter stage).
    decimation: usize,
    internal_rate_hz: f64,
}

impl ArraySimulator {
    /// A simulation of `duration_s` seconds of `config` following `profile`, under `seed`.
    pub fn new(
        config: &ArrayConfig,
        profile: &ProfileSpec,
        duration_s: f64,
        seed: u64,
    ) -> Result<Self, SimError> {
        config.validate()?;
        if !(duration_s.is_finite() && duration_s > 0.0) {
            return Err(SimError::param(
                "duration_s",
                format!("{duration_s} s is not a positive duration"),
            ));
        }
        let frame_count = (duration_s * config.rate_hz).round() as u64;
        if frame_count == 0 {
            return Err(SimError::param(
                "duration_s",
                format!("{duration_s} s is shorter than one sample"),
            ));
        }
        let motion = profile.motion()?;
        let n = config.imu.len();
        let l = match &config.correlation {
            Some(c) => cholesky(c, "correlation")?,
            None => (0..n)
                .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
                .collect(),
        };
        let (decimation, white_gain) = match &config.filter {
            Some(f) => (f.decimation(config.rate_hz)?, f.white_gain(config.rate_hz)?),
            None => (1, 1.0),
        };
        let internal_rate_hz = config.rate_hz * decimation as f64;
        let mut sensors = Vec::with_capacity(n);
        for (i, imu) in config.imu.iter().enumerate() {
            let mut channels = Vec::with_capacity(3);
            for a in 0..3 {
                let mut p = imu.axis_noise(a);
                // the output's white level is the internal one times the filter's gain g
                p.arw_deg_per_sqrt_s /= white_gain;
                channels.push(ChannelNoise::new(
                    &p,
                    &config.flicker,
                    internal_rate_hz,
                    seed,
                    channel_id(i, a),
                )?);
            }
            let filter = match &config.filter {
                Some(f) => Some(([f.filter()?, f.filter()?, f.filter()?], false)),
                None => None,
            };
            let white = [0, 1, 2].map(|a| {
                (0..=i)
                    .filter(|&j| l[i][j] != 0.0)
                    .map(|j| {
                        (
                            l[i][j],
                            NormalStream::new(seed, white_stream(channel_id(j, a))),
                        )
                    })
                    .collect()
            });
            sensors.push(SensorSim {
                matrix: sensor_matrix(
                    &imu.rotation_sensor_to_body(),
                    imu.scale_factor,
                    imu.misalignment_rad,
                ),
                skew_s: imu.skew_s,
                digitizer: config.digitizer,
                channels: channels.try_into().expect("three axes"),
                white,
                filter,
                saturated_samples: 0,
            });
        }
        let mut by_skew: Vec<usize> = (0..n).collect();
        by_skew.sort_by(|&a, &b| config.imu[a].skew_s.total_cmp(&config.imu[b].skew_s));
        Ok(ArraySimulator {
            rate_hz: config.rate_hz,
            seed,
            motion,
            sensors,
            by_skew,
            next_index: 0,
            frame_count,
            decimation,
            internal_rate_hz,
        })
    }

    /// Sample rate, Hz.
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Number of sensors.
    pub fn imu_count(&self) -> usize {
        self.sensors.len()
    }

    /// Total number of frames the simulation produces.
    pub fn frame_count(&self) -> u64 {
        self.frame_count
    }

    /// Frames not produced yet.
    pub fn remaining(&self) -> u64 {
        self.frame_count - self.next_index
    }

    /// How many samples of sensor `imu` saturated so far (any axis).
    pub fn saturated_samples(&self, imu: usize) -> u64 {
        self.sensors[imu].saturated_samples
    }

    /// The noise state of axis `axis` of sensor `imu` (its current bias terms).
    pub fn channel(&self, imu: usize, axis: usize) -> &ChannelNoise {
        &self.sensors[imu].channels[axis]
    }

    fn time_s(&self, index: u64) -> f64 {
        index as f64 / self.rate_hz
    }

    /// The first internal sample of frame `index` that is simulated (frame 0 has only its last).
    fn first_sub(&self, index: u64) -> usize {
        if index == 0 { self.decimation - 1 } else { 0 }
    }

    /// The true body rates of frame `index`: at the nominal time (returned), and at each sensor's
    /// sampling time of each internal sample `j` into `per_sensor[i * D + j]`.
    fn frame_truth(
        &mut self,
        index: u64,
        per_sensor: &mut [[f64; 3]],
    ) -> Result<[f64; 3], SimError> {
        let d = self.decimation;
        let mut at = vec![[0.0; 3]; self.sensors.len()];
        let mut nominal = [0.0; 3];
        for j in self.first_sub(index)..d {
            let t = self.time_s(index) - (d - 1 - j) as f64 / self.internal_rate_hz;
            nominal = self.truth_at(t, &mut at)?;
            for (i, w) in at.iter().enumerate() {
                per_sensor[i * d + j] = *w;
            }
        }
        Ok(nominal)
    }

    /// The true body rates at time `t`: nominal (returned), and at each sensor's sampling time.
    fn truth_at(&mut self, t: f64, per_sensor: &mut [[f64; 3]]) -> Result<[f64; 3], SimError> {
        let mut nominal = None;
        for &i in &self.by_skew {
            let skew = self.sensors[i].skew_s;
            if nominal.is_none() && skew >= 0.0 {
                nominal = Some(self.motion.rate_dps(t)?);
            }
            per_sensor[i] = if skew == 0.0 {
                nominal.unwrap_or([0.0; 3])
            } else {
                self.motion.rate_dps(t + skew)?
            };
        }
        match nominal {
            Some(w) => Ok(w),
            // Every sensor samples early: the nominal time comes last.
            None => self.motion.rate_dps(t),
        }
    }

    /// The next frame, or `None` at the end of the simulation.
    pub fn next_frame(&mut self) -> Option<Result<Frame, SimError>> {
        if self.next_index >= self.frame_count {
            return None;
        }
        let index = self.next_index;
        let d = self.decimation;
        let mut rates = vec![[0.0; 3]; self.sensors.len() * d];
        let truth = match self.frame_truth(index, &mut rates) {
            Ok(t) => t,
            Err(e) => return Some(Err(e)),
        };
        self.next_index += 1;
        let first = self.first_sub(index);
        let gyro_dps = self
            .sensors
            .iter_mut()
            .zip(rates.chunks(d))
            .map(|(s, w)| s.step(&w[first..]))
            .collect();
        Some(Ok(Frame {
            index,
            t_s: self.time_s(index),
            truth_dps: truth,
            gyro_dps,
        }))
    }

    /// Replaces the contents of `block` with up to `max_frames` next frames, generating the sensors
    /// on up to `threads` threads (the result does not depend on `threads`). Returns the number of
    /// frames, 0 at the end.
    pub fn fill_block(
        &mut self,
        block: &mut Block,
        max_frames: usize,
        threads: usize,
    ) -> Result<usize, SimError> {
        let n = self.sensors.len();
        let frames = (self.remaining().min(max_frames as u64)) as usize;
        block.n_imus = n;
        block.first_index = self.next_index;
        block.t_s.clear();
        block.truth_dps.clear();
        block.gyro_dps.clear();
        if frames == 0 {
            return Ok(0);
        }
        // Truth first, sequentially (a truth file is read forward), sensor-major, D internal
        // samples per frame: sensor i, frame f, internal sample j at (i * frames + f) * D + j.
        let d = self.decimation;
        let mut rates = vec![[0.0; 3]; n * frames * d];
        let mut per = vec![[0.0; 3]; n * d];
        for f in 0..frames {
            let index = self.next_index + f as u64;
            let w = self.frame_truth(index, &mut per)?;
            block.t_s.push(self.time_s(index));
            block.truth_dps.push(w);
            for i in 0..n {
                let at = (i * frames + f) * d;
                rates[at..at + d].copy_from_slice(&per[i * d..(i + 1) * d]);
            }
        }
        // frame 0 simulates only its last internal sample
        let first_frame0 = if self.next_index == 0 { d - 1 } else { 0 };
        self.next_index += frames as u64;
        let sub = |f: usize| if f == 0 { first_frame0 } else { 0 };
        // Sensors in parallel, each into its own column.
        let mut out = vec![[0.0; 3]; n * frames];
        let threads = threads.clamp(1, n);
        let per_thread = n.div_ceil(threads);
        if threads == 1 {
            for (i, s) in self.sensors.iter_mut().enumerate() {
                for f in 0..frames {
                    let at = (i * frames + f) * d;
                    out[i * frames + f] = s.step(&rates[at + sub(f)..at + d]);
                }
            }
        } else {
            std::thread::scope(|scope| {
                for ((sensors, rates), out) in self
                    .sensors
                    .chunks_mut(per_thread)
                    .zip(rates.chunks(per_thread * frames * d))
                    .zip(out.chunks_mut(per_thread * frames))
                {
                    scope.spawn(move || {
                        for (k, s) in sensors.iter_mut().enumerate() {
                            for f in 0..frames {
                                let at = (k * frames + f) * d;
                                out[k * frames + f] = s.step(&rates[at + sub(f)..at + d]);
                            }
                        }
                    });
                }
            });
        }
        block.gyro_dps.reserve(n * frames);
        for f in 0..frames {
            for i in 0..n {
                block.gyro_dps.push(out[i * frames + f]);
            }
        }
        Ok(frames)
    }
}

impl Iterator for ArraySimulator {
    type Item = Result<Frame, SimError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_frame()
    }
}
