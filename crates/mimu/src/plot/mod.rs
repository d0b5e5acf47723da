//! Shared plotting helpers for the commands' figures: the DejaVu font registered with plotters
//! (so text renders the same everywhere, with no system fonts), SVG or PNG chosen by the file
//! extension, a colour palette, and log-log / linear chart builders with labelled axes.
//!
//! A figure implements [`Figure`] once, generic over the backend; [`render`] picks the backend.
use std::path::Path;

use crate::error::{Error, Result, fail};
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

pub mod allan;
pub mod horizon;
pub mod timeseries;

/// The output format, from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics (bitmap).
    Png,
}

impl Format {
    /// `.svg` or `.png` (case-insensitive); anything else is an error naming the path.
    pub fn of(path: &Path) -> Result<Format> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => fail!("{}: plot files must end in .svg or .png", path.display()),
        }
    }
}

/// A figure that can draw itself on any plotters backend.
pub trait Figure {
    /// Draws on the whole `area` (already filled white).
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

/// Registers DejaVu Sans (regular and bold) as plotters' "sans-serif", once.
pub fn register_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Maps any plotters error into the library's error.
pub fn err<E: std::fmt::Debug>(e: E) -> Error {
    Error::invalid(format!("plotting: {e:?}"))
}

/// Renders `fig` to `path` at `size` pixels, SVG or PNG by extension.
pub fn render(path: &Path, size: (u32, u32), fig: &impl Figure) -> Result<()> {
    register_fonts();
    match Format::of(path)? {
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            fig.draw(&root)?;
            root.present().map_err(err)
        }
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            fig.draw(&root)?;
            root.present()
                .map_err(|e| Error::invalid(format!("{}: {e:?}", path.display())))
        }
    }
}

/// Ten distinguishable colours (Tableau 10), cycled by index.
pub fn color(k: usize) -> RGBColor {
    const P: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    P[k % P.len()]
}

/// Decade-rounded range of the positive finite values (for log axes); `(1e-3, 1)` if none.
pub fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let (a, b) = (lo.log10().floor(), hi.log10().ceil());
    (10f64.powf(a), 10f64.powf(if b > a { b } else { a + 1.0 }))
}

/// Range of the positive finite values widened by `pad_decades` on each side (for log axes that
/// should hug the data); `(1e-3, 1)` if none.
pub fn log_range_padded(values: impl Iterator<Item = f64>, pad_decades: f64) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let (a, b) = (lo.log10() - pad_decades, hi.log10() + pad_decades);
    (10f64.powf(a), 10f64.powf(b.max(a + 0.5)))
}

/// Padded range of the finite values (for linear axes); `(-1, 1)` if none.
#[allow(dead_code, reason = "for the time-series figures")]
pub fn lin_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// A chart with log-log axes.
pub type LogLogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;
/// A chart with linear axes.
pub type LinearChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axis text of a chart.
pub struct Axes<'a> {
    /// Caption above the chart.
    pub title: &'a str,
    /// x-axis description with its unit, e.g. "averaging time tau \[s\]".
    pub x_desc: &'a str,
    /// y-axis description with its unit.
    pub y_desc: &'a str,
}

/// Formats a tick value on a log axis as `1e-3`, `1`, `10`, `1e4`.
pub fn log_tick(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() > 1e-6 {
        return format!("{v:.1e}");
    }
    match e.round() as i32 {
        0 => "1".into(),
        1 => "10".into(),
        2 => "100".into(),
        k => format!("1e{k}"),
    }
}

fn log_tick_of(v: &f64) -> String {
    log_tick(*v)
}

/// The shared chart layout: caption, margin and label areas.
fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &Axes<'b>,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(axes.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(80);
    builder
}

/// Draws the grid, ticks and axis descriptions in the shared style.
fn draw_mesh<DB: DrawingBackend, X, Y>(
    mesh: &mut MeshStyle<'_, '_, X, Y, DB>,
    axes: &Axes<'_>,
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    mesh.x_desc(axes.x_desc)
        .y_desc(axes.y_desc)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(200, 200, 200))
        .draw()
        .map_err(err)
}

/// Builds a log-log chart over `x` and `y` (decade-rounded) with grid, ticks and labels.
pub fn loglog_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &Axes<'_>,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<LogLogChart<'a, DB>> {
    let mut chart = chart_builder(area, axes)
        .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&log_tick_of)
        .y_label_formatter(&log_tick_of);
    draw_mesh(&mut mesh, axes)?;
    Ok(chart)
}

/// Builds a linear chart over `x` and `y` with grid, ticks and labels.
#[allow(dead_code, reason = "for the time-series figures")]
pub fn linear_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &Axes<'_>,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<LinearChart<'a, DB>> {
    let mut chart = chart_builder(area, axes)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    draw_mesh(&mut chart.configure_mesh(), axes)?;
    Ok(chart)
}

/// The legend entry of a line: an 18-pixel stroke in `style`, for `.legend(swatch(style))`.
pub fn swatch(style: ShapeStyle) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style)
}

/// Draws the legend of a chart in the given corner with the shared style.
pub fn legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pos: SeriesLabelPosition,
) -> Result<()>
where
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(120, 120, 120))
        .label_font(("sans-serif", 14))
        .position(pos)
        .draw()
        .map_err(err)
}
