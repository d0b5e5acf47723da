//! Times the library on a raw little-endian f64 rate file (numpy's `tofile`), for
//! bench/allan/run.sh: `oadev_speed FILE RATE_HZ TAUS_FILE [--channels K] [--repeat R]
//! [--threads T]`.
//!
//! Each single-thread figure is the fastest of R runs (default 1), as `timeit` reports, since
//! on a shared machine a run can only be slowed down by other work, never sped up.
//!
//! Prints one JSON line: `phase_s` (integrating the rate samples to phase), `oadev_s` (that
//! integration plus the OADEV values at the taus in TAUS_FILE, one per line, one thread: the
//! same work as `allantools.oadev(y, data_type="freq", taus=...)`), `full_s` (the integration
//! plus the whole analysis: values, noise identification, edf and bounds, one thread, and the
//! weighted noise fit), `oadev_cpu_s` (the thread's CPU time for `oadev_s`); `oadev_par_s` and
//! `full_par_s`, the same as `oadev_s` and `full_s` with the taus spread over `threads` threads
//! (`--threads T`, default [`mimu_allan::threads::default_threads`]; the rate -> phase
//! integration stays on one thread); and with `--channels K` the time `channels_s` of
//! [`analyze_many`] on K channels (K copies of the file's data) on all cores.
use std::time::Instant;

use mimu_allan::dev::{deviations_at, deviations_at_threads};
use mimu_allan::fit::{TermUnits, weighted_fit};
use mimu_allan::{Deviation, Options, Phase, TauGrid, analyze, analyze_many, analyze_threads};

/// CPU time of the calling thread in seconds, from Linux's `/proc/thread-self/schedstat`
/// (NaN elsewhere): on a shared machine the wall time also counts the time other processes
/// had the core.
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        return Err("usage: oadev_speed FILE RATE_HZ TAUS_FILE [--channels K]".into());
    }
    let rate: f64 = args[2].parse()?;
    let taus: Vec<f64> = std::fs::read_to_string(&args[3])?
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.trim().parse())
        .collect::<Result<_, _>>()?;
    let flag = |name: &str, default: usize| -> Result<usize, Box<dyn std::error::Error>> {
        match args.iter().position(|a| a == name) {
            Some(i) => Ok(args
                .get(i + 1)
                .ok_or(format!("{name} needs a value"))?
                .parse()?),
            None => Ok(default),
        }
    };
    let channels = flag("--channels", 0)?;
    let repeat = flag("--repeat", 1)?.max(1);
    let threads = flag("--threads", mimu_allan::threads::default_threads())?.max(1);
    let read = || -> Result<Vec<f64>, Box<dyn std::error::Error>> {
        let bytes = std::fs::read(&args[1])?;
        Ok(bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect())
    };
    let y = read()?;
    let n = y.len();
    let ms: Vec<u64> = taus.iter().map(|t| (t * rate).round() as u64).collect();
    let opts = Options {
        deviations: vec![Deviation::Oadev],
        taus: TauGrid::Explicit(taus.clone()),
        confidence: 0.683,
    };
    let (mut phase_s, mut oadev_s, mut oadev_cpu_s, mut full_s) =
        (f64::MAX, f64::MAX, f64::MAX, f64::MAX);
    let (mut oadev_par_s, mut full_par_s) = (f64::MAX, f64::MAX);
    let mut same = true;
    let mut values = Vec::new();
    let mut arw = f64::NAN;
    for _ in 0..repeat {
        let y = y.clone();
        let c0 = thread_cpu_s();
        let t0 = Instant::now();
        let phase = Phase::from_rate(y, rate)?;
        let p_s = t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        values = deviations_at(phase.samples(), phase.tau0_s(), Deviation::Oadev, &ms);
        oadev_s = oadev_s.min(p_s + t1.elapsed().as_secs_f64());
        oadev_cpu_s = oadev_cpu_s.min(thread_cpu_s() - c0);
        phase_s = phase_s.min(p_s);
        let t2 = Instant::now();
        let a = analyze(&phase, &opts)?;
        let fit = weighted_fit(
            &a.curves[0].points,
            0.683,
            &TermUnits::for_rate_unit("deg/s"),
        );
        full_s = full_s.min(p_s + t2.elapsed().as_secs_f64());
        arw = fit.arw.value.unwrap_or(f64::NAN);
        let t3 = Instant::now();
        let par = deviations_at_threads(
            phase.samples(),
            phase.tau0_s(),
            Deviation::Oadev,
            &ms,
            threads,
        );
        oadev_par_s = oadev_par_s.min(p_s + t3.elapsed().as_secs_f64());
        let t4 = Instant::now();
        let a_par = analyze_threads(&phase, &opts, threads)?;
        let _ = weighted_fit(
            &a_par.curves[0].points,
            0.683,
            &TermUnits::for_rate_unit("deg/s"),
        );
        full_par_s = full_par_s.min(p_s + t4.elapsed().as_secs_f64());
        same &= par == values && a_par == a;
    }
    drop(y);
    let checksum: f64 = values.iter().map(|v| v.0).sum();
    let mut line = format!(
        "{{\"samples\": {n}, \"taus\": {}, \"phase_s\": {phase_s:.4}, \"oadev_s\": {oadev_s:.4}, \"oadev_cpu_s\": {oadev_cpu_s:.4}, \"full_s\": {full_s:.4}, \"oadev_par_s\": {oadev_par_s:.4}, \"full_par_s\": {full_par_s:.4}, \"par_threads\": {threads}, \"par_equal\": {same}, \"arw\": {:e}, \"checksum\": {checksum:e}",
        ms.len(),
        arw
    );
    if channels > 0 {
        let mut phases = Vec::with_capacity(channels);
        for _ in 0..channels {
            phases.push(Phase::from_rate(read()?, rate)?);
        }
        let t3 = Instant::now();
        let results = analyze_many(&phases, &opts);
        for r in &results {
            let a = r.as_ref().map_err(|e| e.to_string())?;
            let _ = weighted_fit(
                &a.curves[0].points,
                0.683,
                &TermUnits::for_rate_unit("deg/s"),
            );
        }
        let channels_s = t3.elapsed().as_secs_f64();
        let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
        line += &format!(
            ", \"channels\": {channels}, \"channels_s\": {channels_s:.4}, \"threads\": {threads}"
        );
    }
    println!("{line}}}");
    Ok(())
}
