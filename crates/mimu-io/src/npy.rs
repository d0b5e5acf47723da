//! NumPy `.npy` arrays (format versions 1.0, 2.0 and 3.0, as `numpy.save` writes them): a 1-D
//! array is one channel, a 2-D array of shape (samples, channels) one channel per column, in C
//! or Fortran order. Numbers are little- or big-endian floats (`f4`, `f8`) or integers (`i1` ..
//! `i8`, `u1` .. `u8`), read as f64 (integers above 2^53 are refused rather than rounded). A
//! value that is not finite is an error naming its sample and column and its byte offset.
//!
//! The layout: the magic `\x93NUMPY`, the version (2 bytes), the header length (u16 for 1.0,
//! u32 for 2.0 and 3.0, little-endian), then a Python dict literal
//! `{'descr': '<f8', 'fortran_order': False, 'shape': (n, c), }` padded with spaces to a
//! multiple of 64 bytes and ended by a newline, then the data.
//!
//! # Examples
//! ```
//! let dir = std::env::temp_dir().join(format!("mimu-npy-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("a.npy");
//! let header = "{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }";
//! let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
//! let padded = format!("{header:<117}\n"); // 10 + 118 = 128 bytes
//! bytes.extend((padded.len() as u16).to_le_bytes());
//! bytes.extend(padded.as_bytes());
//! for v in [1.0f64, 10.0, 2.0, 20.0, 3.0, 30.0] {
//!     bytes.extend(v.to_le_bytes());
//! }
//! std::fs::write(&path, bytes).unwrap();
//! let a = mimu_io::npy::read(&path).unwrap();
//! assert_eq!(a.columns, vec![vec![1.0, 2.0, 3.0], vec![10.0, 20.0, 30.0]]);
//! ```
use std::io::Read;
use std::path::Path;

use crate::error::{Error, Location, Reason, Result};

/// The magic string that starts every `.npy` file.
pub const MAGIC: &[u8; 6] = b"\x93NUMPY";

/// An array read from a `.npy` file, one vector per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct NpyArray {
    /// The array's shape as stored: `[n]` or `[n, channels]`.
    pub shape: Vec<usize>,
    /// The element type as stored (`<f8`, `>i2`, ...).
    pub descr: String,
    /// The channels (columns), each with every sample.
    pub columns: Vec<Vec<f64>>,
}

/// An element type.
#[derive(Debug, Clone, Copy)]
struct Dtype {
    kind: u8,
    size: usize,
    big_endian: bool,
}

impl Dtype {
    fn parse(descr: &str) -> Option<Dtype> {
        let b = descr.as_bytes();
        let (order, kind, size) = (b.first()?, *b.get(1)?, descr.get(2..)?.parse().ok()?);
        let big_endian = match order {
            b'<' | b'=' => false,
            b'|' if size == 1 => false,
            b'>' => true,
            _ => return None,
        };
        let ok = match kind {
            b'f' => matches!(size, 4 | 8),
            b'i' | b'u' => matches!(size, 1 | 2 | 4 | 8),
            _ => false,
        };
        ok.then_some(Dtype {
            kind,
            size,
            big_endian,
        })
    }

    /// The value of one element; `None` for an integer that f64 cannot hold exactly.
    /// Little-endian `f64` (`<f8`): each element is its value.
    fn is_f64_le(self) -> bool {
        self.kind == b'f' && self.size == 8 && !self.big_endian
    }

