//! Line-by-line reading of text logs with line numbers, and `# key=value` settings lines
//! (cells and numbers are parsed by [`crate::table`]).
use std::fs::File;
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Reason, Result};

/// Bytes read from the file at a time.
const CHUNK: usize = 1 << 20;

/// Reads a text file one line at a time, counting lines and bytes: the file is read in 1 MiB
/// chunks and lines are returned as slices of the chunk (no copy per line).
pub struct LineReader {
    path: PathBuf,
    file: File,
    buf: Vec<u8>,
    start: usize,
    filled: usize,
    eof: bool,
    cur: std::ops::Range<usize>,
    line_no: u64,
    bytes_read: u64,
    bytes_total: u64,
}

impl LineReader {
    /// Opens `path`.
    pub fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|e| Error::io(path, e))?;
        let meta = file.metadata().map_err(|e| Error::io(path, e))?;
        if meta.is_dir() {
            return Err(Error::content(
                path,
                Location::File,
                Reason::Invalid("a directory, not a log".into()),
            ));
        }
        Ok(LineReader {
            path: path.to_path_buf(),
            file,
            buf: vec![0; CHUNK],
            start: 0,
            filled: 0,
            eof: false,
            cur: 0..0,
            line_no: 0,
            bytes_read: 0,
            bytes_total: meta.len(),
        })
    }

    /// The file being read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The 1-based number of the line last returned.
    pub fn line_no(&self) -> u64 {
        self.line_no
    }

    /// Bytes consumed so far.
    pub fn bytes_read(&self) -> u64 {
        self.bytes_read
    }

    /// Size of the file in bytes.
    pub fn bytes_total(&self) -> u64 {
        self.bytes_total
    }

    /// The next line without its line ending, or `None` at the end of the file.
    pub fn next_line(&mut self) -> Result<Option<&[u8]>> {
        Ok(if self.advance()? {
            Some(self.current())
        } else {
            None
        })
    }

    /// The line last read (without its line ending).
    pub fn current(&self) -> &[u8] {
        &self.buf[self.cur.clone()]
    }

    /// Reads the next line; `false` at the end of the file.
    pub fn advance(&mut self) -> Result<bool> {
        loop {
            if let Some(i) = memchr::memchr(b'\n', &self.buf[self.start..self.filled]) {
                self.take(i, i + 1);
                return Ok(true);
            }
            if self.eof {
                if self.start < self.filled {
                    let n = self.filled - self.start;
                    self.take(n, n);
                    return Ok(true);
                }
                return Ok(false);
            }
            // keep the partial line, make room (a line longer than the buffer doubles it)
            self.buf.copy_within(self.start..self.filled, 0);
            self.filled -= self.start;
            self.start = 0;
            if self.filled == self.buf.len() {
                self.buf.resize(self.buf.len() * 2, 0);
            }
            let n = loop {
                match std::io::Read::read(&mut self.file, &mut self.buf[self.filled..]) {
                    Ok(n) => break n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                    Err(e) => return Err(Error::io(&self.path, e)),
                }
            };
            if n == 0 {
                self.eof = true;
            }
            self.filled += n;
        }
    }

    /// Makes the `len` bytes at `start` the current line and consumes `used` bytes.
    fn take(&mut self, len: usize, used: usize) {
        let mut end = self.start + len;
        while end > self.start && self.buf[end - 1] == b'\r' {
            end -= 1;
        }
        self.cur = self.start..end;
        self.start += used;
        self.bytes_read += used as u64;
        self.line_no += 1;
    }

    /// The next block of whole lines, at least `min_len` bytes unless the file ends first (a
    /// line longer than that makes the block longer): the rest of the buffer and more of the
    /// file, cut after the last line end, in `block` (cleared first; a buffer handed back by the
    /// caller is reused). Returns the number of the first line in it, `None` at the end of the
    /// file. Line counting and bytes read continue from there, as if every line of the block
    /// had been read with [`LineReader::advance`].
    pub fn next_block(&mut self, min_len: usize, block: &mut Vec<u8>) -> Result<Option<u64>> {
        block.clear();
        block.extend_from_slice(&self.buf[self.start..self.filled]);
        self.start = self.filled;
        loop {
            let cut = if self.eof {
                block.len()
            } else if block.len() >= min_len {
                memchr::memrchr(b'\n', block).map_or(0, |i| i + 1)
            } else {
                0
            };
            if cut > 0 {
                // the bytes after the last line end go back to the buffer for the next call
                let tail = block.len() - cut;
                if self.buf.len() < tail {
                    self.buf.resize(tail, 0);
                }
                self.buf[..tail].copy_from_slice(&block[cut..]);
                block.truncate(cut);
                self.start = 0;
                self.filled = tail;
                let first = self.line_no + 1;
                let ends = memchr::memchr_iter(b'\n', block).count() as u64;
                self.line_no += ends + u64::from(!block.ends_with(b"\n"));
                self.bytes_read += block.len() as u64;
                self.cur = 0..0;
                return Ok(Some(first));
            }
            if self.eof {
                return Ok(None);
            }
            // read straight into the block's spare room (no zeroing), a whole chunk at least
            let want = min_len.max(CHUNK);
            block.reserve(want);
            let n = loop {
                match std::io::Read::read_to_end(
                    &mut std::io::Read::take(&mut self.file, want as u64),
                    block,
                ) {
                    Ok(n) => break n,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                    Err(e) => return Err(Error::io(&self.path, e)),
                }
            };
            if n == 0 {
                self.eof = true;
            }
        }
    }

    /// An error at the current line.
    pub fn error(&self, reason: Reason) -> Error {
        Error::content(&self.path, Location::Line(self.line_no), reason)
    }
}

/// Parses a `# key=value` comment line into its key and value.
///
/// # Examples
/// ```
/// assert_eq!(mimu_io::text::comment_setting(b"# gyro_unit=rad/s"), Some(("gyro_unit", "rad/s")));
/// assert_eq!(mimu_io::text::comment_setting(b"# just a note"), None);
/// ```
pub fn comment_setting(line: &[u8]) -> Option<(&str, &str)> {
    let text = std::str::from_utf8(line).ok()?.trim();
    let body = text.strip_prefix('#')?.trim();
    let (key, value) = body.split_once('=')?;
    let key = key.trim();
    if key.is_empty() || key.contains(' ') {
        return None;
    }
    Some((key, value.trim()))
}
