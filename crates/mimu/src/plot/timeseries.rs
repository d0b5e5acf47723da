//! The rate of each sensor against the fused rate over time (the paper's Figs 6-7), with a zoom
//! on a stretch of it. Long logs are reduced to per-column min/max/mean buckets while they
//! stream, so memory stays flat; the zoom keeps its raw samples (at most [`ZOOM_MAX`] per line).
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use mimu_io::table::names::{Quantity, Role};
use mimu_io::table::{TableOptions, TableReader, TimeSource};
use mimu_io::{Location, Reason};

use crate::error::{Result, fail};

use super::{Axes, Figure, color, err, key_panel, lin_range, linear_chart, render};

/// Buckets across the full-duration panel.
pub const BUCKETS: usize = 1400;
/// Most raw points kept per line in the zoom.
pub const ZOOM_MAX: usize = 20_000;

/// An error unless the zoom window `[start, end]` \[s from the first frame\] overlaps the
/// log's `[0, span_s]`.
///
/// # Examples
/// ```
/// use mimu::plot::timeseries::check_zoom;
/// assert!(check_zoom((1.0, 3.0), 10.0).is_ok());
/// assert!(check_zoom((9.0, 12.0), 10.0).is_ok());
/// assert!(check_zoom((12.0, 14.0), 10.0).is_err());
/// assert!(check_zoom((-5.0, -1.0), 10.0).is_err());
/// ```
pub fn check_zoom(zoom: (f64, f64), span_s: f64) -> Result<()> {
    if zoom.0 >= span_s || zoom.1 <= 0.0 {
        fail!(
            "--zoom {} s to {} s is outside the log (0 s to {span_s:.3} s from its first frame)",
            zoom.0,
            zoom.1
        );
    }
    Ok(())
}

/// One bucket of a line: min, max and mean of the samples in it.
#[derive(Clone, Copy, Debug)]
struct Bucket {
    min: f64,
    max: f64,
    sum: f64,
    n: u64,
}

/// One line of the figure, reduced while streaming.
pub struct Line {
    /// Legend label.
    pub label: String,
    buckets: Vec<Bucket>,
    zoom: Vec<(f64, f64)>,
}

/// Accumulates lines over a known time span `[t0, t1]` and zoom window.
pub struct TimeSeries {
    t0: f64,
    t1: f64,
    zoom: (f64, f64),
    /// The sensors' lines.
    pub sensors: Vec<Line>,
    /// The fused line, if any.
    pub fused: Option<Line>,
}

impl Line {
    fn new(label: String) -> Self {
        Line {
            label,
            buckets: vec![
                Bucket {
                    min: f64::INFINITY,
                    max: f64::NEG_INFINITY,
                    sum: 0.0,
                    n: 0
                };
                BUCKETS
            ],
            zoom: Vec::new(),
        }
    }

    fn means(&self, t0: f64, t1: f64) -> Vec<(f64, f64)> {
        let w = (t1 - t0) / BUCKETS as f64;
        self.buckets
            .iter()
            .enumerate()
            .filter(|(_, b)| b.n > 0)
            .map(|(k, b)| (t0 + (k as f64 + 0.5) * w, b.sum / b.n as f64))
            .collect()
    }
}

impl TimeSeries {
    /// A figure over `[t0_s, t1_s]` (relative times, s) with a zoom on `zoom_s`.
    pub fn new(
        sensor_labels: Vec<String>,
        fused: bool,
        t0_s: f64,
        t1_s: f64,
        zoom_s: (f64, f64),
    ) -> Self {
        TimeSeries {
            t0: t0_s,
            t1: t1_s.max(t0_s + 1e-9),
            zoom: zoom_s,
            sensors: sensor_labels.into_iter().map(Line::new).collect(),
            fused: fused.then(|| Line::new("fused".into())),
        }
    }

    fn push_to(line: &mut Line, t0: f64, t1: f64, zoom: (f64, f64), t: f64, v: f64) {
        if !v.is_finite() || t < t0 || t > t1 {
            return;
        }
        if !(t >= t0 - 1e-9 && t <= t1 + 1e-9) {
            // outside the log's span: never clamped into its first or last bucket
            return;
        }
        let k = (((t - t0) / (t1 - t0)) * BUCKETS as f64) as usize;
        let b = &mut line.buckets[k.min(BUCKETS - 1)];
        b.min = b.min.min(v);
        b.max = b.max.max(v);
        b.sum += v;
        b.n += 1;
        if t >= zoom.0 && t <= zoom.1 && line.zoom.len() < ZOOM_MAX {
            line.zoom.push((t, v));
        }
    }

    /// Adds sample `v` of sensor `i` at relative time `t_s` (a time outside the span is left out).
    pub fn push_sensor(&mut self, i: usize, t_s: f64, v: f64) {
        let (t0, t1, zoom) = (self.t0, self.t1, self.zoom);
        if let Some(line) = self.sensors.get_mut(i) {
            Self::push_to(line, t0, t1, zoom, t_s, v);
        }
    }

    /// Adds a fused sample.
    pub fn push_fused(&mut self, t_s: f64, v: f64) {
        let (t0, t1, zoom) = (self.t0, self.t1, self.zoom);
        if let Some(line) = self.fused.as_mut() {
            Self::push_to(line, t0, t1, zoom, t_s, v);
        }
    }

