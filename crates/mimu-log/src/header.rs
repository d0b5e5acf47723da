//! The file header: what the records mean (see `docs/log-format.md`).
//!
//! Layout (little-endian), version 1.1 (1.0 plus the output record type, same header):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `MIMULOG\0` |
//! | 8 | 1 | format major version (1) |
//! | 9 | 1 | format minor version (1) |
//! | 10 | 2 | header length in bytes, extensions and CRC included (>= 64) |
//! | 12 | 2 | record length in bytes (`20 + 16 * sensor_count`) |
//! | 14 | 1 | sensor count (1..=32) |
//! | 15 | 1 | flags: bit 0 [`FLAG_NO_ACCEL`] (the accelerometer fields carry no data), the other bits 0 |
//! | 16 | 4 | sample rate in mHz (200 Hz = 200 000) |
//! | 20 | 2 | gyro full scale in deg/s (250, 500, 1000, 2000) |
//! | 22 | 1 | accelerometer full scale in g (2, 4, 8, 16) |
//! | 23 | 1 | MPU9150 DLPF_CFG (0..=6, 0xFF unknown) |
//! | 24 | 16 | board id (ASCII, NUL padded) |
//! | 40 | 20 | reserved, zero |
//! | 60 | .. | extensions: (type u16, length u16, payload) each |
//! | header length - 4 | 4 | CRC-32 of all header bytes before it |

use crate::crc::Crc32;

/// The eight bytes every log starts with.
pub const MAGIC: [u8; 8] = *b"MIMULOG\0";
/// The format major version this crate writes and reads. A reader refuses another major version.
pub const VERSION_MAJOR: u8 = 1;
/// The format minor version this crate writes. Minor versions only add extensions or use
/// reserved bytes; a reader accepts every minor version of its major version.
pub const VERSION_MINOR: u8 = 1;
/// The size of the fixed part of the header, before the extensions.
pub const FIXED_HEADER_LEN: usize = 60;
/// The smallest header: the fixed part and the CRC.
pub const MIN_HEADER_LEN: usize = FIXED_HEADER_LEN + 4;
/// The most sensors a log can hold (the lock-step I2C master drives up to 32 SDA lines).
pub const MAX_SENSORS: usize = 32;
/// Extension type of a free UTF-8 text note.
pub const EXTENSION_NOTE: u16 = 0x0001;
/// Header flag (byte 15, bit 0): the records' accelerometer fields carry no data (a simulator
/// that models the gyros only writes zeros there). Readers then report no accelerometers.
/// Added in version 1.1 in a byte that was 0 before, so older logs read as they did.
pub const FLAG_NO_ACCEL: u8 = 0x01;
/// Every flag bit this version defines.
const KNOWN_FLAGS: u8 = FLAG_NO_ACCEL;

/// What is wrong with a header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum HeaderError {
    /// Fewer bytes than the header needs.
    #[error("header truncated: {needed} bytes needed, {available} available")]
    Truncated {
        /// Bytes the header needs.
        needed: usize,
        /// Bytes there are.
        available: usize,
    },
    /// The file does not start with `MIMULOG\0`.
    #[error("not a mimu log: bad magic at offset 0")]
    BadMagic,
    /// A major version this reader does not know.
    #[error(
        "unsupported format version {major}.{minor} at offset 8 (this reader knows {VERSION_MAJOR}.x)"
    )]
    UnsupportedVersion {
        /// Major version found.
        major: u8,
        /// Minor version found.
        minor: u8,
    },
    /// A field holds a value outside its range.
    #[error("header field `{field}` at offset {offset} has invalid value {value}")]
    BadField {
        /// The field's name.
        field: &'static str,
        /// The field's offset in the file.
        offset: usize,
        /// The value found.
        value: u32,
    },
    /// An extension runs past the end of the header.
    #[error("header extension at offset {offset} runs past the header end")]
    BadExtension {
        /// Offset of the extension's type field.
        offset: usize,
    },
    /// The header CRC does not match.
    #[error(
        "header CRC mismatch at offset {offset}: stored {stored:#010x}, computed {computed:#010x}"
    )]
    CrcMismatch {
        /// Offset of the stored CRC.
        offset: usize,
        /// CRC in the file.
        stored: u32,
        /// CRC of the header bytes.
        computed: u32,
    },
}

