//! The fault-tolerant fusion path on the board, and (feature `std`) its self-test scenario:
//! a sensor that sticks and one that jumps.
//!
//! Per frame: the bursts' gyro counts -> deg/s (x [`GYRO_DPS_PER_LSB`]) -> bias removal and
//! rotation of each sensor ([`SensorCalib::correct`]) ->
//! [`mimu_core::fault::FaultTolerantFuser`] (leave-one-out chi-squared detection, solution
//! separation, raw stuck/dead/saturation checks; f32, window W = [`FAULT_WINDOW`]), which fuses
//! the included sensors and reports which sensor axes it left out. The firmware runs it under
//! QEMU on [`scenario`]'s frames and compares every output bit for bit with the host's.
use mimu_core::calib::SensorCalib;
use mimu_core::fault::{FaultConfig, FaultError, FaultTolerantFuser};
use mimu_core::fuse::{FuseError, Fused};
use mimu_log::Frame;

use crate::{GYRO_DPS_PER_LSB, NOISE_DPS, SENSORS, usable};

/// The detector's window, samples.
pub const FAULT_WINDOW: usize = 64;
/// Frames of the fault scenario (1.5 s at 200 Hz).
pub const FAULT_FRAMES: usize = 300;
/// Sensor 1 sticks (repeats its reading) from this frame on.
pub const STUCK_FROM: usize = 60;
/// Sensor 3 jumps by [`JUMP_DPS`] on every axis from this frame on.
pub const JUMP_FROM: usize = 120;
/// The jump, deg/s.
pub const JUMP_DPS: f64 = 6.0;

/// The board's fault-tolerant fuser.
pub type BoardFaultFuser = FaultTolerantFuser<f32, SENSORS, FAULT_WINDOW>;

/// The fuser with the scenario's noise variance, `NOISE_DPS^2 + q^2 / 12` per sample (white
/// noise and the quantiser step q = 1/16.4 deg/s), and the defaults of [`FaultConfig::new`] at
/// 200 Hz.
pub fn fault_fuser() -> Result<BoardFaultFuser, FaultError> {
    let q = GYRO_DPS_PER_LSB;
    let var = [[NOISE_DPS * NOISE_DPS + q * q / 12.0; 3]; SENSORS];
    FaultTolerantFuser::new(&var, FaultConfig::new(200.0))
}

/// One frame of the fault-tolerant path. Returns the fused rate and the mask of excluded sensor
/// axes (bit `3 i + a`: sensor i, body axis a).
pub fn fault_frame(
    fuser: &mut BoardFaultFuser,
    cal: &[SensorCalib<f32>; SENSORS],
    frame: &Frame<SENSORS>,
) -> Result<(Fused<f32>, u16), FuseError> {
    let mut body = [[0.0f32; 3]; SENSORS];
    let mut valid = [[false; 3]; SENSORS];
    for i in 0..SENSORS {
        let s = &frame.sensors[i];
        body[i] = cal[i].correct(s.gyro.map(|q| q as f32 * GYRO_DPS_PER_LSB));
        valid[i] = [usable(s); 3];
    }
    let fused = fuser.process_frame(&body, &valid)?;
    let mut excluded = 0u16;
    for i in 0..SENSORS {
        for a in 0..3 {
            if fuser.status(i, a).is_some_and(|c| !c.included) {
                excluded |= 1 << (3 * i + a);
            }
        }
    }
    Ok((fused, excluded))
}

/// The fault scenario's frames (seeded): the self-test's motion with every sensor answering,
/// sensor 1 stuck from [`STUCK_FROM`], sensor 3 offset by [`JUMP_DPS`] from [`JUMP_FROM`].
#[cfg(feature = "std")]
pub fn scenario(seed: u64) -> Vec<[[u8; 14]; SENSORS]> {
    let (mut bursts, _) = crate::generate::simulate(seed, FAULT_FRAMES, |_| 0);
    let stuck = bursts[STUCK_FROM][1];
    let jump = libm::round(JUMP_DPS * crate::GYRO_LSB_PER_DPS) as i16;
    for (k, f) in bursts.iter_mut().enumerate() {
        if k >= STUCK_FROM {
            f[1] = stuck;
        }
        if k >= JUMP_FROM {
            for a in 0..3 {
                let w = &mut f[3][8 + 2 * a..10 + 2 * a];
                let q = i16::from_be_bytes([w[0], w[1]]).saturating_add(jump);
                w.copy_from_slice(&q.to_be_bytes());
            }
        }
    }
    bursts
}
