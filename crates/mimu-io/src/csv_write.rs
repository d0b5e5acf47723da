//! Fast CSV writing: the mimu array CSV and the fused `t,gx,gy,gz` output.
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::frame::{Frame, LogMeta};

/// A buffered CSV writer that formats floats with the shortest round-trip representation.
pub struct CsvWriter {
    path: PathBuf,
    out: BufWriter<Box<dyn Write>>,
    float: ryu::Buffer,
}

impl CsvWriter {
    /// Creates (or truncates) `path`; `-` writes to stdout.
    pub fn create(path: &Path) -> Result<Self> {
        let sink: Box<dyn Write> = if path.as_os_str() == "-" {
            Box::new(std::io::stdout())
        } else {
            Box::new(File::create(path).map_err(|e| Error::io(path, e))?)
        };
        Ok(CsvWriter {
            path: path.to_path_buf(),
            out: BufWriter::with_capacity(1 << 16, sink),
            float: ryu::Buffer::new(),
        })
    }

    /// Writes a raw line (a `\n` is appended).
    pub fn line(&mut self, text: &str) -> Result<()> {
        self.out
            .write_all(text.as_bytes())
            .and_then(|_| self.out.write_all(b"\n"))
            .map_err(|e| Error::io(&self.path, e))
    }

    /// Writes one row of numbers.
    pub fn row(&mut self, values: &[f64]) -> Result<()> {
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                self.put(b",")?;
            }
            self.number(*v)?;
        }
        self.put(b"\n")
    }

    /// Writes one row: the stamp as exact decimal seconds with 9 decimals (every row as wide,
    /// `0.065000000`, never `0.06999999999999999`), then the numbers.
    pub fn stamped_row(&mut self, t_ns: i64, values: &[f64]) -> Result<()> {
        let a = t_ns.unsigned_abs();
        let sign = if t_ns < 0 { "-" } else { "" };
        let t = format!("{sign}{}.{:09}", a / 1_000_000_000, a % 1_000_000_000);
        self.put(t.as_bytes())?;
        for v in values {
            self.put(b",")?;
            self.number(*v)?;
        }
        self.put(b"\n")
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.out
            .write_all(bytes)
            .map_err(|e| Error::io(&self.path, e))
    }

    fn number(&mut self, v: f64) -> Result<()> {
        if v.is_finite() {
            let text = self.float.format_finite(v);
            let text = text.strip_suffix(".0").unwrap_or(text);
            self.out
                .write_all(text.as_bytes())
                .map_err(|e| Error::io(&self.path, e))
        } else {
            // Never reached with validated input; keep the file parseable as "missing".
            Ok(())
        }
    }

    /// Writes the array CSV header for `meta` (with `# gyro_unit=` and `# rate_hz=` comments).
    pub fn array_header(&mut self, meta: &LogMeta) -> Result<()> {
        self.line(&format!("# gyro_unit={}", meta.gyro_unit))?;
        if let Some(unit) = meta.accel_unit {
            self.line(&format!("# accel_unit={unit}"))?;
        }
        if let Some(rate) = meta.nominal_rate_hz {
            self.line(&format!("# rate_hz={rate}"))?;
        }
        let mut header = String::from("t");
        for i in 0..meta.imu_count {
            for axis in ["gx", "gy", "gz"] {
                header.push_str(&format!(",imu{i}.{axis}"));
            }
            if meta.has_accel() {
                for axis in ["ax", "ay", "az"] {
                    header.push_str(&format!(",imu{i}.{axis}"));
                }
            }
        }
        self.line(&header)
    }

    /// Writes one frame as an array CSV row; an invalid IMU gets empty cells.
    pub fn array_row(&mut self, frame: &Frame) -> Result<()> {
        let t = crate::table::time::format_ns_as_s(frame.t_ns);
        self.put(t.as_bytes())?;
        let has_accel = !frame.accel.is_empty();
        for i in 0..frame.gyro.len() {
            let valid = frame.valid[i];
            for a in 0..3 {
                self.put(b",")?;
                if valid {
                    self.number(frame.gyro[i][a])?;
                }
            }
            if has_accel {
                for a in 0..3 {
                    self.put(b",")?;
                    if valid {
                        self.number(frame.accel[i][a])?;
                    }
                }
            }
        }
        self.put(b"\n")
    }

    /// Flushes the buffer to the file.
    pub fn finish(mut self) -> Result<()> {
        self.out.flush().map_err(|e| Error::io(&self.path, e))
    }
}
