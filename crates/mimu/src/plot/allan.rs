//! The root Allan variance plot (the paper's Figs 2 and 8): log-log OADEV of every channel with
//! its confidence band, the fitted -1/2 (ARW), 0 (B) and +1/2 (RRW) lines over the taus they
//! were fitted on, and the values with units in a legend beside the data. Channels of different
//! units (gyroscopes in deg/s, accelerometers in m/s^2) get a panel each, with its unit.
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;

use super::{
    Axes, Figure, color, dashed, err, key_panel, log_range_padded, loglog_chart, render, stroke_px,
};

/// One channel's curve.
pub struct AllanSeries {
    /// Channel name.
    pub label: String,
    /// Unit of the deviation (the rate unit, e.g. deg/s).
    pub unit: String,
    /// Points (tau s, deviation, lower bound, upper bound).
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Fitted ARW N with its unit: drawn as sigma = N / sqrt(tau).
    pub arw: Option<(f64, String)>,
    /// Fitted RRW K with its unit: drawn as sigma = K sqrt(tau / 3).
    pub rrw: Option<(f64, String)>,
    /// Fitted bias instability B with its unit: drawn as the flat 0.664 B.
    pub bias: Option<(f64, String)>,
    /// The taus \[s\] the terms were fitted on, `(first, last)`: their lines are drawn there
    /// only. `None`: the curve's whole tau range.
    pub fit_taus_s: Option<(f64, f64)>,
}

/// One panel of the figure: the channels of one unit and the ranges of its axes.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The unit of its deviations (the y axis).
    pub unit: String,
    /// Indices of its series.
    pub series: Vec<usize>,
    /// The tau axis \[s\], 0.05 decade beyond the taus.
    pub x: (f64, f64),
    /// The deviation axis (its unit), padded around the bands.
    pub y: (f64, f64),
}

/// The panels of `series`: one per unit, in order of first appearance.
///
/// # Examples
/// ```
/// use mimu::plot::allan::{AllanSeries, panels};
/// let s = |label: &str, unit: &str, dev: f64| AllanSeries {
///     label: label.into(), unit: unit.into(), points: vec![(0.01, dev, 0.9 * dev, 1.1 * dev), (1.0, dev / 10.0, 0.09 * dev, 0.11 * dev)],
///     arw: None, rrw: None, bias: None, fit_taus_s: None };
/// let p = panels(&[s("gx", "deg/s", 0.1), s("ax", "m/s^2", 0.01), s("gy", "deg/s", 0.2)]);
/// assert_eq!(p.len(), 2);
/// assert_eq!((p[0].unit.as_str(), p[0].series.clone()), ("deg/s", vec![0, 2]));
/// assert_eq!((p[1].unit.as_str(), p[1].series.clone()), ("m/s^2", vec![1]));
/// assert!(p[1].y.0 < 0.0009 && p[1].y.1 > 0.011 && p[1].y.1 < 0.1);
/// ```
pub fn panels(series: &[AllanSeries]) -> Vec<Panel> {
    let mut out: Vec<Panel> = Vec::new();
    for (k, s) in series.iter().enumerate() {
        match out.iter_mut().find(|p| p.unit == s.unit) {
            Some(p) => p.series.push(k),
            None => out.push(Panel {
                unit: s.unit.clone(),
                series: vec![k],
                x: (0.0, 0.0),
                y: (0.0, 0.0),
            }),
        }
    }
    for p in &mut out {
        let pts = || p.series.iter().flat_map(|&k| series[k].points.iter());
        // hugging the taus (a decade-rounded axis leaves a decade empty for tau0 = 0.0098 s)
        p.x = log_range_padded(pts().map(|q| q.0), 0.05);
        p.y = log_range_padded(pts().flat_map(|q| [q.2, q.3]), 0.15);
    }
    out
}

/// What a panel's y axis measures, from its unit.
fn quantity(unit: &str) -> &'static str {
    match crate::allan_report::kind_of(unit) {
        crate::allan_report::Kind::Gyro(_) => "gyroscopes",
        crate::allan_report::Kind::Accel(_) => "accelerometers",
        crate::allan_report::Kind::Other => "channels",
    }
}

struct AllanFigure<'a> {
    title: &'a str,
    confidence: f64,
    series: &'a [AllanSeries],
}

fn short(v: f64) -> String {
    format!("{v:.3e}")
}

impl Figure for AllanFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let panels = panels(self.series);
        let (plots, key) = area.split_horizontally(area.dim_in_pixel().0 as i32 * 64 / 100);
        let heights: Vec<u32> = panels
            .iter()
            .map(|p| 200 + 10 * p.series.len() as u32)
            .collect();
        let total: u32 = heights.iter().sum::<u32>().max(1);
        let (h, _) = (plots.dim_in_pixel().1, ());
        let mut rest = plots;
        let mut key_rest = key;
        for (j, p) in panels.iter().enumerate() {
            let px = (h * heights[j] / total) as i32;
            let (this, next) = if j + 1 < panels.len() {
                rest.split_vertically(px)
            } else {
                (rest.clone(), rest.clone())
            };
            let (this_key, next_key) = if j + 1 < panels.len() {
                key_rest.split_vertically(px)
            } else {
                (key_rest.clone(), key_rest.clone())
            };
            let title = if j == 0 {
                format!("{} - {} [{}]", self.title, quantity(&p.unit), p.unit)
            } else {
                format!("{} [{}]", quantity(&p.unit), p.unit)
            };
            self.draw_panel(&this, &this_key, p, &title)?;
            rest = next;
            key_rest = next_key;
        }
        Ok(())
    }
}

