//! Shared plotting helpers for the commands' figures: the DejaVu font registered with plotters
//! (so text renders the same everywhere, with no system fonts), SVG or PNG chosen by the file
//! extension, a colour palette, and log-log / linear chart builders with labelled axes.
//!
//! A figure implements [`Figure`] once, generic over the backend; [`render`] picks the backend.
use std::path::Path;

use crate::error::{Error, Result, fail};
use plotters::chart::MeshStyle;
use plotters::coord::Shift;
use plotters::coord::combinators::WithKeyPoints;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

pub mod allan;
pub mod glyphs;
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
    crate::paths::check_output_folder(path)?;
    match Format::of(path)? {
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            fig.draw(&root)?;
            root.present().map_err(err)
        }
        Format::Png => {
            let root = glyphs::Crisp::new(BitMapBackend::new(path, size)).into_drawing_area();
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

/// The stroke width in pixels of series `slot` of `n` drawn in order: from 5 for the first to
/// 2 for the last, so that a series drawn later on top of an equal one leaves its edges
/// visible (no curve hidden under another).
///
/// # Examples
/// ```
/// use mimu::plot::stroke_px;
/// assert_eq!((0..4).map(|k| stroke_px(k, 4)).collect::<Vec<_>>(), [5, 4, 3, 2]);
/// assert_eq!((stroke_px(0, 12), stroke_px(11, 12)), (5, 2));
/// assert_eq!(stroke_px(0, 1), 2);
/// ```
pub fn stroke_px(slot: usize, n: usize) -> u32 {
    let later = n.saturating_sub(1 + slot);
    2 + (3 * later / n.saturating_sub(1).max(1)) as u32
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

/// A log axis with its ticks bound ([`log_ticks`]): labelled decades, light minor lines.
pub type LogAxis = WithKeyPoints<LogCoord<f64>>;
/// A chart with log-log axes.
pub type LogLogChart<'a, DB> = ChartContext<'a, DB, Cartesian2d<LogAxis, LogAxis>>;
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

/// Formats a tick value on a log axis as `1e-4`, `0.001`, `0.1`, `1`, `10`, `1000`, `1e4`;
/// between decades `50`, `0.2`, `0.025`, `0.002`, `2e-4` (plain from 0.001 to 9999, powers
/// of ten outside).
///
/// # Examples
/// ```
/// use mimu::plot::log_tick;
/// assert_eq!(log_tick(1e-4), "1e-4");
/// assert_eq!(log_tick(1e-3), "0.001");
/// assert_eq!(log_tick(0.1), "0.1");
/// assert_eq!(log_tick(1e3), "1000");
/// assert_eq!(log_tick(1e4), "1e4");
/// assert_eq!(log_tick(50.0), "50");
/// assert_eq!(log_tick(0.2), "0.2");
/// assert_eq!(log_tick(0.025), "0.025");
/// assert_eq!(log_tick(2e-3), "0.002");
/// assert_eq!(log_tick(2e-4), "2e-4");
/// ```
pub fn log_tick(v: f64) -> String {
    let e = v.log10();
    if (e - e.round()).abs() > 1e-6 {
        // between decades: two significant digits, plain where short (`50`, `0.2`, `0.002`)
        let k = e.floor() as i32;
        let m = (v / 10f64.powi(k) * 10.0).round() / 10.0;
        if !(-3..=3).contains(&k) {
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
        k @ -3..=3 => format!("{:.*}", (-k).max(0) as usize, 10f64.powi(k)),
        k => format!("1e{k}"),
    }
}

fn log_tick_of(v: &f64) -> String {
    log_tick(*v)
}

/// The ticks of a log axis over `[lo, hi]` ([`log_ticks`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LogTicks {
    /// The labelled ticks, ascending: every decade 10^k in the range; where fewer than three
    /// decades fall in it, also 2 x 10^k and 5 x 10^k, and where that still gives fewer than
    /// three, every m x 10^k (m = 2..9).
    pub major: Vec<f64>,
    /// The unlabelled minor ticks, ascending: every m x 10^k (m = 2..9) in the range that is
    /// not labelled.
    pub minor: Vec<f64>,
}

/// The ticks of a log axis over `[lo, hi]` (`0 < lo < hi`; ends within 1e-9 relative count
/// as inside): a labelled tick at every decade, minor ticks at 2..9 times each decade.
/// Nothing for an empty or non-positive range.
///
/// # Examples
/// ```
/// use mimu::plot::log_ticks;
/// let t = log_ticks(0.8, 120.0);
/// assert_eq!(t.major, [1.0, 10.0, 100.0]);
/// assert_eq!(t.minor.len(), 2 + 8 + 8); // 0.8, 0.9; 2..9; 20..90
/// assert!((t.minor[2] - 2.0).abs() < 1e-12 && (t.minor[17] - 90.0).abs() < 1e-9);
/// // fewer than three decades inside: the 1-2-5 series is labelled
/// assert_eq!(log_ticks(4.0, 60.0).major.len(), 4); // 5, 10, 20, 50
/// ```
pub fn log_ticks(lo: f64, hi: f64) -> LogTicks {
    let mut t = LogTicks {
        major: Vec::new(),
        minor: Vec::new(),
    };
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return t;
    }
    let inside = |v: f64| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9);
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    // m x 10^k for every k of the range, m = 1..9, ascending
    let all: Vec<(u32, f64)> = (k0..=k1)
        .flat_map(|k| (1..=9u32).map(move |m| (m, f64::from(m) * 10f64.powi(k))))
        .filter(|&(_, v)| inside(v))
        .collect();
    let pick = |ms: &[u32]| -> Vec<f64> {
        all.iter()
            .filter(|(m, _)| ms.contains(m))
            .map(|&(_, v)| v)
            .collect()
    };
    t.major = pick(&[1]);
    if t.major.len() < 3 {
        t.major = pick(&[1, 2, 5]);
        if t.major.len() < 3 {
            t.major = pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
        }
    }
    t.minor = all
        .iter()
        .filter(|&&(m, v)| m > 1 && !t.major.contains(&v))
        .map(|&(_, v)| v)
        .collect();
    t
}

