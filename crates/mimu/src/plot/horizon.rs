//! `mimu horizon --plot`: in the style of the paper's Fig 5, the expected input sine and the
//! UFIR output for the chosen horizons (steady state, noiseless), beside the error budget over N
//! (tracking RMS, output noise, predicted total) with the three choices marked.
use std::path::Path;

use mimu_core::horizon::Candidate;
use mimu_core::ufir::polynomial_taps;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};

use super::{
    Axes, Figure, color, err, key_panel, lin_range, linear_chart, log_range, loglog_chart, render,
};

/// What the figure shows.
pub struct HorizonFigure {
    /// Sample rate, Hz.
    pub rate_hz: f64,
    /// K.
    pub order: usize,
    /// Input frequency, Hz (no left panel without it).
    pub freq_hz: Option<f64>,
    /// Input amplitude, deg/s.
    pub amplitude_dps: f64,
    /// The table.
    pub candidates: Vec<Candidate>,
    /// The rules' names and choices.
    pub chosen: [(&'static str, Option<usize>); 3],
}

/// Writes the figure (SVG or PNG by extension).
pub fn write(path: &Path, fig: &HorizonFigure) -> Result<()> {
    render(path, (1400, 700), fig)
}

impl HorizonFigure {
    /// The chosen horizons, each once: the names of the rules that chose it (comma
    /// separated), N, and the index of the first of them (its colour).
    fn horizons(&self) -> Vec<(String, usize, usize)> {
        let mut out: Vec<(String, usize, usize)> = Vec::new();
        for (k, (name, n)) in self.chosen.iter().enumerate() {
            if let Some(n) = *n {
                match out.iter_mut().find(|h| h.1 == n) {
                    Some(h) => h.0.push_str(&format!(", {name}")),
                    None => out.push((name.to_string(), n, k)),
                }
            }
        }
        out
    }

    fn sine_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        key: &DrawingArea<DB, Shift>,
        f: f64,
    ) -> Result<()> {
        let fs = self.rate_hz;
        let t_end = 2.0 / f;
        let k_end = (t_end * fs).ceil() as usize;
        let w = std::f64::consts::TAU * f;
        let input: Vec<(f64, f64)> = (0..=k_end)
            .map(|k| {
                let t = k as f64 / fs;
                (t, self.amplitude_dps * (w * t).sin())
            })
            .collect();
        let mut outputs = Vec::new();
        for (name, n, rule) in &self.horizons() {
            let mut h = vec![0.0f64; *n];
            polynomial_taps(self.order, 0, &mut h).map_err(|e| Error::invalid(format!("{e}")))?;
            let pts: Vec<(f64, f64)> = (0..=k_end)
                .map(|k| {
                    let t = k as f64 / fs;
                    let y: f64 = h
                        .iter()
                        .enumerate()
                        .map(|(j, hj)| hj * self.amplitude_dps * (w * (t - j as f64 / fs)).sin())
                        .sum();
                    (t, y)
                })
                .collect();
            let label = format!("UFIR K = {}, N = {n} ({name})", self.order);
            outputs.push((label, rule_color(*rule), pts));
        }
        let y = lin_range(
            input
                .iter()
                .map(|p| p.1)
                .chain(outputs.iter().flat_map(|o| o.2.iter().map(|p| p.1))),
        );
        let title = format!(
            "Input {} deg/s at {f} Hz through the filter",
            self.amplitude_dps
        );
        let mut chart = linear_chart(
            area,
            &Axes {
                title: &title,
                x_desc: "time [s]",
                y_desc: "rate [deg/s]",
            },
            (0.0, t_end),
            y,
        )?;
        // the input wide and light underneath, so an output on top of it stays visible
        let grey = RGBColor(150, 150, 150);
        chart
            .draw_series(LineSeries::new(input, grey.stroke_width(5)))
            .map_err(err)?;
        let mut entries = vec![("input".to_string(), grey, false)];
        for (label, c, pts) in outputs {
            chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(err)?;
            entries.push((label, c, false));
        }
        key_panel(key, &entries)
    }

    fn budget_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        key: &DrawingArea<DB, Shift>,
    ) -> Result<()> {
        let n0 = self.candidates.first().map_or(1, |c| c.horizon) as f64;
        let n1 = self.candidates.last().map_or(2, |c| c.horizon) as f64;
        let series: [(&str, Vec<(f64, f64)>); 3] = [
            (
                "tracking error RMS (amplitude / sqrt 2)",
                self.candidates
                    .iter()
                    .filter_map(|c| {
                        c.tracking_error_dps
                            .map(|e| (c.horizon as f64, e / 2f64.sqrt()))
                    })
                    .collect(),
            ),
            (
                "output noise sqrt(NPG R_t)",
                self.candidates
                    .iter()
                    .filter_map(|c| c.noise_std_dps.map(|e| (c.horizon as f64, e)))
                    .collect(),
            ),
            (
                "predicted total RMS error",
                self.candidates
                    .iter()
                    .filter_map(|c| c.rms_error_dps.map(|e| (c.horizon as f64, e)))
                    .collect(),
            ),
        ];
        // padded, so a rule's line at the shortest or longest N stays visible
        let xr = (n0 / 1.2, n1 * 1.2);
        let values = || series.iter().flat_map(|s| s.1.iter().map(|p| p.1));
        let horizons = self.horizons();
        let y = budget_y_range(values(), horizons.len());
        let title = format!("Error budget over the horizon (K = {})", self.order);
        let mut chart = loglog_chart(
            area,
            &Axes {
                title: &title,
                x_desc: "horizon N [samples]",
                y_desc: "error [deg/s RMS]",
            },
            xr,
            y,
        )?;
        let mut entries = Vec::new();
        // the terms wide underneath, the total dashed on top: each visible where they agree
        for (k, (label, pts)) in series.into_iter().enumerate() {
            if pts.is_empty() {
                continue;
            }
            let c = color(k);
            if k == 2 {
                chart
                    .draw_series(DashedLineSeries::new(pts, 9, 6, c.stroke_width(2)))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(
                        pts,
                        c.stroke_width(if k == 0 { 6 } else { 4 }),
                    ))
                    .map_err(err)?;
            }
            entries.push((label.to_string(), c, k == 2));
        }
        let font = ("sans-serif", 14).into_font();
        for (row, (names, n, k)) in horizons.iter().enumerate() {
            let c = rule_color(*k);
            let x = *n as f64;
            chart
                .draw_series(LineSeries::new([(x, y.0), (x, y.1)], c.stroke_width(2)))
                .map_err(err)?;
            // the rules' names beside the top of the line, in the headroom above the curves,
            // a row per horizon so they never overlap
            // right of the line, or left of it in the right third, where it would leave the panel
            let right = (x / xr.0).ln() / (xr.1 / xr.0).ln() < 0.65;
            let (text, h) = if right {
                (format!(" {names}: N = {n}"), HPos::Left)
            } else {
                (format!("{names}: N = {n} "), HPos::Right)
            };
            let style = font.clone().color(&c).pos(Pos::new(h, VPos::Top));
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x, label_row_y(y, row)),
                    style,
                )))
                .map_err(err)?;
            entries.push((format!("{names}: N = {n}"), c, false));
        }
        key_panel(key, &entries)
    }
}

