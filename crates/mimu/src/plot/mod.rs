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
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        fail!(
            "{}: the folder {} does not exist",
            path.display(),
            dir.display()
        );
    }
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

/// Twelve colours told apart with the common colour-vision deficiencies (Paul Tol's "muted"
/// scheme and three of Okabe and Ito's), cycled by index; past twelve, [`dashed`] tells the
/// repeated colours apart.
pub const PALETTE: [RGBColor; 12] = [
    RGBColor(0, 114, 178),   // blue (Okabe-Ito)
    RGBColor(213, 94, 0),    // vermillion (Okabe-Ito)
    RGBColor(17, 119, 51),   // green
    RGBColor(204, 102, 119), // rose
    RGBColor(51, 34, 136),   // indigo
    RGBColor(230, 159, 0),   // orange (Okabe-Ito)
    RGBColor(68, 170, 153),  // teal
    RGBColor(136, 34, 85),   // wine
    RGBColor(153, 153, 51),  // olive
    RGBColor(136, 204, 238), // cyan
    RGBColor(170, 68, 153),  // purple
    RGBColor(90, 90, 90),    // dark grey
];

/// The colour of series `k` ([`PALETTE`], cycled).
pub fn color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// Whether series `k` is drawn dashed: the second round of the palette (series 12 to 23, and
/// every other round after), so no two series share colour and style below 24.
pub fn dashed(k: usize) -> bool {
    (k / PALETTE.len()) % 2 == 1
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

/// Decimals for the ticks of a linear axis over `range` (about ten ticks).
fn decimals_for(range: (f64, f64)) -> usize {
    let step = ((range.1 - range.0) / 10.0).abs();
    if !(step.is_finite() && step > 0.0) {
        return 2;
    }
    (-(step.log10().floor())).clamp(0.0, 9.0) as usize
}

/// A tick of a linear axis with `decimals` decimals, never `-0` (`-0.0001` at 2 decimals is `0`).
///
/// # Examples
/// ```
/// use mimu::plot::lin_tick;
/// assert_eq!(lin_tick(-0.0001, 2), "0.00");
/// assert_eq!(lin_tick(-0.0, 1), "0.0");
/// assert_eq!(lin_tick(-0.25, 2), "-0.25");
/// ```
pub fn lin_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => s,
    }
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

/// Formats a tick value on a log axis as `1e-3`, `1`, `10`, `1e4`; between decades `50`,
/// `0.2`, `0.025`, `2e-3`.
///
/// # Examples
/// ```
/// use mimu::plot::log_tick;
/// assert_eq!(log_tick(1e-3), "1e-3");
/// assert_eq!(log_tick(50.0), "50");
/// assert_eq!(log_tick(0.2), "0.2");
/// assert_eq!(log_tick(0.025), "0.025");
/// assert_eq!(log_tick(2e-3), "2e-3");
/// ```
pub fn log_tick(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() > 1e-6 {
        // between decades: two significant digits, plain where short (`50`, `0.2`, `2e-3`)
        let k = e.floor() as i32;
        let m = (v / 10f64.powi(k) * 10.0).round() / 10.0;
        if !(-2..=3).contains(&k) {
            return format!("{m}e{k}");
        }
        let text = format!("{:.*}", (1 - k).max(0) as usize, m * 10f64.powi(k));
        return if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        };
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
    let (dx, dy) = (decimals_for(x), decimals_for(y));
    let fx = move |v: &f64| lin_tick(*v, dx);
    let fy = move |v: &f64| lin_tick(*v, dy);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&fx).y_label_formatter(&fy);
    draw_mesh(&mut mesh, axes)?;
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

/// A legend in an area of its own beside or below the chart (never over the data): a swatch
/// (solid, or dashed when the entry says so) and the text of each entry, long texts wrapped.
pub fn key_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, RGBColor, bool)],
) -> Result<()> {
    let font = ("sans-serif", 13).into_font();
    let width = (area.dim_in_pixel().0.saturating_sub(48) / 7).max(20) as usize;
    // beside a chart: from the height of its plotting area; below one: from the top
    let mut y = if area.dim_in_pixel().1 > 300 { 64 } else { 8 };
    for (text, c, dash) in entries {
        let style = c.stroke_width(3);
        if *dash {
            for j in 0..3 {
                area.draw(&PathElement::new(
                    vec![(8 + 9 * j, y + 7), (14 + 9 * j, y + 7)],
                    style,
                ))
                .map_err(err)?;
            }
        } else {
            area.draw(&PathElement::new(vec![(8, y + 7), (32, y + 7)], style))
                .map_err(err)?;
        }
        for line in wrap(text, width) {
            area.draw(&Text::new(line, (40, y), font.clone()))
                .map_err(err)?;
            y += 17;
        }
        y += 3;
    }
    Ok(())
}

/// `text` cut into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line");
        if !last.is_empty() && last.len() + 1 + word.len() > width {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}
