//! The board's live output: what it sends on its UART every frame, in the mimu log format
//! (version 1.1, `docs/log-format.md`): the header first and again every
//! [`HEADER_EVERY`] frames, then per frame the raw frame record (when enabled) and the
//! fused-output record. Shared by the LPC1768 firmware and the QEMU streaming image.
use mimu_core::chain::ChainOutput;
use mimu_log::{Extension, Frame, Header, HeaderError, OutputRecord, encode_record};

use crate::{SENSORS, usable};

/// The header is repeated every this many frames (1 s at 200 Hz), so a host that connects
/// mid-stream gets one within a second.
pub const HEADER_EVERY: u32 = 200;
/// Bytes of one frame's records: a frame record and an output record.
pub const FRAME_BYTES: usize = 2 * mimu_log::record_len(SENSORS);

/// The stream's header: 4 sensors at 200 Hz, +-2000 deg/s, +-4 g, DLPF 1, `board` as board id,
/// and an optional note. Returns its length in `out`.
pub fn header(out: &mut [u8], board: &[u8], note: Option<&[u8]>) -> Result<usize, HeaderError> {
    let h = Header::new(SENSORS as u8, 200_000, 2000, 4, 1, board);
    let ext = note.map(|payload| Extension {
        kind: mimu_log::EXTENSION_NOTE,
        payload,
    });
    h.encode(ext.as_slice(), out)
}

/// The fused-output record of `frame`: bit i of `sensors_used` is set when sensor i is in the
/// fusion (`in_fusion`, bit i) and usable in this frame.
pub fn output_record(
    frame: &Frame<SENSORS>,
    out: &ChainOutput<f32>,
    in_fusion: u8,
) -> OutputRecord {
    let used = (0..SENSORS)
        .filter(|&i| in_fusion >> i & 1 != 0 && usable(&frame.sensors[i]))
        .fold(0u32, |m, i| m | 1 << i);
    OutputRecord {
        sequence: frame.sequence,
        timestamp_us: frame.timestamp_us,
        fused_dps: out.fused.rate,
        rate_dps: out.rate_dps,
        sensors_used: used,
        filtered: (0..3)
            .filter(|&a| out.filtered[a])
            .fold(0, |m, a| m | 1 << a),
    }
}

/// Encodes a frame's records into `buf` (at least [`FRAME_BYTES`]): the frame record if `raw`,
/// then the output record. Returns the bytes written.
pub fn frame_records(
    buf: &mut [u8],
    frame: &Frame<SENSORS>,
    out: &ChainOutput<f32>,
    in_fusion: u8,
    raw: bool,
) -> Result<usize, mimu_log::RecordError> {
    let mut n = 0;
    if raw {
        n = encode_record(buf, frame.sequence, frame.timestamp_us, &frame.sensors)?;
    }
    n += output_record(frame, out, in_fusion).encode(&mut buf[n..], SENSORS)?;
    Ok(n)
}
