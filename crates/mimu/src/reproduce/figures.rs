//! The report's figures, as SVG, that the shared `crate::plot` module has no form for: the
//! three-panel Allan deviation plot (Fig 8), the sine through the filter (Fig 5) and the turntable
//! runs (Figs 6-7). Fig 2 uses `crate::plot::allan`. Every axis is labelled with its unit and every
//! series is in a legend.
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;

use super::experiments::{Curve, SineTrace, Trace};
use crate::plot::{Figure, err, log_range, render};

const SENSOR_COLORS: [RGBColor; 4] = [
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
];
const FUSED: RGBColor = RGBColor(0, 0, 0);

fn color_of(k: usize, n: usize) -> RGBColor {
    if k + 1 == n && n > 4 {
        FUSED
    } else {
        SENSOR_COLORS[k % 4]
    }
}

fn allan_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
) -> Result<()> {
    let (x0, x1) = log_range(curves.iter().flat_map(|c| c.tau_s.iter().copied()));
    let (y0, y1) = log_range(
        curves
            .iter()
            .flat_map(|c| c.lo.iter().chain(&c.hi).copied()),
    );
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("averaging time tau (s)")
        .y_desc("Allan deviation (deg/s)")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    let n = curves.len();
    for (k, c) in curves.iter().enumerate() {
        let color = color_of(k, n);
        let band: Vec<(f64, f64)> = c
            .tau_s
            .iter()
            .zip(&c.hi)
            .map(|(t, v)| (*t, *v))
            .chain(c.tau_s.iter().zip(&c.lo).rev().map(|(t, v)| (*t, *v)))
            .filter(|p| p.1 > 0.0)
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(band, color.mix(0.15))))
            .map_err(err)?;
        let width = if color == FUSED { 3 } else { 2 };
        chart
            .draw_series(LineSeries::new(
                c.tau_s.iter().zip(&c.dev).map(|(t, v)| (*t, *v)),
                color.stroke_width(width),
            ))
            .map_err(err)?
            .label(c.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Fig 8: root Allan variance of the static run, one panel per axis: the four sensors and the
/// fused output.
pub fn fig8(path: &Path, per_axis: &[Vec<Curve>], title: &str) -> Result<()> {
    render(path, (1500, 560), &Fig8 { per_axis, title })
}

struct Fig8<'a> {
    per_axis: &'a [Vec<Curve>],
    title: &'a str,
}

impl Figure for Fig8<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let (top, body) = root.split_vertically(40);
        top.titled(self.title, ("sans-serif", 22)).map_err(err)?;
        let panels = body.split_evenly((1, 3));
        for (a, (area, curves)) in panels.iter().zip(self.per_axis).enumerate() {
            allan_panel(area, &format!("{} axis", ["x", "y", "z"][a]), curves)?;
        }
        Ok(())
    }
}

fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    t: &[f64],
    series: &[(String, RGBColor, u32, &[f64])],
) -> Result<()> {
    let x0 = t.first().copied().unwrap_or(0.0);
    let x1 = t.last().copied().unwrap_or(1.0).max(x0 + 1e-9);
    let (mut y0, mut y1) = series
        .iter()
        .flat_map(|s| s.3.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !y0.is_finite() {
        (y0, y1) = (-1.0, 1.0);
    }
    let pad = 0.08 * (y1 - y0).max(1e-6);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(38)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc("rate (deg/s)")
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    for (label, color, width, y) in series {
        let (color, width) = (*color, *width);
        chart
            .draw_series(LineSeries::new(
                t.iter().zip(y.iter()).map(|(a, b)| (*a, *b)),
                color.stroke_width(width),
            ))
            .map_err(err)?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(width.max(2)))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 11))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}

/// Figs 6-7: the z rate of each sensor and of the fused output (N = 30) at three turntable rates.
pub fn turntable(path: &Path, title: &str, traces: &[&Trace]) -> Result<()> {
    let size = (1200, 300 * traces.len() as u32 + 40);
    render(path, size, &Turntable { title, traces })
}

struct Turntable<'a> {
    title: &'a str,
    traces: &'a [&'a Trace],
}

impl Figure for Turntable<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let (title, traces) = (self.title, self.traces);
        let (top, body) = root.split_vertically(40);
        top.titled(title, ("sans-serif", 22)).map_err(err)?;
        for (area, tr) in body.split_evenly((traces.len(), 1)).iter().zip(traces) {
            let mut series: Vec<(String, RGBColor, u32, &[f64])> = tr
                .sensors
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    (
                        format!("Gz{} (bias removed)", i + 1),
                        SENSOR_COLORS[i],
                        1,
                        s.as_slice(),
                    )
                })
                .collect();
            series.push((
                "fused, MMSE + UFIR N = 30".into(),
                FUSED,
                2,
                tr.fused.as_slice(),
            ));
            let every = if tr.t_s.len() > 1 {
                ((tr.t_s[1] - tr.t_s[0]) * 200.0).round()
            } else {
                1.0
            };
            time_panel(
                area,
                &format!(
                    "turntable at {} deg/s (sensors and fused: every {every}th sample shown)",
                    tr.rate_dps
                ),
                &tr.t_s,
                &series,
            )?;
        }
        Ok(())
    }
}

/// Fig 5: the sine and the fused output for each horizon, over two periods and zoomed on a peak.
pub fn fig5(path: &Path, tr: &SineTrace) -> Result<()> {
    render(path, (1400, 560), &Fig5(tr))
}

struct Fig5<'a>(&'a SineTrace);

impl Figure for Fig5<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let tr = self.0;
        let (top, body) = root.split_vertically(40);
        top.titled(
        "Fig 5: 0.5 Hz, 45 deg/s sine through the array, MMSE and UFIR (K = 1) for each horizon N",
        ("sans-serif", 20),
    )
    .map_err(err)?;
        let (left, right) = body.split_horizontally(760);
        let palette = [
            RGBColor(31, 119, 180),
            RGBColor(255, 127, 14),
            RGBColor(44, 160, 44),
            RGBColor(214, 39, 40),
            RGBColor(148, 103, 189),
            RGBColor(140, 86, 75),
        ];
        let mut series: Vec<(String, RGBColor, u32, &[f64])> =
            vec![("true rate".into(), FUSED, 2, tr.truth.as_slice())];
        for (k, (n, y)) in tr.outputs.iter().enumerate() {
            series.push((
                format!("N = {n}"),
                palette[k % palette.len()],
                1,
                y.as_slice(),
            ));
        }
        time_panel(&left, "two periods", &tr.t_s, &series)?;
        // Zoom: from 0.05 s before the last peak of the true rate in the window to 0.2 s after it.
        let peak = tr
            .truth
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(i, _)| i);
        let per_s = tr.t_s.len() as f64 / (tr.t_s.last().unwrap_or(&1.0) - tr.t_s[0]).max(1e-9);
        let lo = peak.saturating_sub((0.05 * per_s) as usize);
        let hi = (peak + (0.2 * per_s) as usize).min(tr.t_s.len());
        let zoom: Vec<(String, RGBColor, u32, &[f64])> = series
            .iter()
            .map(|(l, c, w, y)| (l.clone(), *c, *w, &y[lo..hi]))
            .collect();
        time_panel(
            &right,
            "zoom on a peak: attenuation and lag",
            &tr.t_s[lo..hi],
            &zoom,
        )?;
        Ok(())
    }
}