    fn value(self, bytes: &[u8]) -> Option<f64> {
        let mut raw = [0u8; 8];
        if self.big_endian {
            for (k, &b) in bytes.iter().rev().enumerate() {
                raw[k] = b;
            }
        } else {
            raw[..self.size].copy_from_slice(bytes);
        }
        let exact = |v: f64| (v.abs() <= 9_007_199_254_740_992.0).then_some(v);
        match (self.kind, self.size) {
            (b'f', 4) => Some(f32::from_le_bytes([raw[0], raw[1], raw[2], raw[3]]) as f64),
            (b'f', _) => Some(f64::from_le_bytes(raw)),
            (b'u', _) => exact(u64::from_le_bytes(raw) as f64),
            (b'i', size) => {
                // sign-extend from `size` bytes
                let shift = 64 - 8 * size as u32;
                exact(((u64::from_le_bytes(raw) << shift) as i64 >> shift) as f64)
            }
            _ => None,
        }
    }
}

/// The value of `key` in the header dict (the text after `'key':`, up to the next top-level
/// comma or the end).
fn dict_value<'a>(header: &'a str, key: &str) -> Option<&'a str> {
    let start = header.find(&format!("'{key}'"))? + key.len() + 2;
    let rest = header[start..].trim_start().strip_prefix(':')?.trim_start();
    let end = if rest.starts_with('(') {
        rest.find(')')? + 1
    } else {
        rest.find([',', '}']).unwrap_or(rest.len())
    };
    Some(rest[..end].trim())
}

fn shape_of(text: &str) -> Option<Vec<usize>> {
    let inner = text.strip_prefix('(')?.strip_suffix(')')?;
    inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().ok())
        .collect()
}

/// What the header says.
struct Header {
    dtype: Dtype,
    descr: String,
    fortran: bool,
    shape: Vec<usize>,
    data_offset: u64,
}

fn read_header(path: &Path, file: &mut impl Read) -> Result<Header> {
    let bad =
        |at: u64, why: String| Error::content(path, Location::Byte(at), Reason::BadHeader(why));
    let mut pre = [0u8; 10];
    file.read_exact(&mut pre)
        .map_err(|_| bad(0, "shorter than a .npy header".into()))?;
    if &pre[..6] != MAGIC {
        return Err(bad(0, "not a .npy file (no \\x93NUMPY magic)".into()));
    }
    let (len, offset) = match pre[6] {
        1 => (u64::from(u16::from_le_bytes([pre[8], pre[9]])), 10),
        2 | 3 => {
            let mut more = [0u8; 2];
            file.read_exact(&mut more)
                .map_err(|_| bad(10, "header cut short".into()))?;
            let len = u32::from_le_bytes([pre[8], pre[9], more[0], more[1]]);
            (u64::from(len), 12)
        }
        v => {
            return Err(bad(
                6,
                format!("format version {v}.{} is not 1, 2 or 3", pre[7]),
            ));
        }
    };
    if len > 1 << 20 {
        return Err(bad(8, format!("a header of {len} bytes")));
    }
    let mut text = vec![0u8; len as usize];
    file.read_exact(&mut text)
        .map_err(|_| bad(offset, format!("header cut short (it says {len} bytes)")))?;
    let text = String::from_utf8_lossy(&text).into_owned();
    let descr = dict_value(&text, "descr")
        .map(|d| d.trim_matches(['\'', '"']).to_string())
        .ok_or_else(|| bad(offset, format!("no 'descr' in {}", text.trim())))?;
    let dtype = Dtype::parse(&descr).ok_or_else(|| {
        bad(
            offset,
            format!("element type `{descr}`: mimu reads f4, f8, i1..i8 and u1..u8"),
        )
    })?;
    let fortran = match dict_value(&text, "fortran_order") {
        Some("True") => true,
        Some("False") => false,
        _ => {
            return Err(bad(
                offset,
                format!("no 'fortran_order' in {}", text.trim()),
            ));
        }
    };
    let shape = dict_value(&text, "shape")
        .and_then(shape_of)
        .ok_or_else(|| bad(offset, format!("no 'shape' in {}", text.trim())))?;
    if shape.is_empty() || shape.len() > 2 {
        return Err(bad(
            offset,
            format!("shape {shape:?}: mimu reads 1-D arrays or 2-D (samples, channels) arrays"),
        ));
    }
    Ok(Header {
        dtype,
        descr,
        fortran,
        shape,
        data_offset: offset + len,
    })
}

