//! The rest of a table read in blocks of whole lines parsed on several threads, for readers that
//! take numeric columns whole (`mimu allan`): the file is read in blocks of [`BLOCK_BYTES`] cut
//! at line ends, each block is split into rows and parsed by a worker with the table's row
//! rules (`row.rs`: cell count, exact time, numbers), and the blocks are handed to the
//! caller in file order. Every error is the one the streaming reader would give first: its file,
//! line and reason; the order of stamps is checked inside blocks and across their borders.
//! Memory: the blocks in flight (two per thread) and what the caller keeps.
use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::{Mutex, mpsc};

use super::reader::TableReader;
use super::row::{RowRules, check_order, data_range};
use crate::error::{Reason, Result};

/// Bytes per block (whole lines; a longer line makes its block longer).
pub const BLOCK_BYTES: usize = 1 << 20;

/// Rows of one block, in file order.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct Block {
    /// Each row's stamp \[ns\] (empty without a time column).
    pub t_ns: Vec<i64>,
    /// Each row's 1-based line number.
    pub lines: Vec<u64>,
    /// Per wanted column, each row's value.
    pub values: Vec<Vec<f64>>,
}

impl Block {
    fn new(columns: usize) -> Block {
        Block {
            values: vec![Vec::new(); columns],
            ..Block::default()
        }
    }

    /// Rows in the block.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }
}

/// A block's rows, or the first error in it with its line.
type Parsed = std::result::Result<Block, (u64, Reason)>;

/// Parses the data lines of `bytes` (whose first line is `first_line`): every cell count, stamp
/// and wanted value, stamps increasing within the block.
fn parse_block(rules: RowRules<'_>, wanted: &[usize], bytes: &[u8], first_line: u64) -> Parsed {
    let mut block = Block::new(wanted.len());
    let mut cells: Vec<Range<usize>> = Vec::with_capacity(rules.columns.len());
    let mut start = 0;
    let mut line_no = first_line;
    let mut previous = None;
    while start < bytes.len() {
        let end = memchr::memchr(b'\n', &bytes[start..]).map_or(bytes.len(), |i| start + i);
        let raw = &bytes[start..end];
        let no = line_no;
        start = end + 1;
        line_no += 1;
        let Some(range) = data_range(raw) else {
            continue;
        };
        let line = &raw[range];
        let row = (|| {
            rules.split(line, &mut cells)?;
            let t = rules.time(line, &cells)?;
            if let Some(t) = t {
                check_order(previous, t)?;
            }
            for (column, &k) in block.values.iter_mut().zip(wanted) {
                column.push(rules.required(line, &cells, k)?);
            }
            Ok(t)
        })();
        match row {
            Ok(t) => {
                if let Some(t) = t {
                    block.t_ns.push(t);
                    previous = Some(t);
                }
                block.lines.push(no);
            }
            Err(reason) => return Err((no, reason)),
        }
    }
    Ok(block)
}

