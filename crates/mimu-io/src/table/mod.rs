//! The one reader of tabular text logs (CSV from any tool) and what it knows about them:
//! the dialect ([`dialect`]), the names people give columns ([`names`]), units in headers
//! ([`units`]), and time read exactly as integer nanoseconds ([`time`]).
//!
//! How the rows are read, fast: past the header the file is cut into blocks of whole lines
//! (`pipeline.rs`), parsed on worker threads and handed back in file order; within a block
//! (`block.rs`) each line first tries the fast path of plain numeric rows (`fast.rs`,
//! settled once per block: decimals scanned eight digits at a time and converted by Clinger's
//! exact rule, `number.rs`), and any other line goes through the full rules, which also give
//! the errors. Both paths round correctly, so a value never depends on which read it (tested
//! line by line on generated text). [`bulk`] hands whole columns to `mimu allan`; the
//! streaming [`TableReader::next_row`] serves the same blocks row by row to the frame readers
//! (`mimu fuse`, `convert`, `info`, `calibrate`).
mod block;
pub mod bulk;
pub mod dialect;
mod fast;
pub mod names;
mod number;
mod pipeline;
pub use pipeline::thread_count;
mod reader;
mod row;
pub mod time;
pub mod units;

pub use reader::{Column, TIME_PROBE_ROWS, TableOptions, TableReader, TimeSource};
