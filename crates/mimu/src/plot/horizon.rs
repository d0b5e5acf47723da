//! `mimu horizon --plot`: in the style of the paper's Fig 5, the expected input sine and the
//! UFIR output for the chosen horizons (steady state, noiseless), beside the error budget over N
//! (tracking RMS, output noise, predicted total) with the three choices marked.
use std::path::Path;

use mimu_core::horizon::Candidate;
use mimu_core::ufir::polynomial_taps;
use plotters::coord::Shift;
use plotters::prelude::*;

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
        let mut horizons: Vec<(String, usize)> = Vec::new();
        for (name, n) in self.chosen {
            if let Some(n) = n {
                match horizons.iter_mut().find(|(_, m)| *m == n) {
                    Some(h) => h.0.push_str(&format!(", {name}")),
                    None => horizons.push((name.to_string(), n)),
                }
            }
        }
        let mut outputs = Vec::new();
        for (name, n) in &horizons {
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
            outputs.push((format!("UFIR K = {}, N = {n} ({name})", self.order), pts));
        }
        let y = lin_range(
            input
                .iter()
                .map(|p| p.1)
                .chain(outputs.iter().flat_map(|o| o.1.iter().map(|p| p.1))),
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
        for (k, (label, pts)) in outputs.into_iter().enumerate() {
            let c = color(k);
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
        let y = log_range(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
        let title = format!("Error budget over the horizon (K = {})", self.order);
        let mut chart = loglog_chart(
            area,
            &Axes {
                title: &title,
                x_desc: "horizon N [samples]",
                y_desc: "error [deg/s RMS]",
            },
            // padded, so a rule's line at the shortest or longest N stays visible
            (n0 / 1.2, n1 * 1.2),
            y,
        )?;
        let mut entries = Vec::new();
        // tracking wide underneath, the total dashed on top: both visible where they agree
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
                        c.stroke_width(if k == 0 { 5 } else { 2 }),
                    ))
                    .map_err(err)?;
            }
            entries.push((label.to_string(), c, k == 2));
        }
        let font = ("sans-serif", 14).into_font();
        for (k, (name, n)) in self.chosen.iter().enumerate() {
            if let Some(n) = n {
                let c = color(k + 4);
                let x = *n as f64;
                chart
                    .draw_series(LineSeries::new([(x, y.0), (x, y.1)], c.stroke_width(2)))
                    .map_err(err)?;
                // its name at the top of the line, one row per rule so they never overlap
                let at = y.1 / 10f64.powf(0.06 * (1.0 + k as f64) * (y.1 / y.0).log10());
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!(" {name}: N = {n}"),
                        (x, at),
                        font.clone().color(&c),
                    )))
                    .map_err(err)?;
                entries.push((format!("{name}: N = {n}"), c, false));
            }
        }
        key_panel(key, &entries)
    }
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
