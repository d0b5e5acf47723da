//! The report's figures, as SVG, that the shared `crate::plot` module has no form for: the
//! three-panel Allan deviation plot (Fig 8), the sine through the filter (Fig 5) and the turntable
//! runs (Figs 6-7). Fig 2 uses `crate::plot::allan`. They are drawn on the shared axes
//! (`crate::plot::loglog_chart`, `crate::plot::linear_chart`: a label at every decade and minor
//! ticks, no "-0" tick), in the shared palette; every axis is labelled with its unit and every
//! series is in a key beside or below its panel, never over the data.
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;

use super::experiments::{Curve, SineTrace, Trace};
use crate::plot::{
    Axes, Figure, color, err, key_panel, lin_range, linear_chart, log_range_padded, loglog_chart,
    render, stroke_px,
};

/// The fused output: black, on top of the sensors.
const FUSED: RGBColor = RGBColor(0, 0, 0);

/// The colour of curve `k` of `n`: the shared palette for the sensors, black for the fused
/// output (the last of more than four).
fn color_of(k: usize, n: usize) -> RGBColor {
    if k + 1 == n && n > 4 { FUSED } else { color(k) }
}

/// The key's height below a panel with `entries` entries, px.
fn key_height(entries: usize) -> i32 {
    20 * entries as i32 + 16
}

/// One panel of Fig 8 on `area`, its key on `key` below it.
fn allan_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    key: &DrawingArea<DB, Shift>,
    title: &str,
    curves: &[Curve],
) -> Result<()> {
    let x = log_range_padded(curves.iter().flat_map(|c| c.tau_s.iter().copied()), 0.05);
    let y = log_range_padded(
        curves
            .iter()
            .flat_map(|c| c.lo.iter().chain(&c.hi).copied()),
        0.1,
    );
    let axes = Axes {
        title,
        x_desc: "averaging time tau [s]",
        y_desc: "Allan deviation [deg/s]",
    };
    let mut chart = loglog_chart(area, &axes, x, y)?;
    let n = curves.len();
    let sensors = if n > 4 { n - 1 } else { n };
    let mut entries = Vec::new();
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
        // the sensors from wide to thin (equal curves stay visible), the fused output on top
        let width = if color == FUSED {
            3
        } else {
            stroke_px(k, sensors)
        };
        chart
            .draw_series(LineSeries::new(
                c.tau_s.iter().zip(&c.dev).map(|(t, v)| (*t, *v)),
                color.stroke_width(width),
            ))
            .map_err(err)?;
        entries.push((c.label.clone(), color, false));
    }
    key_panel(key, &entries)
}

/// Fig 8: root Allan variance of the static run, one panel per axis: the four sensors and the
/// fused output, each panel's key below it.
pub fn fig8(path: &Path, per_axis: &[Vec<Curve>], title: &str) -> Result<()> {
    let entries = per_axis.iter().map(Vec::len).max().unwrap_or(0);
    let height = 560 + key_height(entries) as u32;
    render(path, (1500, height), &Fig8 { per_axis, title })
}

struct Fig8<'a> {
    per_axis: &'a [Vec<Curve>],
    title: &'a str,
}

impl Figure for Fig8<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        let (top, body) = root.split_vertically(40);
        top.titled(self.title, ("sans-serif", 22)).map_err(err)?;
        let entries = self.per_axis.iter().map(Vec::len).max().unwrap_or(0);
        let h = body.dim_in_pixel().1 as i32;
        let (plots, keys) = body.split_vertically(h - key_height(entries));
        let panels = plots.split_evenly((1, 3));
        let keys = keys.split_evenly((1, 3));
        for (a, ((area, key), curves)) in panels.iter().zip(&keys).zip(self.per_axis).enumerate() {
            allan_panel(area, key, &format!("{} axis", ["x", "y", "z"][a]), curves)?;
        }
        Ok(())
    }
}

/// A series of a time panel: label, colour, width (px), whether drawn translucent under the
/// others, values.
type TimeSeries<'a> = (String, RGBColor, u32, bool, &'a [f64]);

/// A time panel on `area` with its key on `key`: the translucent series first (the sensors,
/// thin and see-through so that none hides another), the others on top.
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    key: Option<&DrawingArea<DB, Shift>>,
    title: &str,
    t: &[f64],
    series: &[TimeSeries<'_>],
) -> Result<()> {
    let x0 = t.first().copied().unwrap_or(0.0);
    let x1 = t.last().copied().unwrap_or(1.0).max(x0 + 1e-9);
    let y = lin_range(series.iter().flat_map(|s| s.4.iter().copied()));
    let axes = Axes {
        title,
        x_desc: "time [s]",
        y_desc: "rate [deg/s]",
    };
    let mut chart = linear_chart(area, &axes, (x0, x1), y)?;
    for pass in [true, false] {
        for (_, color, width, under, v) in series.iter().filter(|s| s.3 == pass) {
            let style = if *under {
                color.mix(0.55).stroke_width(*width)
            } else {
                color.stroke_width(*width)
            };
            chart
                .draw_series(LineSeries::new(
                    t.iter().zip(v.iter()).map(|(a, b)| (*a, *b)),
                    style,
                ))
                .map_err(err)?;
        }
    }
    let Some(key) = key else {
        return Ok(());
    };
    let entries: Vec<(String, RGBColor, bool)> = series
        .iter()
        .map(|(label, color, _, _, _)| (label.clone(), *color, false))
        .collect();
    key_panel(key, &entries)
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
            // the key beside the panel, out of the data
            let (plot, key) = area.split_horizontally(area.dim_in_pixel().0 as i32 - 250);
            let mut series: Vec<TimeSeries<'_>> = tr
                .sensors
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    (
                        format!("Gz{} (bias removed)", i + 1),
                        color(i),
                        1,
                        true,
                        s.as_slice(),
                    )
                })
                .collect();
            series.push((
                "fused, MMSE + UFIR N = 30".into(),
                FUSED,
                2,
                false,
                tr.fused.as_slice(),
            ));
            let every = if tr.t_s.len() > 1 {
                ((tr.t_s[1] - tr.t_s[0]) * 200.0).round()
            } else {
                1.0
            };
            time_panel(
                &plot,
                Some(&key),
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
    let height = 560 + key_height(tr.outputs.len() + 1) as u32;
    render(path, (1400, height), &Fig5(tr))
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
        let h = body.dim_in_pixel().1 as i32;
        let (plots, keys) = body.split_vertically(h - key_height(tr.outputs.len() + 1));
        let (left, right) = plots.split_horizontally(760);
        // the truth wide and grey underneath, each horizon's output on top of it
        let mut series: Vec<TimeSeries<'_>> = vec![(
            "true rate".into(),
            RGBColor(150, 150, 150),
            5,
            false,
            tr.truth.as_slice(),
        )];
        for (k, (n, y)) in tr.outputs.iter().enumerate() {
            series.push((format!("N = {n}"), color(k), 2, false, y.as_slice()));
        }
        // both panels show the same series: one key, under the left one
        time_panel(&left, Some(&keys), "two periods", &tr.t_s, &series)?;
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
        let zoom: Vec<TimeSeries<'_>> = series
            .iter()
            .map(|(l, c, w, u, y)| (l.clone(), *c, *w, *u, &y[lo..hi]))
            .collect();
        time_panel(
            &right,
            None,
            "zoom on a peak: attenuation and lag",
            &tr.t_s[lo..hi],
            &zoom,
        )?;
        Ok(())
    }
}