/// The fixed fields of a log header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// Number of sensors in every record (1..=32).
    pub sensor_count: u8,
    /// Sample rate in millihertz (200 Hz = 200 000).
    pub sample_rate_millihz: u32,
    /// Gyro full-scale range in deg/s: 250, 500, 1000 or 2000.
    pub gyro_full_scale_dps: u16,
    /// Accelerometer full-scale range in g: 2, 4, 8 or 16.
    pub accel_full_scale_g: u8,
    /// The MPU9150 digital low-pass filter setting DLPF_CFG (0..=6), or 0xFF if unknown.
    pub dlpf_cfg: u8,
    /// Board identifier, ASCII, NUL padded.
    pub board_id: [u8; 16],
    /// Flags ([`FLAG_NO_ACCEL`]); 0 from [`Header::new`].
    pub flags: u8,
}

/// One header extension: a type and a payload. Readers skip types they do not know.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Extension<'a> {
    /// Extension type ([`EXTENSION_NOTE`] is the only one defined in version 1.0).
    pub kind: u16,
    /// Payload bytes (at most 65 535).
    pub payload: &'a [u8],
}

/// Gyro sensitivity in LSB per deg/s for a full scale in deg/s (MPU9150 register map, FS_SEL).
pub fn gyro_lsb_per_dps(full_scale_dps: u16) -> Option<f32> {
    match full_scale_dps {
        250 => Some(131.0),
        500 => Some(65.5),
        1000 => Some(32.8),
        2000 => Some(16.4),
        _ => None,
    }
}

/// Accelerometer sensitivity in LSB per g for a full scale in g (MPU9150 register map, AFS_SEL).
pub fn accel_lsb_per_g(full_scale_g: u8) -> Option<f32> {
    match full_scale_g {
        2 => Some(16384.0),
        4 => Some(8192.0),
        8 => Some(4096.0),
        16 => Some(2048.0),
        _ => None,
    }
}

impl Header {
    /// A header for `sensor_count` sensors; the board id is cut to 16 bytes.
    ///
    /// # Examples
    /// ```
    /// use mimu_log::Header;
    /// let h = Header::new(4, 200_000, 2000, 4, 1, b"lpc1768-array");
    /// assert_eq!(h.record_len(), 20 + 16 * 4);
    /// assert_eq!(h.sample_rate_hz(), 200.0);
    /// assert_eq!(h.board_id_str(), "lpc1768-array");
    /// ```
    pub fn new(
        sensor_count: u8,
        sample_rate_millihz: u32,
        gyro_full_scale_dps: u16,
        accel_full_scale_g: u8,
        dlpf_cfg: u8,
        board_id: &[u8],
    ) -> Self {
        let mut id = [0u8; 16];
        let n = board_id.len().min(16);
        id[..n].copy_from_slice(&board_id[..n]);
        Self {
            sensor_count,
            sample_rate_millihz,
            gyro_full_scale_dps,
            accel_full_scale_g,
            dlpf_cfg,
            board_id: id,
            flags: 0,
        }
    }

    /// Whether the records' accelerometer fields carry data (no [`FLAG_NO_ACCEL`]).
    pub const fn has_accel(&self) -> bool {
        self.flags & FLAG_NO_ACCEL == 0
    }

    /// The size of each record in bytes: `20 + 16 * sensor_count`.
    pub const fn record_len(&self) -> usize {
        crate::record::record_len(self.sensor_count as usize)
    }