impl TableReader {
    /// Reads every remaining row, handing the rows to `each` in blocks in file order, with the
    /// values of the columns `wanted` (0-based; an empty cell is an error) and the stamps; blocks
    /// are parsed on `threads` threads (0: every core, at most 8). Ends at the end of the file
    /// or at the first error (the caller's, or the file's at its line).
    pub fn read_blocks(
        &mut self,
        wanted: &[usize],
        threads: usize,
        mut each: impl FnMut(&Block) -> Result<()>,
    ) -> Result<()> {
        // the rows read ahead while deciding the time unit come first, one by one
        let mut first = Block::new(wanted.len());
        while self.has_rows_ahead() && self.next_row()? {
            if let Some(t) = self.t_ns()? {
                first.t_ns.push(t);
            }
            first.lines.push(self.line_no());
            for (column, &k) in first.values.iter_mut().zip(wanted) {
                column.push(self.required(k)?);
            }
        }
        if !first.is_empty() {
            each(&first)?;
        }
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
        .clamp(1, 8);
        let columns = self.columns().to_vec();
        let time = self.time_source().clone();
        let rules = RowRules {
            columns: &columns,
            time: &time,
            ..self.rules()
        };
        let mut last = self.last_stamp();
        let mut deliver = |reader: &mut TableReader, parsed: Parsed| -> Result<()> {
            let block = parsed.map_err(|(line, reason)| reader.error_on(line, reason))?;
            if let Some(&t) = block.t_ns.first() {
                check_order(last, t).map_err(|r| reader.error_on(block.lines[0], r))?;
            }
            if let Some(&t) = block.t_ns.last() {
                last = Some(t);
            }
            reader.finish_block(&block);
            each(&block)
        };
        if threads == 1 {
            while let Some((bytes, first_line)) = self.lines_mut().next_block(BLOCK_BYTES)? {
                deliver(self, parse_block(rules, wanted, &bytes, first_line))?;
            }
            return Ok(());
        }
        let (job_tx, job_rx) = mpsc::sync_channel::<(usize, Vec<u8>, u64)>(threads);
        let job_rx = Mutex::new(job_rx);
        let (done_tx, done_rx) = mpsc::channel::<(usize, Parsed)>();
        // the sender lives in the scope's closure: when it returns (done or failed) the workers'
        // `recv` ends and the scope can join them
        let mut job_tx = Some(job_tx);
        let mut done_tx = Some(done_tx);
        std::thread::scope(|scope| {
            let (job_tx, done_tx) = (job_tx.take(), done_tx.take());
            let (Some(job_tx), Some(done_tx)) = (job_tx, done_tx) else {
                return Ok(());
            };
            for _ in 0..threads {
                let (job_rx, done_tx) = (&job_rx, done_tx.clone());
                scope.spawn(move || {
                    loop {
                        let job = job_rx.lock().map(|rx| rx.recv());
                        let Ok(Ok((index, bytes, first_line))) = job else {
                            return;
                        };
                        let parsed = parse_block(rules, wanted, &bytes, first_line);
                        if done_tx.send((index, parsed)).is_err() {
                            return;
                        }
                    }
                });
            }
            drop(done_tx);
            let (mut sent, mut next, mut end) = (0usize, 0usize, false);
            let mut pending: BTreeMap<usize, Parsed> = BTreeMap::new();
            loop {
                while !end && sent - next < 2 * threads {
                    match self.lines_mut().next_block(BLOCK_BYTES)? {
                        Some((bytes, first_line)) => {
                            // the workers are alive while `job_rx` is: the send cannot fail
                            let _ = job_tx.send((sent, bytes, first_line));
                            sent += 1;
                        }
                        None => end = true,
                    }
                }
                if next == sent {
                    return Ok(());
                }
                match done_rx.recv() {
                    Ok((index, parsed)) => {
                        pending.insert(index, parsed);
                    }
                    Err(_) => return Ok(()),
                }
                while let Some(parsed) = pending.remove(&next) {
                    next += 1;
                    deliver(self, parsed)?;
                }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::TableOptions;

    fn table(name: &str, text: &str) -> TableReader {
        let dir = std::env::temp_dir().join(format!("mimu-bulk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        TableReader::open(&path, &TableOptions::default()).unwrap()
    }

    /// Every row through `read_blocks` on `threads` threads.
    fn bulk(t: &mut TableReader, threads: usize) -> Result<Block> {
        let mut all = Block::new(1);
        t.read_blocks(&[1], threads, |b| {
            all.t_ns.extend(&b.t_ns);
            all.lines.extend(&b.lines);
            all.values[0].extend(&b.values[0]);
            Ok(())
        })?;
        Ok(all)
    }

    /// A 2-column CSV of `rows` rows in ns, with a comment line every 1000 rows.
    fn text(rows: usize) -> String {
        let mut s = String::from("t_ns,gx\n");
        for k in 0..rows {
            if k % 1000 == 999 {
                s += "# a note\n";
            }
            s += &format!(
                "{},{}\n",
                1_700_000_000_000_000_000i64 + 5_000_000 * k as i64,
                k as f64 * 0.25
            );
        }
        s
    }

    #[test]
    fn blocks_on_threads_equal_the_streaming_reader_row_for_row() {
        let rows = 700_000; // about 27 MB: several blocks
        let src = text(rows);
        let mut streamed = Block::new(1);
        let mut t = table("stream.csv", &src);
        while t.next_row().unwrap() {
            streamed.t_ns.push(t.t_ns().unwrap().unwrap());
            streamed.lines.push(t.line_no());
            streamed.values[0].push(t.required(1).unwrap());
        }
        for threads in [1, 2, 3] {
            let mut t = table(&format!("bulk{threads}.csv"), &src);
            let all = bulk(&mut t, threads).unwrap();
            assert_eq!(all, streamed, "{threads} threads");
            assert_eq!(t.rows(), rows as u64);
        }
    }

    #[test]
    fn errors_name_the_line_the_streaming_reader_would() {
        let mut src = text(400_000);
        // a bad cell far into the file, in a later block
        let at = src.len() - 1000;
        let line_start = src[..at].rfind('\n').unwrap() + 1;
        let line_no = src[..line_start].matches('\n').count() as u64 + 1;
        let end = line_start + src[line_start..].find('\n').unwrap();
        src.replace_range(line_start..end, "1800000000000000000,abc");
        let mut streamed = table("bad-stream.csv", &src);
        let want = loop {
            if let Err(e) = streamed.next_row().and_then(|_| streamed.required(1)) {
                break e.to_string();
            }
        };
        let got = bulk(&mut table("bad-bulk.csv", &src), 2)
            .unwrap_err()
            .to_string();
        assert_eq!(got.replace("bad-bulk", "bad-stream"), want);
        assert!(got.contains(&format!(":line {line_no}")), "{got}");
        // a stamp going back across a block border
        let mut src = text(300_000);
        src += "1700000000000000000,1.0\n";
        let e = bulk(&mut table("order.csv", &src), 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not after"), "{e}");
    }
}