/// A log axis over `[lo, hi]` with `ticks` (from [`log_ticks`]) bound.
fn log_axis(lo: f64, hi: f64, ticks: &LogTicks) -> LogAxis {
    (lo..hi)
        .log_scale()
        .with_key_points(ticks.major.clone())
        .with_light_points(ticks.minor.clone())
}

/// Draws the minor ticks of a log-log chart over `x` and `y` as 3-pixel marks outside its
/// plotting area, below the x axis and left of the y axis (the labelled ticks are plotters'
/// own, longer ones); on `area`, the chart's drawing area.
fn draw_minor_ticks<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LogLogChart<'_, DB>,
    (x, y): ((f64, f64), (f64, f64)),
    (xt, yt): (&LogTicks, &LogTicks),
) -> Result<()> {
    let (bx, by) = area.get_base_pixel();
    let style = RGBColor(90, 90, 90).stroke_width(1);
    let at = |p: (f64, f64)| {
        let (px, py) = chart.backend_coord(&p);
        (px - bx, py - by)
    };
    for &v in &xt.minor {
        let (px, py) = at((v, y.0));
        area.draw(&PathElement::new(vec![(px, py), (px, py + 3)], style))
            .map_err(err)?;
    }
    for &v in &yt.minor {
        let (px, py) = at((x.0, v));
        area.draw(&PathElement::new(vec![(px - 3, py), (px, py)], style))
            .map_err(err)?;
    }
    Ok(())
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

/// Builds a log-log chart over `x` and `y` with grid, ticks and labels: a labelled tick and a
/// grid line at every decade, minor ticks and light grid lines at 2..9 times each decade
/// ([`log_ticks`]).
pub fn loglog_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &Axes<'_>,
    x: (f64, f64),
    y: (f64, f64),
) -> Result<LogLogChart<'a, DB>> {
    let (xt, yt) = (log_ticks(x.0, x.1), log_ticks(y.0, y.1));
    let mut chart = chart_builder(area, axes)
        .build_cartesian_2d(log_axis(x.0, x.1, &xt), log_axis(y.0, y.1, &yt))
        .map_err(err)?;
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&log_tick_of)
        .y_label_formatter(&log_tick_of);
    draw_mesh(&mut mesh, axes)?;
    draw_minor_ticks(area, &chart, (x, y), (&xt, &yt))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `v` is `m` x 10^k for an integer k (within 1e-9 relative).
    fn is_multiple_of_decade(v: f64, m: f64) -> bool {
        let k = (v / m).log10().round();
        (v / (m * 10f64.powf(k)) - 1.0).abs() < 1e-9
    }

    #[test]
    fn every_decade_is_labelled_and_the_minor_ticks_are_2_to_9_times_each() {
        for (lo, hi) in [
            (1e-3, 1e4),
            (0.83, 720.0),
            (2e-5, 3e-1),
            (1.0, 100.0),
            (0.5, 1.2e3),
        ] {
            let t = log_ticks(lo, hi);
            let (k0, k1) = (lo.log10().ceil() as i32, hi.log10().floor() as i32);
            let decades: Vec<f64> = (k0..=k1).map(|k| 10f64.powi(k)).collect();
            assert!(decades.len() >= 3, "{lo}..{hi}");
            assert_eq!(t.major.len(), decades.len(), "{lo}..{hi}: {:?}", t.major);
            for (a, b) in t.major.iter().zip(&decades) {
                assert!((a / b - 1.0).abs() < 1e-12, "{lo}..{hi}: {a} for {b}");
            }
            // every m x 10^k inside the range, m = 2..9, once, in order
            let mut want = Vec::new();
            for k in (lo.log10().floor() as i32)..=(hi.log10().ceil() as i32) {
                for m in 2..=9 {
                    let v = f64::from(m) * 10f64.powi(k);
                    if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                        want.push(v);
                    }
                }
            }
            assert_eq!(t.minor.len(), want.len(), "{lo}..{hi}: {:?}", t.minor);
            for (a, b) in t.minor.iter().zip(&want) {
                assert!((a / b - 1.0).abs() < 1e-12, "{lo}..{hi}: {a} for {b}");
            }
            assert!(t.minor.windows(2).all(|w| w[0] < w[1]));
        }
        // 1e-3 .. 1e4: 8 decades, 7 x 8 minor ticks between them
        let t = log_ticks(1e-3, 1e4);
        assert_eq!((t.major.len(), t.minor.len()), (8, 56));
        assert!(t.minor.iter().any(|v| (v / 0.002 - 1.0).abs() < 1e-12));
        assert!(t.minor.iter().any(|v| (v / 9000.0 - 1.0).abs() < 1e-12));
    }

    #[test]
    fn a_range_with_fewer_than_three_decades_labels_the_1_2_5_series_or_every_tick() {
        // two decades (1, 10): 1, 2, 5, 10, 20, 50 labelled, the other m x 10^k minor
        let t = log_ticks(0.83, 72.0);
        assert_eq!(t.major.len(), 6);
        for (v, m) in t.major.iter().zip([1.0, 2.0, 5.0, 1.0, 2.0, 5.0]) {
            assert!(is_multiple_of_decade(*v, m), "{v}");
        }
        assert_eq!(t.minor.len(), 11); // 0.9, 3, 4, 6..9, 30, 40, 60, 70
        assert!(t.minor.iter().all(|v| !t.major.contains(v)));
        // one decade (10) inside: 5, 10, 20, 50 labelled, the rest minor
        let t = log_ticks(4.0, 60.0);
        assert_eq!(t.major.len(), 4);
        for (v, m) in t.major.iter().zip([5.0, 1.0, 2.0, 5.0]) {
            assert!(is_multiple_of_decade(*v, m), "{v}");
        }
        assert_eq!(t.minor.len(), 8); // 4, 6, 7, 8, 9, 30, 40, 60
        assert!(t.minor.iter().all(|v| !t.major.contains(v)));
        // no decade, too few of the 1-2-5 series: every m x 10^k
        let t = log_ticks(2.5, 4.5);
        assert_eq!(t.major, [3.0, 4.0]);
        assert!(t.minor.is_empty());
        let t = log_ticks(0.0021, 0.0049);
        assert_eq!(t.major.len(), 2); // 3e-3, 4e-3
        // empty or non-positive ranges give nothing
        for (lo, hi) in [
            (0.0, 1.0),
            (-1.0, 1.0),
            (5.0, 5.0),
            (5.0, 1.0),
            (f64::NAN, 1.0),
        ] {
            assert_eq!(
                log_ticks(lo, hi),
                LogTicks {
                    major: vec![],
                    minor: vec![]
                }
            );
        }
    }

    #[test]
    fn decades_read_plainly_from_0_001_to_1000() {
        let text: Vec<String> = [1e-4, 1e-3, 0.01, 0.1, 1.0, 10.0, 100.0, 1e3, 1e4, 1e5]
            .iter()
            .map(|v| log_tick(*v))
            .collect();
        assert_eq!(
            text,
            [
                "1e-4", "0.001", "0.01", "0.1", "1", "10", "100", "1000", "1e4", "1e5"
            ]
        );
        assert_eq!(log_tick(2e-3), "0.002");
        assert_eq!(log_tick(2.5e-3), "0.0025");
        assert_eq!(log_tick(2e-4), "2e-4");
        assert_eq!(log_tick(0.03), "0.03");
        assert_eq!(log_tick(5000.0), "5000");
        assert_eq!(log_tick(5e4), "5e4");
    }
}
