//! What a stream of samples has, counted as it is read: messages, span, intervals and gaps,
//! so `mimu info` reports the file, not a grid made from it.

/// Intervals of the first samples used to find the median interval.
const MEDIAN_PROBE: usize = 1024;
/// An interval over this many median intervals is a gap.
pub const GAP_MEDIANS: f64 = 2.5;

/// Counts of one stream (one IMU's file or topic, or a whole table).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StreamStats {
    /// File name or topic.
    pub name: String,
    /// Samples (messages, rows) read.
    pub messages: u64,
    /// First stamp \[ns\].
    pub first_ns: Option<i64>,
    /// Last stamp \[ns\].
    pub last_ns: Option<i64>,
    /// Shortest interval \[ns\].
    pub min_interval_ns: Option<i64>,
    /// Longest interval \[ns\].
    pub max_interval_ns: Option<i64>,
    /// Median interval \[ns\] of the first 1024 intervals.
    pub median_interval_ns: Option<i64>,
    /// Intervals longer than [`GAP_MEDIANS`] median intervals.
    pub gaps: u64,
    probe: Vec<i64>,
}

impl StreamStats {
    /// Empty counts for stream `name`.
    pub fn new(name: &str) -> Self {
        StreamStats {
            name: name.to_string(),
            ..Default::default()
        }
    }

    /// Counts one sample stamped `t_ns`.
    pub fn add(&mut self, t_ns: i64) {
        self.messages += 1;
        if let Some(prev) = self.last_ns {
            let d = t_ns - prev;
            self.min_interval_ns = Some(self.min_interval_ns.map_or(d, |m| m.min(d)));
            self.max_interval_ns = Some(self.max_interval_ns.map_or(d, |m| m.max(d)));
            match self.median_interval_ns {
                Some(m) => self.gaps += u64::from(is_gap(d, m)),
                None => {
                    self.probe.push(d);
                    if self.probe.len() == MEDIAN_PROBE {
                        self.settle();
                    }
                }
            }
        } else {
            self.first_ns = Some(t_ns);
        }
        self.last_ns = Some(t_ns);
    }

    fn settle(&mut self) {
        if self.probe.is_empty() {
            return;
        }
        let mut p = std::mem::take(&mut self.probe);
        let mid = p.len() / 2;
        let m = *p.select_nth_unstable(mid).1;
        self.median_interval_ns = Some(m);
        self.gaps += p.iter().filter(|&&d| is_gap(d, m)).count() as u64;
    }

    /// The counts with the median settled (call when the stream has ended).
    pub fn finished(&self) -> StreamStats {
        let mut s = self.clone();
        s.settle();
        s
    }

    /// Mean rate \[Hz\] over the span, from integer stamps.
    pub fn mean_rate_hz(&self) -> Option<f64> {
        match (self.first_ns, self.last_ns) {
            (Some(a), Some(b)) if b > a && self.messages >= 2 => {
                Some((self.messages - 1) as f64 * 1e9 / (b - a) as f64)
            }
            _ => None,
        }
    }
}

fn is_gap(d: i64, median: i64) -> bool {
    d as f64 > GAP_MEDIANS * median as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_intervals_and_gaps_exactly() {
        let mut s = StreamStats::new("x");
        let mut t = 1_700_000_000_000_000_000i64;
        for k in 0..4000 {
            s.add(t);
            t += if k == 2000 || k == 10 {
                30_000_000
            } else {
                5_000_000
            };
        }
        let f = s.finished();
        assert_eq!(f.messages, 4000);
        assert_eq!(f.median_interval_ns, Some(5_000_000));
        assert_eq!(f.max_interval_ns, Some(30_000_000));
        assert_eq!(f.min_interval_ns, Some(5_000_000));
        assert_eq!(f.gaps, 2);
        let r = f.mean_rate_hz().unwrap();
        assert!((r - 3999.0 * 1e9 / (3997.0 * 5e6 + 2.0 * 30e6)).abs() < 1e-9);
    }
}
