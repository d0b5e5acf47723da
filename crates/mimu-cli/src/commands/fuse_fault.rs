//! The events of `mimu fuse --fault-tolerant` ([`mimu::fault_stage`]): every exclusion and
//! readmission printed to stderr and, with `--events PATH`, written as CSV
//! `sample,t_s,imu,axis,action,kind,variance` (t in s from the first frame; variance = the
//! adapted per-sample variance R_i in the log's gyro unit squared at the event). With
//! `--fault-trace PATH`, what the detector computed in every frame for every IMU axis
//! ([`TraceLog`]).
use std::path::{Path, PathBuf};

use crate::messages::message;
use mimu::fault_stage::FaultSummary;
use mimu_core::fault::{ChannelTrace, FaultEvent};
use mimu_io::{CsvWriter, GyroUnit};

const AXES: [&str; 3] = ["x", "y", "z"];

/// Where the events go.
pub struct EventLog {
    out: Option<(PathBuf, CsvWriter)>,
    rate_hz: f64,
    unit: GyroUnit,
}

impl EventLog {
    /// Events to stderr, and to `path` when given.
    pub fn create(path: Option<&Path>, rate_hz: f64, unit: GyroUnit) -> anyhow::Result<Self> {
        let out = match path {
            Some(p) => {
                let mut w = CsvWriter::create(p)?;
                w.line(&format!(
                    "# mimu fuse --fault-tolerant events; t_s in s from the first frame, variance in ({unit})^2"
                ))?;
                w.line("sample,t_s,imu,axis,action,kind,variance")?;
                Some((p.to_path_buf(), w))
            }
            None => None,
        };
        Ok(EventLog { out, rate_hz, unit })
    }

    /// Reports `events`.
    pub fn write(&mut self, events: &[FaultEvent]) -> anyhow::Result<()> {
        for e in events {
            let t = e.time_s(self.rate_hz);
            message!(
                "fault: imu {} axis {} {} ({}) at sample {} = {t:.3} s",
                e.sensor,
                AXES[e.axis],
                e.action,
                e.kind,
                e.sample
            );
            if let Some((_, w)) = self.out.as_mut() {
                w.line(&format!(
                    "{},{t},{},{},{},{},{:e}",
                    e.sample, e.sensor, AXES[e.axis], e.action, e.kind, e.variance
                ))?;
            }
        }
        Ok(())
    }

    /// Closes the event file and prints the summary.
    pub fn finish(self, s: &FaultSummary) -> anyhow::Result<()> {
        message!(
            "fault-tolerant fusion: {} events ({} exclusions) over {} frames",
            s.events,
            s.exclusions,
            s.frames
        );
        for a in &s.axes {
            message!(
                "  imu {} axis {}: {}, per-sample std {:.4} {} (calibrated {:.4}){}",
                a.imu,
                AXES[a.axis],
                if a.included { "included" } else { "excluded" },
                a.std,
                self.unit,
                a.calibrated_std,
                a.kind
                    .as_ref()
                    .map(|k| format!(", {k}"))
                    .unwrap_or_default()
            );
        }
        if let Some((p, w)) = self.out {
            w.finish()?;
            message!("fault events written to {}", p.display());
        }
        Ok(())
    }
}

/// The columns of a mean window in the trace, after its suffix (`_w`, `_w2`, `_w4`).
const WINDOW_COLUMNS: [&str; 5] = ["mean", "se", "common", "own", "ratio"];

/// The detector's statistics, one CSV row per frame and IMU axis:
/// `sample,t_s,imu,axis,included,residual,variance_ratio` and, for each mean window W, W/2
/// and W/4 (suffix `_w`, `_w2`, `_w4`), its weighted mean residual, standard error, common
/// and own disagreement (each in the gyro unit) and its statistic over the alarm threshold
/// (a ratio above 1 alarms; see `mimu_core::fault`).
pub struct TraceLog {
    path: PathBuf,
    out: CsvWriter,
    rate_hz: f64,
    rows: u64,
}

impl TraceLog {
    /// A trace written to `path`, for the mean test's `margins` k (W, W/2, W/4).
    pub fn create(
        path: &Path,
        rate_hz: f64,
        unit: GyroUnit,
        margins: [f64; 3],
    ) -> anyhow::Result<Self> {
        let mut out = CsvWriter::create(path)?;
        out.line(&format!(
            "# mimu fuse --fault-tolerant trace; t_s in s from the first frame; residual, mean, \
             se, common and own in {unit}; ratio = mean^2 / (se^2 + k max(common, own)^2) over \
             its alarm threshold, k = {},{},{} for W,W2,W4; ratios alarm above 1; common = \
             sqrt(c E_w) as this IMU is tested (from 5 IMUs on without its own window mean) \
             (mimu_core::fault)",
            margins[0], margins[1], margins[2]
        ))?;
        let mut header = String::from("sample,t_s,imu,axis,included,residual,variance_ratio");
        for suffix in ["w", "w2", "w4"] {
            for c in WINDOW_COLUMNS {
                header += &format!(",{c}_{suffix}");
            }
        }
        out.line(&header)?;
        Ok(TraceLog {
            path: path.to_path_buf(),
            out,
            rate_hz,
            rows: 0,
        })
    }

    /// The rows of frame `sample`, one per IMU axis (`traces` IMU-major, three per IMU).
    pub fn write(&mut self, sample: u64, traces: &[ChannelTrace]) -> anyhow::Result<()> {
        let t = sample as f64 / self.rate_hz;
        for (k, c) in traces.iter().enumerate() {
            let mut line = format!(
                "{sample},{t:.6},{},{},{},{:.6e},{:.6e}",
                k / 3,
                AXES[k % 3],
                u8::from(c.included),
                c.residual,
                c.variance_ratio
            );
            for w in &c.windows {
                for v in [w.mean, w.std_error, w.common, w.own, w.ratio] {
                    line += &format!(",{v:.6e}");
                }
            }
            self.out.line(&line)?;
            self.rows += 1;
        }
        Ok(())
    }

    /// Closes the trace.
    pub fn finish(self) -> anyhow::Result<()> {
        self.out.finish()?;
        message!(
            "fault trace: {} rows written to {}",
            self.rows,
            self.path.display()
        );
        Ok(())
    }
}
