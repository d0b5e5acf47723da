//! Text parsing speed of the one table reader: reads a CSV (or plain numbers) whole through
//! `TableReader::read_blocks` on 1 thread and on every core, and row by row through
//! `TableReader::next_row` (what `mimu fuse`, `convert` and `info` use), best of `--repeat`
//! runs each; prints JSON with seconds, CPU seconds and MB/s. Used by `bench/allan/bench.py`.
//!
//! Usage: parse_speed FILE [--repeat N]
use std::path::{Path, PathBuf};
use std::time::Instant;

use mimu_io::table::{TableOptions, TableReader, TimeSource};

fn cpu_s() -> f64 {
    // user + system time of this process, from /proc/self/stat (ticks of 1/100 s)
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

fn open(path: &Path, threads: usize) -> TableReader {
    let options = TableOptions {
        threads,
        ..TableOptions::default()
    };
    TableReader::open(path, &options).unwrap_or_else(|e| panic!("{e}"))
}

fn channels(t: &TableReader) -> Vec<usize> {
    let time = match t.time_source() {
        TimeSource::Column { index, .. } => Some(*index),
        _ => None,
    };
    (0..t.columns().len())
        .filter(|&k| Some(k) != time)
        .collect()
}

/// A checksum of every value's bits (nothing is optimised away, and the readers must agree to
/// the bit), and the rows.
fn whole(path: &Path, threads: usize) -> (u64, u64) {
    let mut t = open(path, threads);
    let wanted = channels(&t);
    let mut sum = 0u64;
    t.read_blocks(&wanted, threads, |b| {
        for c in &b.values {
            for v in c {
                sum = sum.wrapping_add(v.to_bits());
            }
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    (sum, t.rows())
}

fn rows(path: &Path, threads: usize) -> (u64, u64) {
    let mut t = open(path, threads);
    let wanted = channels(&t);
    t.read_only(&wanted);
    let mut sum = 0u64;
    while t.next_row().unwrap_or_else(|e| panic!("{e}")) {
        for &k in &wanted {
            let v = t.number(k).unwrap_or_else(|e| panic!("{e}")).unwrap_or(0.0);
            sum = sum.wrapping_add(v.to_bits());
        }
    }
    (sum, t.rows())
}

fn best(repeat: usize, f: impl Fn() -> (u64, u64)) -> (f64, f64, u64, u64) {
    let (mut wall, mut cpu, mut out) = (f64::INFINITY, f64::INFINITY, (0, 0));
    for _ in 0..repeat {
        let (t, c) = (Instant::now(), cpu_s());
        out = f();
        wall = wall.min(t.elapsed().as_secs_f64());
        cpu = cpu.min(cpu_s() - c);
    }
    (wall, cpu, out.0, out.1)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let path = PathBuf::from(args.next().expect("usage: parse_speed FILE [--repeat N]"));
    let mut repeat = 5;
    while let Some(a) = args.next() {
        if a == "--repeat" {
            repeat = args.next().and_then(|v| v.parse().ok()).unwrap_or(5);
        }
    }
    let mb = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0) as f64 / 1e6;
    let cores = mimu_io::table::thread_count(0);
    let (w1, c1, s1, n) = best(repeat, || whole(&path, 1));
    let (wn, cn, sn, _) = best(repeat, || whole(&path, 0));
    let (wr, cr, sr, _) = best(repeat, || rows(&path, 0));
    assert!(s1 == sn && s1 == sr, "the readers disagree: {s1} {sn} {sr}");
    println!(
        "{{\"mb\": {mb:.3}, \"rows\": {n}, \"cores\": {cores}, \
         \"whole_1_s\": {w1:.4}, \"whole_1_cpu_s\": {c1:.4}, \"whole_1_mb_s\": {:.1}, \
         \"whole_all_s\": {wn:.4}, \"whole_all_cpu_s\": {cn:.4}, \"whole_all_mb_s\": {:.1}, \
         \"rows_all_s\": {wr:.4}, \"rows_all_cpu_s\": {cr:.4}, \"rows_all_mb_s\": {:.1}}}",
        mb / w1,
        mb / wn,
        mb / wr
    );
}
