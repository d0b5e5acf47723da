//! Fused-output records (type 2, format 1.1): what the board streams every frame beside (or
//! instead of) the raw frame record. Same length as a frame record of the file's sensor count
//! (`20 + 16 n`, n >= 2), so a reader steps over both alike.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 2 | sync bytes `0xA5 0x5A` |
//! | 2 | 1 | record type (2 = fused output) |
//! | 3 | 1 | sensor count |
//! | 4 | 4 | sequence number (the frame's) |
//! | 8 | 8 | time stamp, microseconds (the frame's) |
//! | 16 | 12 | layer 1's fused rate x, y, z (f32, deg/s, body frame) |
//! | 28 | 12 | layer 2's filtered rate x, y, z (f32, deg/s) |
//! | 40 | 4 | sensors fused in this frame (u32, bit i = sensor i valid and in the fusion) |
//! | 44 | 1 | axes filtered in this frame (bits 0..2; an axis without a sensor holds its rate) |
//! | 45 | len - 49 | reserved, 0 |
//! | len - 4 | 4 | CRC-32 of bytes 0 .. len - 4 |
use crate::record::{RecordError, SYNC, record_len};

/// Record type of a fused-output record.
pub const RECORD_OUTPUT: u8 = 2;

/// One frame's fused output.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OutputRecord {
    /// The frame's sequence number.
    pub sequence: u32,
    /// The frame's time stamp, microseconds since start.
    pub timestamp_us: u64,
    /// Layer 1's fused rate, deg/s.
    pub fused_dps: [f32; 3],
    /// Layer 2's filtered rate, deg/s.
    pub rate_dps: [f32; 3],
    /// Bit i: sensor i was valid and fused in this frame.
    pub sensors_used: u32,
    /// Bit a: axis a was filtered in this frame.
    pub filtered: u8,
}

fn check_count(n: usize) -> Result<usize, RecordError> {
    if !(2..=crate::header::MAX_SENSORS).contains(&n) {
        return Err(RecordError::SensorCount(n));
    }
    Ok(record_len(n))
}

impl OutputRecord {
    /// Encodes the record for a log of `sensor_count` sensors (2 ..= 32) into `out`; returns its
    /// length.
    pub fn encode(&self, out: &mut [u8], sensor_count: usize) -> Result<usize, RecordError> {
        let len = check_count(sensor_count)?;
        if out.len() < len {
            return Err(RecordError::Truncated {
                needed: len,
                available: out.len(),
            });
        }
        out[..len].fill(0);
        out[0..2].copy_from_slice(&SYNC);
        out[2] = RECORD_OUTPUT;
        out[3] = sensor_count as u8;
        out[4..8].copy_from_slice(&self.sequence.to_le_bytes());
        out[8..16].copy_from_slice(&self.timestamp_us.to_le_bytes());
        for a in 0..3 {
            out[16 + 4 * a..20 + 4 * a].copy_from_slice(&self.fused_dps[a].to_le_bytes());
            out[28 + 4 * a..32 + 4 * a].copy_from_slice(&self.rate_dps[a].to_le_bytes());
        }
        out[40..44].copy_from_slice(&self.sensors_used.to_le_bytes());
        out[44] = self.filtered;
        let crc = crate::crc::crc32(&out[..len - 4]);
        out[len - 4..len].copy_from_slice(&crc.to_le_bytes());
        Ok(len)
    }

    /// Decodes the output record at the start of `bytes` (checks sync, type, count and CRC).
    pub fn decode(bytes: &[u8], sensor_count: usize) -> Result<Self, RecordError> {
        check_output(bytes, sensor_count)?;
        let u32_at =
            |o: usize| u32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        let f32_at = |o: usize| f32::from_bits(u32_at(o));
        Ok(Self {
            sequence: u32_at(4),
            timestamp_us: u64::from(u32_at(8)) | u64::from(u32_at(12)) << 32,
            fused_dps: [f32_at(16), f32_at(20), f32_at(24)],
            rate_dps: [f32_at(28), f32_at(32), f32_at(36)],
            sensors_used: u32_at(40),
            filtered: bytes[44],
        })
    }
}

/// Checks that a valid output record of `sensor_count` sensors starts at `bytes`.
pub fn check_output(bytes: &[u8], sensor_count: usize) -> Result<(), RecordError> {
    let len = check_count(sensor_count)?;
    if bytes.len() < len {
        return Err(RecordError::Truncated {
            needed: len,
            available: bytes.len(),
        });
    }
    if bytes[0..2] != SYNC || bytes[2] != RECORD_OUTPUT {
        return Err(RecordError::NoSync);
    }
    if bytes[3] as usize != sensor_count {
        return Err(RecordError::SensorCount(bytes[3] as usize));
    }
    let stored = u32::from_le_bytes([
        bytes[len - 4],
        bytes[len - 3],
        bytes[len - 2],
        bytes[len - 1],
    ]);
    let computed = crate::crc::crc32(&bytes[..len - 4]);
    if stored != computed {
        return Err(RecordError::Crc { stored, computed });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_a_flipped_bit_is_refused() {
        let r = OutputRecord {
            sequence: 7,
            timestamp_us: 1 << 40 | 35,
            fused_dps: [1.5, -2.25, 45.0],
            rate_dps: [1.0, f32::MIN_POSITIVE, -0.0],
            sensors_used: 0b1011,
            filtered: 0b101,
        };
        let mut b = [0u8; 84];
        assert_eq!(r.encode(&mut b, 4).unwrap(), 84);
        assert_eq!(OutputRecord::decode(&b, 4).unwrap(), r);
        b[30] ^= 4;
        assert!(matches!(
            OutputRecord::decode(&b, 4),
            Err(RecordError::Crc { .. })
        ));
        assert_eq!(r.encode(&mut b, 1), Err(RecordError::SensorCount(1)));
    }
}