    /// Adds axis `axis` (0 = x) of a fused CSV (any CSV with a time column and gx/gy/gz;
    /// `mimu fuse` writes `t,gx,gy,gz`), its stamps relative to `t0_ns`.
    pub fn push_fused_csv(&mut self, path: &Path, axis: usize, t0_ns: i64) -> Result<()> {
        let mut table = TableReader::open(path, &TableOptions::default())?;
        let col = table
            .columns()
            .iter()
            .position(|c| {
                matches!(c.role, Role::Channel { quantity: Quantity::Gyro, axis: a, .. } if a == axis)
            })
            .ok_or_else(|| {
                mimu_io::Error::content(
                    path,
                    Location::Line(table.header_line()),
                    Reason::BadHeader(format!(
                        "a fused CSV needs a time column and gx, gy, gz (no gyro {} column)",
                        ["x", "y", "z"][axis]
                    )),
                )
            })?;
        if matches!(table.time_source(), TimeSource::None) {
            fail!("{}: a fused CSV needs a time column", path.display());
        }
        let (mut inside, mut first, mut last) = (0u64, f64::INFINITY, f64::NEG_INFINITY);
        while table.next_row()? {
            let t_ns = table.t_ns()?.unwrap_or(0);
            let t = (t_ns - t0_ns) as f64 * 1e-9;
            (first, last) = (first.min(t), last.max(t));
            if t >= self.t0 - 1e-9 && t <= self.t1 + 1e-9 {
                inside += 1;
            }
            self.push_fused(t, table.required(col)?);
        }
        if table.rows() == 0 {
            return Err(table.error(Reason::NoData).into());
        }
        if inside == 0 {
            fail!(
                "{}: its stamps ({first:.3} s to {last:.3} s from the log's first frame) do not \
                 overlap the log ({:.3} s to {:.3} s): is it the fused output of another log?",
                path.display(),
                self.t0,
                self.t1
            );
        }
        Ok(())
    }

    /// Draws the figure to `path` (`.svg` or `.png`).
    pub fn render(&self, path: &Path, title: &str, y_desc: &str) -> Result<()> {
        render(
            path,
            (1400, 1000),
            &TimeSeriesFigure {
                ts: self,
                title,
                y_desc,
            },
        )
    }
}

struct TimeSeriesFigure<'a> {
    ts: &'a TimeSeries,
    title: &'a str,
    y_desc: &'a str,
}

impl Figure for TimeSeriesFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let ts = self.ts;
        // the key beside the top panel, never over the data; the zoom keeps the same width
        let (plots, key) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 260);
        let (top, bottom) = plots.split_vertically(560);
        let mut entries: Vec<(String, RGBColor, bool)> = ts
            .sensors
            .iter()
            .enumerate()
            .map(|(k, line)| (line.label.clone(), color(k + 1), false))
            .collect();
        if ts.fused.is_some() {
            entries.push(("fused".to_string(), BLACK, false));
        }
        key_panel(&key, &entries)?;
        let all = ts.sensors.iter().chain(ts.fused.iter());
        let y = lin_range(all.flat_map(|l| {
            l.buckets
                .iter()
                .filter(|b| b.n > 0)
                .flat_map(|b| [b.min, b.max])
        }));
        let axes = Axes {
            title: self.title,
            x_desc: "time t [s]",
            y_desc: self.y_desc,
        };
        let mut chart = linear_chart(&top, &axes, (ts.t0, ts.t1), y)?;
        let w = (ts.t1 - ts.t0) / BUCKETS as f64;
        for (k, line) in ts.sensors.iter().enumerate() {
            let c = color(k + 1);
            let bars = line
                .buckets
                .iter()
                .enumerate()
                .filter(|(_, b)| b.n > 0)
                .map(|(j, b)| {
                    let t = ts.t0 + (j as f64 + 0.5) * w;
                    PathElement::new(vec![(t, b.min), (t, b.max)], c.mix(0.35))
                });
            chart.draw_series(bars).map_err(err)?;
            chart
                .draw_series(LineSeries::new(
                    line.means(ts.t0, ts.t1),
                    c.mix(0.6).stroke_width(1),
                ))
                .map_err(err)?;
        }
        if let Some(f) = &ts.fused {
            chart
                .draw_series(LineSeries::new(
                    f.means(ts.t0, ts.t1),
                    BLACK.stroke_width(2),
                ))
                .map_err(err)?;
        }
        // The zoom window, marked on the top panel.
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(ts.zoom.0, y.0), (ts.zoom.1.min(ts.t1), y.1)],
                RGBColor(120, 120, 120).mix(0.12).filled(),
            )))
            .map_err(err)?;

        let zy = lin_range(
            ts.sensors
                .iter()
                .chain(ts.fused.iter())
                .flat_map(|l| l.zoom.iter().map(|p| p.1)),
        );
        let ztitle = format!("zoom: {:.2} s to {:.2} s", ts.zoom.0, ts.zoom.1.min(ts.t1));
        let zaxes = Axes {
            title: &ztitle,
            x_desc: "time t [s]",
            y_desc: self.y_desc,
        };
        let mut zoom = linear_chart(
            &bottom,
            &zaxes,
            (ts.zoom.0, ts.zoom.1.min(ts.t1).max(ts.zoom.0 + 1e-9)),
            zy,
        )?;
        for (k, line) in ts.sensors.iter().enumerate() {
            let c = color(k + 1);
            zoom.draw_series(LineSeries::new(
                line.zoom.iter().copied(),
                c.mix(0.6).stroke_width(1),
            ))
            .map_err(err)?;
        }
        if let Some(f) = &ts.fused {
            zoom.draw_series(LineSeries::new(
                f.zoom.iter().copied(),
                BLACK.stroke_width(2),
            ))
            .map_err(err)?;
        }
        Ok(())
    }
}
