//! The rest of a table read whole, in blocks, for readers that take numeric columns whole
//! (`mimu allan`): the blocks are parsed on several threads (`pipeline.rs`) with the
//! table's row rules and handed to the caller in file order. Every error is the one the
//! streaming reader would give first: its file, line and reason; the order of stamps is checked
//! inside blocks and across their borders.
//! Memory: the blocks in flight (two per thread) and what the caller keeps.
pub use super::block::Block;
pub use super::pipeline::BLOCK_BYTES;

use super::block::Rows;
use super::pipeline::{Pipeline, Plan};
use super::reader::TableReader;
use super::row::check_order;
use crate::error::Result;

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
        // the rows read ahead while deciding the time unit come first, one by one (and every
        // row, if rows were already read from blocks of the streaming reader's own)
        let mut first = Block::new(wanted.len());
        while (self.has_rows_ahead() || self.streams_blocks()) && self.next_row()? {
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
        let plan = Plan {
            rules: self.owned_rules(),
            wanted: wanted.to_vec(),
            fast_path: true,
            keep_spans: false,
        };
        let remaining = self.bytes_total().saturating_sub(self.bytes_read());
        let mut pipeline = Pipeline::new(plan, threads, remaining);
        while let Some(rows) = pipeline.next(self.lines_mut())? {
            self.deliver(&rows, wanted)?;
            each(&rows.block)?;
            pipeline.recycle(rows);
        }
        Ok(())
    }

    /// Checks a block as the streaming reader would have read it: its first stamp after the
    /// last one, every wanted cell a number, then the error that ended it; counts its rows.
    fn deliver(&mut self, rows: &Rows, wanted: &[usize]) -> Result<()> {
        let block = &rows.block;
        if let Some(&t) = block.t_ns.first() {
            check_order(self.last_stamp(), t).map_err(|r| self.error_on(block.lines[0], r))?;
        }
        // the first row with a cell that is not a number
        if let Some(r) = rows.first_nan {
            let rules = self.rules();
            let line = rows.line(r);
            let mut cells = Vec::new();
            let reason = rules
                .split(line, &mut cells)
                .and_then(|()| {
                    for &k in wanted {
                        rules.required(line, &cells, k)?;
                    }
                    Ok(())
                })
                .err();
            if let Some(reason) = reason {
                return Err(self.error_on(block.lines[r], reason));
            }
        }
        self.finish_block(block);
        if let Some((line, reason)) = &rows.error {
            return Err(self.error_on(*line, reason.clone()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::TableOptions;

    fn table(name: &str, text: &str) -> TableReader {
        table_on(name, text, 0)
    }

    fn table_on(name: &str, text: &str, threads: usize) -> TableReader {
        let dir = std::env::temp_dir().join(format!("mimu-bulk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let options = TableOptions {
            threads,
            ..TableOptions::default()
        };
        TableReader::open(&path, &options).unwrap()
    }

    /// Every row of the streaming reader (stamp, line, value, text of the stamp) up to the end or
    /// the first error, with the error's message (the file name made neutral).
    /// Rows as (stamp, line, value bits, stamp text), and the error.
    type Streamed = (Vec<(i64, u64, u64, String)>, Option<String>);

    fn streamed(t: &mut TableReader) -> Streamed {
        let mut rows = Vec::new();
        let name = t.path().file_name().unwrap().to_string_lossy().into_owned();
        let error = loop {
            match t.next_row().and_then(|more| {
                more.then(|| t.number(1).map(|v| v.map_or(u64::MAX, f64::to_bits)))
                    .transpose()
            }) {
                Ok(Some(v)) => rows.push((
                    t.t_ns().unwrap().unwrap(),
                    t.line_no(),
                    v,
                    t.text(0).to_string(),
                )),
                Ok(None) => break None,
                Err(e) => break Some(e.to_string().replace(&name, "FILE")),
            }
        };
        (rows, error)
    }

    #[test]
    fn streaming_on_threads_reads_as_on_one_and_fails_at_the_same_place() {
        let good = text(500_000);
        let mut bad_cell = good.clone();
        let at = bad_cell.len() - 3000;
        let start = bad_cell[..at].rfind('\n').unwrap() + 1;
        let end = start + bad_cell[start..].find('\n').unwrap();
        let stamp = bad_cell[start..end].split(',').next().unwrap().to_string();
        bad_cell.replace_range(start..end, &format!("{stamp},1.5x"));
        let mut bad_count = good.clone();
        bad_count.replace_range(start..end, &format!("{stamp},1,2"));
        let mut empty = good.clone();
        empty.replace_range(start..end, &format!("{stamp},"));
        for (name, src) in [
            ("good", &good),
            ("cell", &bad_cell),
            ("count", &bad_count),
            ("empty", &empty),
        ] {
            let one = streamed(&mut table_on(&format!("s1-{name}.csv"), src, 1));
            let three = streamed(&mut table_on(&format!("s3-{name}.csv"), src, 3));
            assert_eq!(one, three, "{name}");
            match name {
                "good" => assert_eq!((one.0.len(), one.1), (500_000, None)),
                "empty" => assert!(one.0.iter().any(|r| r.2 == u64::MAX) && one.1.is_none()),
                _ => assert!(
                    one.1.as_ref().is_some_and(|e| e.contains(":line ")),
                    "{name}: {:?}",
                    one.1
                ),
            }
        }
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