/// Reads the array at `path` (see the module documentation).
pub fn read(path: &Path) -> Result<NpyArray> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let h = read_header(path, &mut std::io::BufReader::new(&mut file))?;
    let (rows, cols) = (h.shape[0], h.shape.get(1).copied().unwrap_or(1));
    let size = h.dtype.size as u64;
    let want = (rows as u64)
        .checked_mul(cols as u64)
        .and_then(|n| n.checked_mul(size))
        .unwrap_or(u64::MAX);
    let have = file_len.saturating_sub(h.data_offset);
    if have != want {
        return Err(Error::content(
            path,
            Location::Byte(h.data_offset),
            Reason::Invalid(format!(
                "shape {:?} of {} needs {want} bytes of data, the file has {have} (truncated or not one array)",
                h.shape, h.descr
            )),
        ));
    }
    use std::io::Seek;
    file.seek(std::io::SeekFrom::Start(h.data_offset))
        .map_err(|e| Error::io(path, e))?;
    let mut columns = vec![Vec::with_capacity(rows); cols];
    // element k of the file: (row, col) = (k / cols, k % cols) in C order, (k % rows, k / rows)
    // in Fortran order; read in blocks of whole elements
    let mut block = vec![0u8; (1 << 20) / h.dtype.size * h.dtype.size];
    let (mut k, total) = (0u64, rows as u64 * cols as u64);
    let mut reader = std::io::BufReader::new(file);
    // the (row, col) of element k, stepped along the file's order
    let (mut row, mut col) = (0u64, 0u64);
    let column_major = h.fortran || cols == 1;
    while k < total {
        let n = ((total - k) * size).min(block.len() as u64) as usize;
        reader
            .read_exact(&mut block[..n])
            .map_err(|e| Error::io(path, e))?;
        // the common case at memory speed: little-endian f64 elements that all go to one column
        // and are all finite (any other block takes the element loop below, which also finds
        // the exact element that is not finite)
        let in_column = n as u64 / size;
        if h.dtype.is_f64_le() && column_major && row + in_column <= rows as u64 {
            let column = &mut columns[col as usize];
            let before = column.len();
            column.extend(
                block[..n]
                    .chunks_exact(8)
                    .map(|e| f64::from_le_bytes(e.try_into().unwrap_or([0; 8]))),
            );
            if column[before..].iter().all(|v| v.is_finite()) {
                k += in_column;
                row += in_column;
                if row == rows as u64 {
                    (row, col) = (0, col + 1);
                }
                continue;
            }
            column.truncate(before);
        }
        for e in block[..n].chunks_exact(h.dtype.size) {
            let at = Location::Byte(h.data_offset + k * size);
            let v = h.dtype.value(e).ok_or_else(|| {
                Error::content(
                    path,
                    at,
                    Reason::Invalid(format!(
                        "sample {row}, column {col}: an integer beyond 2^53 (f64 would round it)"
                    )),
                )
            })?;
            if !v.is_finite() {
                return Err(Error::content(
                    path,
                    at,
                    Reason::Invalid(format!("sample {row}, column {col}: {v} is not finite")),
                ));
            }
            columns[col as usize].push(v);
            k += 1;
            if column_major {
                row += 1;
                if row == rows as u64 {
                    (row, col) = (0, col + 1);
                }
            } else {
                col += 1;
                if col == cols as u64 {
                    (row, col) = (row + 1, 0);
                }
            }
        }
    }
    Ok(NpyArray {
        shape: h.shape,
        descr: h.descr,
        columns,
    })
}

