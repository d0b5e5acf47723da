//! How many threads the multi-tau passes use, and the one work-sharing loop they run on.
//!
//! The deviations of different taus are independent sums over the same read-only phase array,
//! so they are spread over threads (`std::thread::scope`) tau by tau; each tau's sum is computed
//! by the same kernel, in the same order, as on one thread, so the results are bit for bit those
//! of the serial path (see [`crate::dev::overlapping_sums_threads`]).
//!
//! The default thread count is [`default_threads`]: the environment variable [`THREADS_ENV`]
//! (`MIMU_THREADS`) if it holds a positive integer, else the cores the process may use
//! (`std::thread::available_parallelism`) up to [`MAX_DEFAULT_THREADS`].
use std::sync::atomic::{AtomicUsize, Ordering};

/// The environment variable that sets [`default_threads`] (a positive integer).
pub const THREADS_ENV: &str = "MIMU_THREADS";

/// The most threads [`default_threads`] gives without [`THREADS_ENV`]. Every thread's share of
/// the shared sweep reads the whole array from memory once more, so from a few cores on the
/// passes are bound by memory bandwidth. Measured on 2 cores only; the cap is a judgement, not
/// a measurement.
pub const MAX_DEFAULT_THREADS: usize = 8;

/// Work below this many difference terms (about 0.2 ms) stays on the calling thread: starting
/// threads costs tens of microseconds each.
pub const MIN_PARALLEL_TERMS: u64 = 1 << 20;

/// The default number of threads: [`THREADS_ENV`] if set to a positive integer, else the
/// available cores up to [`MAX_DEFAULT_THREADS`] (1 if that cannot be told).
///
/// # Examples
/// ```
/// let t = mimu_allan::threads::default_threads();
/// assert!(t >= 1);
/// ```
pub fn default_threads() -> usize {
    if let Some(n) = std::env::var(THREADS_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
    {
        return n;
    }
    cores().min(MAX_DEFAULT_THREADS)
}

/// `std::thread::available_parallelism`, asked once per process: it reads the cgroup's CPU
/// quota from files, some 60 us a call, more than a short log's whole analysis.
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `threads` as asked (`None`: [`default_threads`]), at least 1.
pub fn resolve(threads: Option<usize>) -> usize {
    threads.unwrap_or_else(default_threads).max(1)
}

/// Runs `work(worker_state, item)` for every item `0..costs.len()` on up to `threads` threads
/// and returns the results in item order. Items are taken from a shared counter, the costliest
/// first (`costs[i]` is item i's estimated cost): the longest-processing-time rule, which keeps
/// the threads within one item of each other and adapts when a core is busy with other work.
/// `init` makes each thread's state once (e.g. the SIMD token of `pulp`); `threads <= 1`, one
/// item, or a total cost below [`MIN_PARALLEL_TERMS`] runs everything on the calling thread.
pub fn map_costed<S, T, I, W>(costs: &[f64], threads: usize, init: I, work: W) -> Vec<T>
where
    T: Send,
    I: Fn() -> S + Sync,
    W: Fn(&mut S, usize) -> T + Sync,
{
    let total: f64 = costs.iter().sum();
    let threads = threads.min(costs.len());
    if threads <= 1 || total < MIN_PARALLEL_TERMS as f64 {
        let mut s = init();
        return (0..costs.len()).map(|i| work(&mut s, i)).collect();
    }
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let next = AtomicUsize::new(0);
    let run = || {
        let mut s = init();
        let mut done = Vec::new();
        loop {
            let j = next.fetch_add(1, Ordering::Relaxed);
            let Some(&i) = order.get(j) else { break };
            done.push((i, work(&mut s, i)));
        }
        done
    };
    let parts: Vec<Vec<(usize, T)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..threads).map(|_| scope.spawn(run)).collect();
        let mut parts = vec![run()];
        for h in handles {
            match h.join() {
                Ok(p) => parts.push(p),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
        parts
    });
    let mut slots: Vec<Option<T>> = (0..costs.len()).map(|_| None).collect();
    for (i, v) in parts.into_iter().flatten() {
        slots[i] = Some(v);
    }
    slots
        .into_iter()
        .map(|v| v.expect("every item is taken by exactly one thread"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_once_in_order_on_any_thread_count() {
        for threads in [1, 2, 3, 8] {
            let costs: Vec<f64> = (0..50).map(|i| ((i * 37) % 11) as f64 * 1e6).collect();
            let out = map_costed(
                &costs,
                threads,
                || 0usize,
                |calls, i| {
                    *calls += 1;
                    i * 2
                },
            );
            assert_eq!(out, (0..50).map(|i| i * 2).collect::<Vec<_>>());
        }
        let none: Vec<u8> = map_costed(&[], 4, || (), |_, _| 0);
        assert!(none.is_empty());
    }

    #[test]
    fn small_work_stays_on_the_calling_thread() {
        let me = std::thread::current().id();
        let out = map_costed(&[10.0; 8], 4, || (), |_, _| std::thread::current().id());
        assert!(out.iter().all(|&id| id == me));
    }

    #[test]
    fn large_work_runs_on_several_threads_at_once() {
        // each item waits for the other: this finishes only if two threads run them together
        let barrier = std::sync::Barrier::new(2);
        let out = map_costed(
            &[1e9, 1e9],
            2,
            || (),
            |_, i| {
                barrier.wait();
                i
            },
        );
        assert_eq!(out, vec![0, 1]);
    }

    #[test]
    fn resolve_is_at_least_one() {
        assert_eq!(resolve(Some(0)), 1);
        assert_eq!(resolve(Some(3)), 3);
        assert!(resolve(None) >= 1);
    }
}