    /// The sample rate in hertz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_millihz as f64 / 1000.0
    }

    /// The gyro scale in deg/s per LSB (1 / 131 ... 1 / 16.4).
    pub fn gyro_dps_per_lsb(&self) -> f32 {
        1.0 / gyro_lsb_per_dps(self.gyro_full_scale_dps).unwrap_or(f32::NAN)
    }

    /// The accelerometer scale in g per LSB (1 / 16384 ... 1 / 2048).
    pub fn accel_g_per_lsb(&self) -> f32 {
        1.0 / accel_lsb_per_g(self.accel_full_scale_g).unwrap_or(f32::NAN)
    }

    /// The board id up to its first NUL, or `"?"` if it is not UTF-8.
    pub fn board_id_str(&self) -> &str {
        let end = self.board_id.iter().position(|&b| b == 0).unwrap_or(16);
        core::str::from_utf8(&self.board_id[..end]).unwrap_or("?")
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), HeaderError> {
        if self.sensor_count == 0 || self.sensor_count as usize > MAX_SENSORS {
            return Err(bad("sensor_count", 14, self.sensor_count as u32));
        }
        if self.sample_rate_millihz == 0 {
            return Err(bad("sample_rate_millihz", 16, 0));
        }
        if gyro_lsb_per_dps(self.gyro_full_scale_dps).is_none() {
            return Err(bad(
                "gyro_full_scale_dps",
                20,
                self.gyro_full_scale_dps as u32,
            ));
        }
        if accel_lsb_per_g(self.accel_full_scale_g).is_none() {
            return Err(bad(
                "accel_full_scale_g",
                22,
                self.accel_full_scale_g as u32,
            ));
        }
        if self.dlpf_cfg > 6 && self.dlpf_cfg != 0xFF {
            return Err(bad("dlpf_cfg", 23, self.dlpf_cfg as u32));
        }
        if self.flags & !KNOWN_FLAGS != 0 {
            return Err(bad("flags", 15, self.flags as u32));
        }
        Ok(())
    }

    /// The header length with these extensions: `64 + sum(4 + payload length)`.
    pub fn encoded_len(extensions: &[Extension<'_>]) -> usize {
        MIN_HEADER_LEN
            + extensions
                .iter()
                .map(|e| 4 + e.payload.len())
                .sum::<usize>()
    }

    /// The fixed 60-byte part for a header of total length `header_len`.
    pub fn fixed_bytes(&self, header_len: u16) -> [u8; FIXED_HEADER_LEN] {
        let mut b = [0u8; FIXED_HEADER_LEN];
        b[0..8].copy_from_slice(&MAGIC);
        b[8] = VERSION_MAJOR;
        b[9] = VERSION_MINOR;
        b[10..12].copy_from_slice(&header_len.to_le_bytes());
        b[12..14].copy_from_slice(&(self.record_len() as u16).to_le_bytes());
        b[14] = self.sensor_count;
        b[15] = self.flags;
        b[16..20].copy_from_slice(&self.sample_rate_millihz.to_le_bytes());
        b[20..22].copy_from_slice(&self.gyro_full_scale_dps.to_le_bytes());
        b[22] = self.accel_full_scale_g;
        b[23] = self.dlpf_cfg;
        b[24..40].copy_from_slice(&self.board_id);
        b
    }

    /// Writes the header with its extensions through `emit`, piece by piece, so no buffer the
    /// size of the header is needed. Returns the header length.
    pub fn emit<E>(
        &self,
        extensions: &[Extension<'_>],
        mut emit: impl FnMut(&[u8]) -> Result<(), E>,
    ) -> Result<Result<usize, HeaderError>, E> {
        if let Err(e) = self.validate() {
            return Ok(Err(e));
        }
        let len = Self::encoded_len(extensions);
        if len > u16::MAX as usize
            || extensions
                .iter()
                .any(|e| e.payload.len() > u16::MAX as usize)
        {
            return Ok(Err(bad("header_len", 10, len as u32)));
        }
        let mut crc = Crc32::new();
        let fixed = self.fixed_bytes(len as u16);
        crc.update(&fixed);
        emit(&fixed)?;
        for e in extensions {
            let mut tl = [0u8; 4];
            tl[0..2].copy_from_slice(&e.kind.to_le_bytes());
            tl[2..4].copy_from_slice(&(e.payload.len() as u16).to_le_bytes());
            crc.update(&tl);
            emit(&tl)?;
            crc.update(e.payload);
            emit(e.payload)?;
        }
        emit(&crc.finish().to_le_bytes())?;
        Ok(Ok(len))
    }

    /// Encodes the header into `out`; returns the number of bytes written.
    ///
    /// # Examples
    /// ```
    /// use mimu_log::{Extension, Header, EXTENSION_NOTE};
    /// let h = Header::new(4, 200_000, 2000, 4, 1, b"board-7");
    /// let note = [Extension { kind: EXTENSION_NOTE, payload: b"static run" }];
    /// let mut buf = [0u8; 128];
    /// let n = h.encode(&note, &mut buf).unwrap();
    /// let (back, len) = Header::decode(&buf[..n]).unwrap();
    /// assert_eq!((back, len), (h, n));
    /// assert_eq!(Header::extensions(&buf[..n]).next(), Some(note[0]));
    /// ```
    pub fn encode(
        &self,
        extensions: &[Extension<'_>],
        out: &mut [u8],
    ) -> Result<usize, HeaderError> {
        let needed = Self::encoded_len(extensions);
        if out.len() < needed {
            return Err(HeaderError::Truncated {
                needed,
                available: out.len(),
            });
        }
        let mut pos = 0;
        let r = self.emit(extensions, |piece: &[u8]| {
            out[pos..pos + piece.len()].copy_from_slice(piece);
            pos += piece.len();
            Ok::<(), core::convert::Infallible>(())
        });
        match r {
            Ok(inner) => inner,
            Err(never) => match never {},
        }
    }

    /// Decodes and checks a header at the start of `bytes`; returns it and its length.
    pub fn decode(bytes: &[u8]) -> Result<(Self, usize), HeaderError> {
        if bytes.len() < MIN_HEADER_LEN {
            return Err(HeaderError::Truncated {
                needed: MIN_HEADER_LEN,
                available: bytes.len(),
            });
        }
        if bytes[0..8] != MAGIC {
            return Err(HeaderError::BadMagic);
        }
        if bytes[8] != VERSION_MAJOR {
            return Err(HeaderError::UnsupportedVersion {
                major: bytes[8],
                minor: bytes[9],
            });
        }
        let header_len = u16::from_le_bytes([bytes[10], bytes[11]]) as usize;
        if header_len < MIN_HEADER_LEN {
            return Err(bad("header_len", 10, header_len as u32));
        }
        if bytes.len() < header_len {
            return Err(HeaderError::Truncated {
                needed: header_len,
                available: bytes.len(),
            });
        }
        let stored = u32::from_le_bytes(
            bytes[header_len - 4..header_len]
                .try_into()
                .unwrap_or([0; 4]),
        );
        let computed = crate::crc::crc32(&bytes[..header_len - 4]);
        if stored != computed {
            return Err(HeaderError::CrcMismatch {
                offset: header_len - 4,
                stored,
                computed,
            });
        }
        let mut board_id = [0u8; 16];
        board_id.copy_from_slice(&bytes[24..40]);
        let h = Header {
            sensor_count: bytes[14],
            sample_rate_millihz: u32::from_le_bytes([bytes[16], bytes[17], bytes[18], bytes[19]]),
            gyro_full_scale_dps: u16::from_le_bytes([bytes[20], bytes[21]]),
            accel_full_scale_g: bytes[22],
            dlpf_cfg: bytes[23],
            board_id,
            flags: bytes[15],
        };
        h.validate()?;
        let record_len = u16::from_le_bytes([bytes[12], bytes[13]]) as usize;
        if record_len != h.record_len() {
            return Err(bad("record_len", 12, record_len as u32));
        }
        // Every extension must fit inside the header.
        let mut pos = FIXED_HEADER_LEN;
        while pos < header_len - 4 {
            if pos + 4 > header_len - 4 {
                return Err(HeaderError::BadExtension { offset: pos });
            }
            let len = u16::from_le_bytes([bytes[pos + 2], bytes[pos + 3]]) as usize;
            if pos + 4 + len > header_len - 4 {
                return Err(HeaderError::BadExtension { offset: pos });
            }
            pos += 4 + len;
        }
        Ok((h, header_len))
    }

    /// The extensions of a header that [`Header::decode`] accepted.
    pub fn extensions(header_bytes: &[u8]) -> Extensions<'_> {
        let end = if header_bytes.len() >= 12 {
            (u16::from_le_bytes([header_bytes[10], header_bytes[11]]) as usize)
                .saturating_sub(4)
                .min(header_bytes.len())
        } else {
            0
        };
        Extensions {
            bytes: header_bytes,
            pos: FIXED_HEADER_LEN,
            end,
        }
    }
}

/// Iterator over a header's extensions.
#[derive(Debug, Clone)]
pub struct Extensions<'a> {
    bytes: &'a [u8],
    pos: usize,
    end: usize,
}

impl<'a> Iterator for Extensions<'a> {
    type Item = Extension<'a>;
    fn next(&mut self) -> Option<Extension<'a>> {
        if self.pos + 4 > self.end {
            return None;
        }
        let b = self.bytes;
        let p = self.pos;
        let kind = u16::from_le_bytes([b[p], b[p + 1]]);
        let len = u16::from_le_bytes([b[p + 2], b[p + 3]]) as usize;
        if p + 4 + len > self.end {
            return None;
        }
        self.pos = p + 4 + len;
        Some(Extension {
            kind,
            payload: &b[p + 4..p + 4 + len],
        })
    }
}

fn bad(field: &'static str, offset: usize, value: u32) -> HeaderError {
    HeaderError::BadField {
        field,
        offset,
        value,
    }
}