/// The colour of rule `k`'s horizon, the same in both panels (apart from the budget's curves).
fn rule_color(k: usize) -> RGBColor {
    color(k + 4)
}

/// The share of the error axis' height (in log terms) that each rule's label row takes.
const LABEL_ROW: f64 = 0.07;

/// The error axis of the budget panel: decade-rounded around the curves' `values`, raised
/// where needed so that the top `LABEL_ROW` x `rules` (and a little) of its height stays above
/// every curve for the rules' labels ([`label_row_y`]): no label stands on a curve.
pub fn budget_y_range(values: impl Iterator<Item = f64>, rules: usize) -> (f64, f64) {
    let values: Vec<f64> = values.filter(|v| v.is_finite() && *v > 0.0).collect();
    let (lo, hi) = log_range(values.iter().copied());
    let top = values.iter().copied().fold(0.0f64, f64::max);
    if rules == 0 || top <= 0.0 {
        return (lo, hi);
    }
    let free = LABEL_ROW * rules as f64 + 0.03;
    let decades = (top / lo).log10() / (1.0 - free);
    (lo, hi.max(lo * 10f64.powf(decades)))
}

/// Where label row `row` stands on the error axis `y`: the top edge of its text, row 0 at the
/// top of the axis.
pub fn label_row_y(y: (f64, f64), row: usize) -> f64 {
    let decades = (y.1 / y.0).log10();
    y.1 / 10f64.powf(decades * (0.01 + LABEL_ROW * row as f64))
}

impl Figure for HorizonFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let (plots, keys) = area.split_vertically(area.dim_in_pixel().1 as i32 - 130);
        match self.freq_hz {
            Some(f) => {
                let half = area.dim_in_pixel().0 as i32 / 2;
                let (l, r) = plots.split_horizontally(half);
                let (kl, kr) = keys.split_horizontally(half);
                self.sine_panel(&l, &kl, f)?;
                self.budget_panel(&r, &kr)
            }
            None => self.budget_panel(&plots, &keys),
        }
    }
}
