//! The host's check of a recorded stream: the board's chain run again on the raw frames of the
//! log must give the fused and filtered rates of its output records, bit for bit.
//!
//! Layer 1 depends on the frame alone, so every fused rate is compared. Layer 2 (K = 1, the
//! N-point moving average of [`crate::HORIZON`] frames) keeps an exact integer window sum, so
//! its output depends only on the last N frames: it is compared from the N-th recorded frame on
//! (from the first, when the recording starts at sequence 0, the board's first frame).
use mimu_log::{Frame, Log, SensorSample};

use crate::{HORIZON, SENSORS, chain, process_frame};

/// What [`check_log`] found.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StreamCheck {
    /// Output records that had their frame record.
    pub frames: usize,
    /// Fused rates compared (frames).
    pub fused_compared: usize,
    /// Filtered rates compared (frames).
    pub filtered_compared: usize,
    /// Frames whose outputs differ.
    pub mismatches: usize,
    /// The first differing frame's sequence number.
    pub first_mismatch: Option<u32>,
    /// Output records without a frame record, or frame records out of order.
    pub unpaired: usize,
}

/// Runs the board chain on `log`'s frame records in order and compares with its output
/// records (a 4-sensor log of the self-test board).
pub fn check_log(log: &Log) -> Result<StreamCheck, mimu_core::chain::ChainError> {
    let mut c = chain()?;
    let mut check = StreamCheck::default();
    let mut outputs = log.outputs.iter().peekable();
    let from_start = log.records.first().is_some_and(|r| r.sequence == 0);
    for (j, r) in log.records.iter().enumerate() {
        if r.sensors.len() != SENSORS {
            check.unpaired += 1;
            continue;
        }
        let mut sensors = [SensorSample::default(); SENSORS];
        sensors.copy_from_slice(&r.sensors);
        let frame = Frame {
            sequence: r.sequence,
            timestamp_us: r.timestamp_us,
            sensors,
        };
        let out = process_frame(&mut c, &frame)?;
        while outputs.peek().is_some_and(|o| o.sequence != r.sequence) {
            outputs.next();
            check.unpaired += 1;
        }
        let Some(o) = outputs.next() else { break };
        check.frames += 1;
        check.fused_compared += 1;
        let mut same = o.fused_dps.map(f32::to_bits) == out.fused.rate.map(f32::to_bits);
        if from_start || j + 1 >= HORIZON {
            check.filtered_compared += 1;
            same &= o.rate_dps.map(f32::to_bits) == out.rate_dps.map(f32::to_bits);
        }
        if !same {
            check.mismatches += 1;
            check.first_mismatch.get_or_insert(r.sequence);
        }
    }
    Ok(check)
}
