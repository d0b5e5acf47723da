//! The root Allan variance plot (the paper's Figs 2 and 8): log-log OADEV of every channel with
//! its confidence band, the fitted -1/2 (ARW) and +1/2 (RRW) slope lines, and the values with
//! units in the legend.
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;

use super::{Axes, Figure, color, err, legend, log_range, log_range_padded, loglog_chart, render};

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
        let x = log_range(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().map(|p| p.0)),
        );
        let y = log_range_padded(
            self.series
                .iter()
                .flat_map(|s| s.points.iter().flat_map(|p| [p.2, p.3])),
            0.15,
        );
        let units: Vec<&str> = self.series.iter().map(|s| s.unit.as_str()).collect();
        let unit = if units.windows(2).all(|w| w[0] == w[1]) {
            units.first().copied().unwrap_or("")
        } else {
            "mixed"
        };
        let y_desc = format!("Allan deviation sigma(tau) [{unit}]");
        let axes = Axes {
            title: self.title,
            x_desc: "averaging time tau [s]",
            y_desc: &y_desc,
        };
        let mut chart = loglog_chart(area, &axes, x, y)?;
        let inside = |p: &(f64, f64)| p.0 >= x.0 && p.0 <= x.1 && p.1 >= y.0 && p.1 <= y.1;
        for (k, s) in self.series.iter().enumerate() {
            let c = color(k);
            let band: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|p| (p.0, p.3))
                .chain(s.points.iter().rev().map(|p| (p.0, p.2)))
                .filter(|p| p.1 > 0.0 && p.1.is_finite())
                .collect();
            if band.len() >= 3 {
                chart
                    .draw_series(std::iter::once(Polygon::new(band, c.mix(0.18))))
                    .map_err(err)?;
            }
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
            chart
                .draw_series(LineSeries::new(
                    s.points.iter().map(|p| (p.0, p.1)),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(label)
                .legend(move |(px, py)| {
                    PathElement::new(vec![(px, py), (px + 24, py)], c.stroke_width(3))
                });
            let taus: Vec<f64> = (0..=60)
                .map(|j| x.0 * (x.1 / x.0).powf(j as f64 / 60.0))
                .collect();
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
            for l in lines {
                let pts: Vec<(f64, f64)> = l.into_iter().filter(inside).collect();
                if pts.len() >= 2 {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 8, 5, c.mix(0.8).stroke_width(1)))
                        .map_err(err)?;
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
                        .map(|p| Circle::new(p, 5, c.filled())),
                )
                .map_err(err)?;
        }
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(x.0, y.0), (x.0, y.0)], WHITE)))
            .map_err(err)?
            .label(format!(
                "dashed: fitted -1/2 (ARW), 0 (B), +1/2 (RRW) lines; dots: ARW at 1 s, RRW at 3 s; band: {:.1} % CI",
                self.confidence * 100.0
            ))
            .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 24, py)], BLACK.mix(0.6).stroke_width(1)));
        legend(&mut chart, SeriesLabelPosition::UpperRight)
    }
}

/// Writes the root Allan variance plot of `series` to `path` (.svg or .png).
/// `confidence` is the level of the bands, for the legend.
pub fn plot_allan(path: &Path, title: &str, confidence: f64, series: &[AllanSeries]) -> Result<()> {
    let height = 700 + 22 * series.len() as u32;
    render(
        path,
        (1200, height),
        &AllanFigure {
            title,
            confidence,
            series,
        },
    )
}
