//! Blocks of a table parsed ahead on worker threads and handed back in file order: the reader
//! cuts the file into blocks of whole lines ([`LineReader::next_block`]), keeps up to two blocks
//! per worker in flight, and the workers parse them with the table's row rules
//! ([`super::block::parse_rows`]). With one thread (or a file of a few blocks) the blocks are
//! parsed on the caller's thread. The workers end when the pipeline is dropped.
//!
//! Memory: the blocks in flight, `2 * threads` of about [`BLOCK_BYTES`] each, and their rows.
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;

use super::block::{Rows, parse_rows};
use super::row::OwnedRules;
use crate::error::Result;
use crate::text::LineReader;

/// Bytes per block (whole lines; a longer line makes its block longer).
pub const BLOCK_BYTES: usize = 1 << 20;

/// The most worker threads a table uses.
pub const MAX_THREADS: usize = 8;

/// What the workers share: the rules and which columns to read.
pub(crate) struct Plan {
    pub rules: OwnedRules,
    /// Columns read as numbers, in the order of `Rows::block.values`.
    pub wanted: Vec<usize>,
    /// Whether plain lines take the fast path (off only to test that it changes nothing).
    pub fast_path: bool,
    /// Whether each row's line is kept as a span (for a reader that asks for cells' text).
    pub keep_spans: bool,
}

/// A block to parse: its index, its bytes (in the buffers of a block handed back), first line
/// and the file offset after it.
type Job = (usize, Rows, u64, u64);

/// Workers parsing blocks ahead of the caller.
struct Workers {
    jobs: Option<mpsc::SyncSender<Job>>,
    done: mpsc::Receiver<(usize, Rows)>,
    handles: Vec<JoinHandle<()>>,
    pending: BTreeMap<usize, Rows>,
    sent: usize,
    next: usize,
    threads: usize,
}

/// Where the next parsed block comes from.
pub(crate) struct Pipeline {
    plan: Arc<Plan>,
    workers: Option<Workers>,
    end: bool,
    /// blocks handed back, whose buffers are reused
    free: Vec<Rows>,
}

/// The number of worker threads for `threads` (0: every core), at most 8.
pub fn thread_count(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
    .clamp(1, MAX_THREADS)
}

impl Pipeline {
    /// A pipeline reading the rest of `lines` (`remaining_bytes` of it) by `plan` on `threads`
    /// threads (0: every core; one thread or under three blocks: on the caller's thread).
    pub fn new(plan: Plan, threads: usize, remaining_bytes: u64) -> Pipeline {
        let threads = thread_count(threads);
        let plan = Arc::new(plan);
        let workers = (threads > 1 && remaining_bytes > 3 * BLOCK_BYTES as u64)
            .then(|| Workers::spawn(&plan, threads));
        Pipeline {
            plan,
            workers,
            end: false,
            free: Vec::new(),
        }
    }

    /// Hands a block back: its buffers serve the blocks to come.
    pub fn recycle(&mut self, rows: Rows) {
        let threads = self.workers.as_ref().map_or(1, |w| w.threads);
        if self.free.len() < 2 * threads + 1 {
            self.free.push(rows);
        }
    }

    /// The next block of rows in file order, `None` at the end of the file.
    pub fn next(&mut self, lines: &mut LineReader) -> Result<Option<Rows>> {
        let Some(w) = self.workers.as_mut() else {
            if self.end {
                return Ok(None);
            }
            let mut rows = buffers(&mut self.free);
            return Ok(match lines.next_block(BLOCK_BYTES, &mut rows.bytes)? {
                Some(first_line) => {
                    let end_byte = lines.bytes_read();
                    Some(parse_rows(&self.plan, rows, first_line, end_byte))
                }
                None => {
                    self.end = true;
                    None
                }
            });
        };
        loop {
            while !self.end && w.sent - w.next < 2 * w.threads {
                let mut rows = buffers(&mut self.free);
                match lines.next_block(BLOCK_BYTES, &mut rows.bytes)? {
                    Some(first_line) => {
                        let job = (w.sent, rows, first_line, lines.bytes_read());
                        // the workers live as long as the pipeline: the send cannot fail
                        if let Some(jobs) = &w.jobs {
                            let _ = jobs.send(job);
                        }
                        w.sent += 1;
                    }
                    None => self.end = true,
                }
            }
            if let Some(rows) = w.pending.remove(&w.next) {
                w.next += 1;
                return Ok(Some(rows));
            }
            if w.next == w.sent {
                return Ok(None);
            }
            match w.done.recv() {
                Ok((index, rows)) => {
                    w.pending.insert(index, rows);
                }
                // a worker panicked: parse what is left here
                Err(_) => {
                    self.workers = None;
                    return self.next(lines);
                }
            }
        }
    }
}

/// A block's buffers: one handed back, or new ones.
fn buffers(free: &mut Vec<Rows>) -> Rows {
    free.pop().unwrap_or_else(Rows::empty)
}

impl Workers {
    fn spawn(plan: &Arc<Plan>, threads: usize) -> Workers {
        let (jobs, job_rx) = mpsc::sync_channel::<Job>(threads);
        let job_rx = Arc::new(Mutex::new(job_rx));
        let (done_tx, done) = mpsc::channel();
        let handles = (0..threads)
            .map(|_| {
                let (job_rx, done_tx, plan) = (job_rx.clone(), done_tx.clone(), plan.clone());
                std::thread::spawn(move || {
                    loop {
                        let job = job_rx.lock().map(|rx| rx.recv());
                        let Ok(Ok((index, rows, first_line, end_byte))) = job else {
                            return;
                        };
                        let rows = parse_rows(&plan, rows, first_line, end_byte);
                        if done_tx.send((index, rows)).is_err() {
                            return;
                        }
                    }
                })
            })
            .collect();
        Workers {
            jobs: Some(jobs),
            done,
            handles,
            pending: BTreeMap::new(),
            sent: 0,
            next: 0,
            threads,
        }
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        // closing the job queue ends every worker's `recv`
        self.jobs = None;
        for h in self.handles.drain(..) {
            let _ = h.join();
        }
    }
}