/// Whether `path` starts with the `.npy` magic.
pub fn is_npy(path: &Path) -> bool {
    let mut magic = [0u8; 6];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut magic))
        .is_ok()
        && &magic == MAGIC
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(
        name: &str,
        descr: &str,
        fortran: bool,
        shape: &str,
        data: &[u8],
    ) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("mimu-npy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        let f = if fortran { "True" } else { "False" };
        let header = format!("{{'descr': '{descr}', 'fortran_order': {f}, 'shape': {shape}, }}");
        let pad = 64 - (10 + header.len() + 1) % 64;
        let text = format!("{header}{}\n", " ".repeat(pad % 64));
        let mut bytes = MAGIC.to_vec();
        bytes.extend([1, 0]);
        bytes.extend((text.len() as u16).to_le_bytes());
        bytes.extend(text.as_bytes());
        bytes.extend(data);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    #[test]
    fn integers_big_endian_and_fortran_order() {
        let data: Vec<u8> = [1i16, -2, 300]
            .iter()
            .flat_map(|v| v.to_be_bytes())
            .collect();
        let a = read(&write("i2.npy", ">i2", false, "(3,)", &data)).unwrap();
        assert_eq!(a.columns, vec![vec![1.0, -2.0, 300.0]]);
        // Fortran order: the first column is stored first
        let data: Vec<u8> = [1.0f32, 2.0, 3.0, 10.0, 20.0, 30.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let a = read(&write("f4.npy", "<f4", true, "(3, 2)", &data)).unwrap();
        assert_eq!(a.columns, vec![vec![1.0, 2.0, 3.0], vec![10.0, 20.0, 30.0]]);
    }

    #[test]
    fn bad_arrays_are_refused_with_the_place() {
        let nan: Vec<u8> = [1.0f64, f64::NAN]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let e = read(&write("nan.npy", "<f8", false, "(2,)", &nan)).unwrap_err();
        assert!(
            e.to_string()
                .contains("sample 1, column 0: NaN is not finite"),
            "{e}"
        );
        assert!(e.to_string().contains(":byte 136"), "{e}");
        let e = read(&write("short.npy", "<f8", false, "(3,)", &nan)).unwrap_err();
        assert!(
            e.to_string()
                .contains("needs 24 bytes of data, the file has 16"),
            "{e}"
        );
        let e = read(&write("c16.npy", "<c16", false, "(2,)", &nan)).unwrap_err();
        assert!(e.to_string().contains("element type `<c16`"), "{e}");
        let e = read(&write("3d.npy", "<f8", false, "(1, 1, 2)", &nan)).unwrap_err();
        assert!(e.to_string().contains("1-D arrays or 2-D"), "{e}");
        let big: Vec<u8> = (1u64 << 60).to_le_bytes().to_vec();
        let e = read(&write("u8.npy", "<u8", false, "(1,)", &big)).unwrap_err();
        assert!(e.to_string().contains("beyond 2^53"), "{e}");
    }

    #[test]
    fn long_f64_columns_read_whole_and_a_nan_deep_inside_is_found() {
        // Fortran order, two columns of 150 000 rows: the 1 MiB blocks straddle the columns
        let rows = 150_000usize;
        let value = |k: usize| (k as f64 * 0.37).sin() * 1e3;
        let mut data: Vec<u8> = (0..2 * rows).flat_map(|k| value(k).to_le_bytes()).collect();
        let shape = format!("({rows}, 2)");
        let a = read(&write("long.npy", "<f8", true, &shape, &data)).unwrap();
        let want: Vec<Vec<f64>> = (0..2)
            .map(|c| (0..rows).map(|r| value(c * rows + r)).collect())
            .collect();
        assert_eq!(a.columns, want);
        let at = rows + 123_456;
        data[at * 8..at * 8 + 8].copy_from_slice(&f64::NAN.to_le_bytes());
        let e = read(&write("long-nan.npy", "<f8", true, &shape, &data)).unwrap_err();
        assert!(
            e.to_string()
                .contains("sample 123456, column 1: NaN is not finite"),
            "{e}"
        );
    }
}
