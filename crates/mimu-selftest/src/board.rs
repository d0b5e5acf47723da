//! The board's start-up and fusion around the chain: the boot-time bias from the valid samples
//! only, and a fusion that leaves out a sensor that never answered during the bias window.
//!
//! The board must lie still for the bias window (2 s at power-on). Each sensor's bias is the
//! mean of its *valid* samples in that window ([`mimu_core::calib::SensorBiasEstimator`], one
//! per sensor, fed only frames in which the sensor is [`crate::usable`]); a sensor with fewer
//! than two valid samples has no bias and is left out of the fusion ([`BoardFusion`] builds
//! its chain on the other sensors, and maps the frame's sensors onto them).
use mimu_core::calib::{SensorBiasEstimator, SensorCalib};
use mimu_core::chain::{ChainError, ChainOutput};
use mimu_log::Frame;

use crate::{BoardChain, GYRO_DPS_PER_LSB, SENSORS, board_chain, usable};

/// The boot-time bias of each sensor, from its valid samples.
#[derive(Clone, Copy, Debug, Default)]
pub struct BootBias {
    sensors: [SensorBiasEstimator<f32>; SENSORS],
    frames: u32,
}

impl BootBias {
    /// An empty estimate.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a frame of the still period: each usable sensor's gyro in deg/s (LSB x
    /// [`GYRO_DPS_PER_LSB`]); a MISSING or BIT_ERROR sensor adds nothing.
    pub fn push(&mut self, frame: &Frame<SENSORS>) {
        for (e, s) in self.sensors.iter_mut().zip(&frame.sensors) {
            if usable(s) {
                e.push(s.gyro.map(|q| q as f32 * GYRO_DPS_PER_LSB));
            }
        }
        self.frames += 1;
    }

    /// Frames pushed.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Valid samples of sensor `i` (reported once there are two, 0 before).
    pub fn samples(&self, i: usize) -> u64 {
        self.sensors
            .get(i)
            .and_then(|e| e.axis(0))
            .map_or(0, |a| a.count)
    }

    /// Each sensor's bias (deg/s), `None` for a sensor with fewer than two valid samples.
    pub fn bias_dps(&self) -> [Option<[f32; 3]>; SENSORS] {
        self.sensors.map(|e| e.bias_dps())
    }
}

/// Why the board cannot fuse.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoardError {
    /// No sensor gave a bias during the bias window.
    NoSensor,
    /// The chain refused the calibration.
    Chain(ChainError),
}

impl From<ChainError> for BoardError {
    fn from(e: ChainError) -> Self {
        Self::Chain(e)
    }
}

/// The board's chain on the sensors that have a bias.
#[derive(Clone, Debug)]
pub struct BoardFusion {
    chain: BoardChain,
    /// Frame index of the chain's sensor j, for j < n.
    index: [usize; SENSORS],
    n: usize,
}

impl BoardFusion {
    /// The chain of the sensors whose `bias_dps` is known; `calibration(bias)` gives each
    /// sensor's calibration (mounting, variance) for its bias.
    pub fn new(
        bias_dps: &[Option<[f32; 3]>; SENSORS],
        calibration: impl Fn(usize, [f32; 3]) -> SensorCalib<f32>,
    ) -> Result<Self, BoardError> {
        let mut index = [0; SENSORS];
        let mut cal = [calibration(0, [0.0; 3]); SENSORS];
        let mut n = 0;
        for (i, b) in bias_dps.iter().enumerate() {
            if let Some(b) = b {
                index[n] = i;
                cal[n] = calibration(i, *b);
                n += 1;
            }
        }
        if n == 0 {
            return Err(BoardError::NoSensor);
        }
        Ok(Self {
            chain: board_chain(&cal[..n])?,
            index,
            n,
        })
    }

    /// Bit i: sensor i is in the fusion.
    pub fn used_mask(&self) -> u8 {
        self.index[..self.n].iter().fold(0, |m, &i| m | 1 << i)
    }

    /// Runs the chain on the frame's sensors that are in the fusion.
    pub fn process(&mut self, frame: &Frame<SENSORS>) -> Result<ChainOutput<f32>, ChainError> {
        let mut counts = [[0i16; 3]; SENSORS];
        let mut valid = [[false; 3]; SENSORS];
        for (j, &i) in self.index[..self.n].iter().enumerate() {
            counts[j] = frame.sensors[i].gyro;
            valid[j] = [usable(&frame.sensors[i]); 3];
        }
        self.chain
            .process_counts(&counts[..self.n], &valid[..self.n])
    }
}
