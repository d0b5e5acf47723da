//! The events of `mimu fuse --fault-tolerant` ([`mimu::fault_stage`]): every exclusion and
//! readmission printed to stderr and, with `--events PATH`, written as CSV
//! `sample,t_s,imu,axis,action,kind,variance` (t in s from the first frame; variance = the
//! adapted per-sample variance R_i in the log's gyro unit squared at the event).
use std::path::{Path, PathBuf};

use mimu::fault_stage::FaultSummary;
use mimu_core::fault::FaultEvent;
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
            eprintln!(
                "fault: imu {} axis {} {} ({}) at sample {} = {t:.3} s",
                e.sensor, AXES[e.axis], e.action, e.kind, e.sample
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
        eprintln!(
            "fault-tolerant fusion: {} events ({} exclusions) over {} frames",
            s.events, s.exclusions, s.frames
        );
        for a in &s.axes {
            eprintln!(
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
            eprintln!("fault events written to {}", p.display());
        }
        Ok(())
    }
}
