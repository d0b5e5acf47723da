//! What is in a log, in one streaming pass with flat memory: per IMU and axis the mean and std
//! (the core's Welford accumulator), saturated samples at the part's clip level, stuck runs and
//! invalid samples; the sample intervals; and for imucal-style sections the duration, mean rate
//! and integrated angle (trapezoidal rule, bias-corrected with a calibration's biases).
use mimu_core::calib::Welford;
use mimu_io::{Frame, FrameReader};

use crate::calibrate::Section;
use crate::error::{Result, fail};

/// What to look for.
#[derive(Debug, Clone, PartialEq)]
pub struct InfoOptions {
    /// |gyro| at or above this (log unit) counts as saturated.
    pub saturation_threshold: f64,
    /// A run of identical 3-axis readings at least this long \[s\] counts as stuck.
    pub stuck_s: f64,
    /// Sections to integrate.
    pub sections: Vec<Section>,
    /// Per IMU bias removed before integrating the sections \[log unit\].
    pub bias: Vec<[f64; 3]>,
}

/// Counts of one IMU.
#[derive(Debug, Clone)]
pub struct ImuStats {
    /// Gyro mean and variance per axis.
    pub gyro: [Welford<f64>; 3],
    /// Accelerometer mean and variance per axis.
    pub accel: [Welford<f64>; 3],
    /// Samples at or beyond the clip level.
    pub saturated: u64,
    /// Samples marked invalid.
    pub invalid: u64,
    run: u64,
    /// The longest run of identical readings, samples.
    pub longest_run: u64,
    /// Runs of identical readings at least `stuck_s` long.
    pub stuck_runs: u64,
    last: Option<[f64; 3]>,
}

/// One section integrated.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionStats {
    /// Its name.
    pub name: String,
    /// First sample index.
    pub start: u64,
    /// One past the last.
    pub end: u64,
    /// Integrated angle per IMU and axis \[angle unit of the log\].
    pub angle: Vec<[f64; 3]>,
    /// Sum of the bias-corrected rates per IMU and axis.
    pub sum: Vec<[f64; 3]>,
    /// Frames in it.
    pub count: u64,
    prev: Option<(f64, Vec<[f64; 3]>)>,
    /// First frame time \[s from the log's first frame\].
    pub t_first: f64,
    /// Last frame time \[s from the log's first frame\].
    pub t_last: f64,
}

/// The log summed up.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Frames read.
    pub frames: u64,
    /// Span from the first to the last frame \[s\].
    pub duration_s: f64,
    /// Frame intervals \[s\].
    pub dt: Welford<f64>,
    /// Shortest frame interval \[s\].
    pub dt_min: f64,
    /// Longest frame interval \[s\].
    pub dt_max: f64,
    /// Intervals longer than 1.5 nominal periods (when the log states its rate).
    pub dts_over: u64,
    /// Per IMU.
    pub imus: Vec<ImuStats>,
    /// Per section.
    pub sections: Vec<SectionStats>,
}

/// Reads the whole log once. `progress` gets the bytes read now and then.
pub fn summarize(
    reader: &mut dyn FrameReader,
    options: &InfoOptions,
    progress: &mut dyn FnMut(u64),
) -> Result<Summary> {
    let meta = reader.meta().clone();
    let n = meta.imu_count;
    let full_scale = options.saturation_threshold;
    let bias = &options.bias;
    let mut sections: Vec<SectionStats> = options
        .sections
        .iter()
        .map(|s| SectionStats {
            name: s.name.clone(),
            start: s.start,
            end: s.end,
            angle: vec![[0.0; 3]; n],
            sum: vec![[0.0; 3]; n],
            count: 0,
            prev: None,
            t_first: 0.0,
            t_last: 0.0,
        })
        .collect();
    let empty = ImuStats {
        gyro: [Welford::new(); 3],
        accel: [Welford::new(); 3],
        saturated: 0,
        invalid: 0,
        run: 0,
        longest_run: 0,
        stuck_runs: 0,
        last: None,
    };
    let mut imus = vec![empty; n];
    let mut dt = Welford::<f64>::new();
    let (mut dt_min, mut dt_max) = (f64::INFINITY, 0.0f64);
    let mut frame = Frame::for_meta(&meta);
    let mut t_first = None;
    let mut t_prev = 0.0;
    let mut frames: u64 = 0;
    let mut dts_over: u64 = 0;
    let nominal_period = meta.nominal_rate_hz.map(|r| 1.0 / r);
    let stuck_samples = meta
        .nominal_rate_hz
        .map(|r| (options.stuck_s * r).ceil() as u64)
        .unwrap_or(200);
    let mut t0_ns = None;
    while reader.next_frame(&mut frame)? {
        // seconds from the first frame, from integer stamps
        let t_s = (frame.t_ns - *t0_ns.get_or_insert(frame.t_ns)) as f64 * 1e-9;
        if let Some(_t0) = t_first {
            let d = t_s - t_prev;
            dt.push(d);
            dt_min = dt_min.min(d);
            dt_max = dt_max.max(d);
            if let Some(p) = nominal_period
                && d > 1.5 * p
            {
                dts_over += 1;
            }
        } else {
            t_first = Some(t_s);
        }
        t_prev = t_s;
        for (i, s) in imus.iter_mut().enumerate() {
            if !frame.valid[i] {
                s.invalid += 1;
                s.last = None;
                s.run = 0;
                continue;
            }
            let g = frame.gyro[i];
            for a in 0..3 {
                s.gyro[a].push(g[a]);
                if let Some(acc) = frame.accel.get(i) {
                    s.accel[a].push(acc[a]);
                }
            }
            if g.iter().any(|v| v.abs() >= full_scale) {
                s.saturated += 1;
            }
            if s.last == Some(g) {
                s.run += 1;
                if s.run + 1 == stuck_samples {
                    s.stuck_runs += 1;
                }
            } else {
                s.run = 0;
            }
            s.longest_run = s.longest_run.max(s.run + 1);
            s.last = Some(g);
        }
        for sec in sections.iter_mut() {
            if frames < sec.start || frames >= sec.end {
                continue;
            }
            if sec.count == 0 {
                sec.t_first = t_s;
            }
            sec.count += 1;
            sec.t_last = t_s;
            let corrected: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let g = frame.gyro[i];
                    [g[0] - bias[i][0], g[1] - bias[i][1], g[2] - bias[i][2]]
                })
                .collect();
            if let Some((tp, prev)) = &sec.prev {
                let h = t_s - tp;
                for i in 0..n {
                    for a in 0..3 {
                        // Trapezoidal rule.
                        sec.angle[i][a] += 0.5 * h * (prev[i][a] + corrected[i][a]);
                    }
                }
            }
            for i in 0..n {
                for a in 0..3 {
                    sec.sum[i][a] += corrected[i][a];
                }
            }
            sec.prev = Some((t_s, corrected));
        }
        frames += 1;
        if frames.is_multiple_of(65_536) {
            progress(reader.bytes_read());
        }
    }
    let Some(t0) = t_first else {
        fail!("no frames");
    };
    Ok(Summary {
        frames,
        duration_s: t_prev - t0,
        dt,
        dt_min,
        dt_max,
        dts_over,
        imus,
        sections,
    })
}
