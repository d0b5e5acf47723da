//! The one reader of tabular text logs (CSV from any tool) and what it knows about them:
//! the dialect ([`dialect`]), the names people give columns ([`names`]), units in headers
//! ([`units`]), and time read exactly as integer nanoseconds ([`time`]).
mod block;
pub mod bulk;
pub mod dialect;
pub mod names;
mod number;
mod pipeline;
pub use pipeline::thread_count;
mod reader;
mod row;
pub mod time;
pub mod units;

pub use reader::{Column, TIME_PROBE_ROWS, TableOptions, TableReader, TimeSource};
