//! The fault-tolerant layer 1 of `mimu_core::fault` in place of the plain MMSE fuser, then
//! (method `mmse-ufir`) the same per-axis UFIR filter as the chain. Events are kept for the
//! caller to report.
use mimu_core::calib::SensorCalib;
use mimu_core::fault::{ChannelTrace, FaultAction, FaultConfig, FaultEvent, FaultTolerantFuser};
use mimu_core::ufir::PolyUfirVec;
use mimu_io::GyroUnit;

use crate::error::{Error, Result, fail};
use crate::methods::MAX_IMUS;
use crate::pipeline::{Method, PipelineConfig};

/// Test window W of the detector, samples.
pub const WINDOW: usize = 64;

/// The fault-tolerant stage.
pub struct FaultStage {
    fuser: Box<FaultTolerantFuser<f64, MAX_IMUS, WINDOW>>,
    filters: Option<[PolyUfirVec<f64>; 3]>,
    body: Vec<[f64; 3]>,
    pending: Vec<FaultEvent>,
    events: u64,
    exclusions: u64,
}

/// One IMU axis whose adapted variance left its calibration by more than 50 %, or which is
/// excluded at the end.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisStatus {
    /// IMU.
    pub imu: usize,
    /// Axis (0 = x).
    pub axis: usize,
    /// Whether it is in the fusion.
    pub included: bool,
    /// Adapted per-sample std \[log unit\].
    pub std: f64,
    /// Calibrated per-sample std \[log unit\].
    pub calibrated_std: f64,
    /// The fault kind, if one was detected.
    pub kind: Option<String>,
}

/// What the fault stage saw over the run.
#[derive(Debug, Clone, PartialEq)]
pub struct FaultSummary {
    /// Events (exclusions and readmissions).
    pub events: u64,
    /// Exclusions.
    pub exclusions: u64,
    /// Frames processed.
    pub frames: u64,
    /// The axes worth reporting.
    pub axes: Vec<AxisStatus>,
}

impl FaultStage {
    /// The stage of `config` for `sensors` (bias, rotation, R_i in the log's unit) at
    /// `rate_hz`: its method (`mmse-ufir` or `mmse`), filter, readings' time-alignment error
    /// ([`FaultConfig::stamp_error_s`]) and mean-test margins ([`FaultConfig::mean_margins`]).
    pub fn new(
        config: &PipelineConfig,
        sensors: &[SensorCalib<f64>],
        rate_hz: f64,
        unit: GyroUnit,
    ) -> Result<Self> {
        let filter = config.filter;
        let filters = match config.method {
            Method::MmseUfir => {
                let f = PolyUfirVec::<f64>::new(filter).map_err(|e| {
                    Error::invalid(format!(
                        "--order {} --horizon {} --shift {}: {e}",
                        filter.order, filter.horizon, filter.shift
                    ))
                })?;
                Some([f.clone(), f.clone(), f])
            }
            Method::Mmse => None,
            _ => fail!("--fault-tolerant needs --method mmse-ufir or mmse"),
        };
        let mut cfg = FaultConfig::new(rate_hz);
        cfg.saturation_dps *= GyroUnit::DegPerS.factor_to(unit);
        cfg.stamp_error_s = config.stamp_error_s;
        cfg.mean_margins = config.fault_margins;
        let var: Vec<[f64; 3]> = sensors.iter().map(|s| s.variance_dps2).collect();
        let fuser = Box::new(
            FaultTolerantFuser::new(&var, cfg)
                .map_err(|e| Error::invalid(format!("--fault-tolerant: {e}")))?,
        );
        Ok(Self {
            fuser,
            filters,
            body: vec![[0.0; 3]; sensors.len()],
            pending: Vec::new(),
            events: 0,
            exclusions: 0,
        })
    }

    /// One frame: bias removal and rotation, fault-tolerant fusion, the UFIR filter. `None`
    /// when an axis has no usable IMU in this frame. With a shift p the filtered rate of frame
    /// n estimates `x_{n+p}`; [`crate::pipeline::Pipeline::step`] stamps it, as it stamps the
    /// chain's. The events and [`Self::trace`] are layer 1's, of frame n itself.
    pub fn process(
        &mut self,
        raw: &[[f64; 3]],
        valid: &[[bool; 3]],
        sensors: &[SensorCalib<f64>],
    ) -> Result<Option<[f64; 3]>> {
        for (b, (s, y)) in self.body.iter_mut().zip(sensors.iter().zip(raw)) {
            *b = s.correct(*y);
        }
        let f = self
            .fuser
            .process_frame(&self.body, valid)
            .map_err(|e| Error::invalid(e.to_string()))?;
        for e in self.fuser.events() {
            self.events += 1;
            if e.action == FaultAction::Excluded {
                self.exclusions += 1;
            }
            self.pending.push(e);
        }
        if !f.all_valid() {
            return Ok(None);
        }
        Ok(Some(match self.filters.as_mut() {
            Some(fl) => [0, 1, 2].map(|a| fl[a].push(f.rate[a])),
            None => f.rate,
        }))
    }

    /// The detector's view of every IMU axis after the last frame (IMU-major: `3 imu + axis`),
    /// with the sample index of that frame; `None` before the first frame.
    pub fn trace(&self) -> Option<(u64, Vec<ChannelTrace>)> {
        let sample = self.fuser.samples().checked_sub(1)?;
        let rows = (0..self.fuser.n_sensors())
            .flat_map(|i| (0..3).map(move |a| (i, a)))
            .map(|(i, a)| self.fuser.trace(i, a))
            .collect::<Option<Vec<_>>>()?;
        Some((sample, rows))
    }

    /// The events since the last call.
    pub fn take_events(&mut self) -> Vec<FaultEvent> {
        std::mem::take(&mut self.pending)
    }

    /// The run so far: events, and each IMU axis whose adapted variance left its calibration
    /// by more than 50 % or that is excluded.
    pub fn summary(&self) -> FaultSummary {
        let mut axes = Vec::new();
        for i in 0..self.fuser.n_sensors() {
            for a in 0..3 {
                let Some(s) = self.fuser.status(i, a) else {
                    continue;
                };
                let ratio = s.variance / s.calibrated_variance;
                if !(0.67..=1.5).contains(&ratio) || !s.included {
                    axes.push(AxisStatus {
                        imu: i,
                        axis: a,
                        included: s.included,
                        std: s.variance.sqrt(),
                        calibrated_std: s.calibrated_variance.sqrt(),
                        kind: s.kind.map(|k| k.to_string()),
                    });
                }
            }
        }
        FaultSummary {
            events: self.events,
            exclusions: self.exclusions,
            frames: self.fuser.samples(),
            axes,
        }
    }
}