/// The lines of the fitted terms of `s` over `taus`.
fn term_lines(s: &AllanSeries, taus: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
    if let Some((n, _)) = &s.arw {
        lines.push(taus.iter().map(|t| (*t, n / t.sqrt())).collect());
    }
    if let Some((kk, _)) = &s.rrw {
        lines.push(taus.iter().map(|t| (*t, kk * (t / 3.0).sqrt())).collect());
    }
    if let Some((b, _)) = &s.bias {
        lines.push(
            taus.iter()
                .map(|t| (*t, b * mimu_allan::fit::BIAS_FACTOR))
                .collect(),
        );
    }
    lines
}

/// The legend text of `s`: its name and fitted values with units.
fn label_of(s: &AllanSeries) -> String {
    let mut label = s.label.clone();
    if let Some((v, u)) = &s.arw {
        label += &format!("  ARW {} {u}", short(*v));
    }
    if let Some((v, u)) = &s.rrw {
        label += &format!("  RRW {} {u}", short(*v));
    }
    if let Some((v, u)) = &s.bias {
        label += &format!("  B {} {u}", short(*v));
    }
    label
}

impl AllanFigure<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        key: &DrawingArea<DB, Shift>,
        p: &Panel,
        title: &str,
    ) -> Result<()> {
        let (x, y) = (p.x, p.y);
        let y_desc = format!("Allan deviation sigma(tau) [{}]", p.unit);
        let axes = Axes {
            title,
            x_desc: "averaging time tau [s]",
            y_desc: &y_desc,
        };
        let mut chart = loglog_chart(area, &axes, x, y)?;
        let inside = |q: &(f64, f64)| q.0 >= x.0 && q.0 <= x.1 && q.1 >= y.0 && q.1 <= y.1;
        let mut entries = Vec::new();
        for (slot, &k) in p.series.iter().enumerate() {
            let s = &self.series[k];
            let c = color(slot);
            let band: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|q| (q.0, q.3))
                .chain(s.points.iter().rev().map(|q| (q.0, q.2)))
                .filter(|q| q.1 > 0.0 && q.1.is_finite())
                .collect();
            if band.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.12))))
                    .map_err(err)?;
            }
            let curve: Vec<(f64, f64)> = s.points.iter().map(|q| (q.0, q.1)).collect();
            let width = stroke_px(slot, p.series.len());
            if dashed(slot) {
                chart
                    .draw_series(DashedLineSeries::new(curve, 10, 4, c.stroke_width(width)))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(curve, c.stroke_width(width)))
                    .map_err(err)?;
            }
            let (t0, t1) = s.fit_taus_s.unwrap_or_else(|| {
                s.points.iter().fold((f64::INFINITY, 0.0f64), |(a, b), q| {
                    (a.min(q.0), b.max(q.0))
                })
            });
            if t1 > t0 && t0 > 0.0 {
                let taus: Vec<f64> = (0..=40)
                    .map(|j| t0 * (t1 / t0).powf(j as f64 / 40.0))
                    .collect();
                for l in term_lines(s, &taus) {
                    let pts: Vec<(f64, f64)> = l.into_iter().filter(inside).collect();
                    if pts.len() >= 2 {
                        chart
                            .draw_series(DashedLineSeries::new(
                                pts,
                                6,
                                4,
                                c.mix(0.9).stroke_width(1),
                            ))
                            .map_err(err)?;
                    }
                }
            }
            // mark the readings: ARW at tau = 1 s, RRW at tau = 3 s (paper eqs 25, 26)
            let mut marks = Vec::new();
            if let Some((n, _)) = &s.arw {
                marks.push((1.0, *n));
            }
            if let Some((kk, _)) = &s.rrw {
                marks.push((3.0, *kk));
            }
            chart
                .draw_series(
                    marks
                        .into_iter()
                        .filter(inside)
                        .map(|q| Circle::new(q, 4, c.filled())),
                )
                .map_err(err)?;
            entries.push((label_of(s), c, dashed(slot)));
        }
        entries.push((
            format!(
                "thin dashed: fitted -1/2 (ARW), 0 (B), +1/2 (RRW) lines over the fitted taus; dots: ARW at 1 s, RRW at 3 s; bands: {:.1} % CI",
                self.confidence * 100.0
            ),
            RGBColor(120, 120, 120),
            true,
        ));
        key_panel(key, &entries)
    }
}

/// Writes the root Allan variance plot of `series` to `path` (.svg or .png).
/// `confidence` is the level of the bands, for the legend.
pub fn plot_allan(path: &Path, title: &str, confidence: f64, series: &[AllanSeries]) -> Result<()> {
    let n = panels(series).len() as u32;
    let height = (560 * n).max(40 * series.len() as u32 + 160);
    render(
        path,
        (1500, height),
        &AllanFigure {
            title,
            confidence,
            series,
        },
    )
}
