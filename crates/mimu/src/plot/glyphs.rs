//! Text for bitmap figures, placed glyph by glyph on the font's baseline.
//!
//! plotters' ab_glyph text (0.3.7) puts each glyph at the pen position without its left side
//! bearing and rounds its vertical offset toward zero, so a decimal point sits against the
//! digit before it and up to a pixel above the baseline: at the 13-15 px of tick labels,
//! `30.2` read as `30·2` and `1.093e-2` as `1·093e-2`. [`Crisp`] wraps a backend and draws
//! text itself: the embedded DejaVu Sans at the pixel scale plotters uses (`PxScale` = the font
//! size), each glyph positioned at `(pen_x, ascent)` so that ab_glyph rounds its pixel bounds,
//! kerning between pairs, coverage as alpha. Everything else goes to the wrapped backend
//! unchanged. SVG figures keep their `<text>` elements, which the viewer lays out.
use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle,
};

/// A backend whose text is drawn by [`Crisp::draw_text`] (see the module documentation).
pub struct Crisp<B> {
    inner: B,
    regular: FontRef<'static>,
    bold: FontRef<'static>,
}

impl<B> Crisp<B> {
    /// Wraps `inner`.
    pub fn new(inner: B) -> Self {
        // the embedded fonts are valid TrueType: a failure here is a broken build
        let font = |bytes: &'static [u8]| FontRef::try_from_slice(bytes).expect("embedded font");
        Crisp {
            inner,
            regular: font(dejavu::sans::regular()),
            bold: font(dejavu::sans::bold()),
        }
    }

    fn font(&self, style: FontStyle) -> &FontRef<'static> {
        match style {
            FontStyle::Bold => &self.bold,
            _ => &self.regular,
        }
    }

    /// Lays out `text` at `size` px: its width and height \[px\], and, with `pixels`, each
    /// glyph's pixels `(x, y, coverage)` relative to the text's top left pushed there (measuring
    /// alone rasterises nothing).
    fn layout(
        &self,
        text: &str,
        size: f64,
        style: FontStyle,
        mut pixels: Option<&mut Vec<(i32, i32, f32)>>,
    ) -> (u32, u32) {
        let font = self.font(style).as_scaled(PxScale::from(size as f32));
        let ascent = font.ascent();
        let (mut pen, mut prev) = (0.0f32, None);
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            if let Some(out) = pixels.as_deref_mut() {
                let glyph = id.with_scale_and_position(font.scale(), point(pen, ascent));
                if let Some(outline) = font.outline_glyph(glyph) {
                    let b = outline.px_bounds();
                    outline.draw(|x, y, cov| {
                        out.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, cov));
                    });
                }
            }
            pen += font.h_advance(id);
            prev = Some(id);
        }
        let height = (font.ascent() - font.descent()).ceil().max(0.0) as u32;
        (pen.ceil().max(0.0) as u32, height)
    }
}

impl<B: DrawingBackend> DrawingBackend for Crisp<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let mut pixels = Vec::new();
        let (width, height) = self.layout(text, style.size(), style.style(), Some(&mut pixels));
        let (width, height) = (width as i32, height as i32);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        for (x, y, cov) in pixels {
            let (x, y) = transform.transform(x + dx, y + dy);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && x < w as i32 && y < h as i32 && cov > 0.0 {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(cov.min(1.0)),
                    rgb: color.rgb,
                };
                self.inner.draw_pixel((x, y), c)?;
            }
        }
        Ok(())
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok(self.layout(text, style.size(), style.style(), None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// The rows (top, bottom) and columns (left, right) of the dark pixels of `text` drawn at
    /// `size` px from x = 0 (by [`Crisp`], or by plotters itself), split into glyphs at empty
    /// columns (a point touching its digit would merge with it), in a 200 x 40 image.
    fn ink(text: &str, size: f64, crisp: bool) -> Vec<(u32, u32, u32, u32)> {
        // plotters' own text needs the font registered; Crisp does not
        crate::plot::register_fonts();
        let (w, h) = (200u32, 40u32);
        let mut out = Vec::new();
        let mut buf = vec![255u8; (w * h * 3) as usize];
        let style = ("sans-serif", size).into_font().color(&BLACK);
        if crisp {
            let root = Crisp::new(BitMapBackend::with_buffer(&mut buf, (w, h))).into_drawing_area();
            root.draw(&Text::new(text, (0, 10), style)).unwrap();
            root.present().unwrap();
        } else {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            root.draw(&Text::new(text, (0, 10), style)).unwrap();
            root.present().unwrap();
        }
        let dark = |x: u32, y: u32| buf[((y * w + x) * 3) as usize] < 160;
        let mut x = 0;
        while x < w {
            if (0..h).any(|y| dark(x, y)) {
                let left = x;
                while x < w && (0..h).any(|y| dark(x, y)) {
                    x += 1;
                }
                let rows: Vec<u32> = (0..h).filter(|&y| (left..x).any(|c| dark(c, y))).collect();
                out.push((rows[0], *rows.last().unwrap(), left, x - 1));
            }
            x += 1;
        }
        out
    }

    /// Whether `30.2` at `size` px has its point apart from the digits and on the baseline:
    /// its bottom row that of the flat-bottomed `2` (round digits overshoot the baseline by a
    /// pixel), its top below the middle of the `2`.
    fn point_on_baseline(size: f64, crisp: bool) -> bool {
        let g = ink("30.2", size, crisp);
        g.len() == 4 && g[2].1 == g[3].1 && 2 * g[2].0 > g[3].0 + g[3].1
    }

    #[test]
    fn a_decimal_point_sits_on_the_baseline_between_its_digits() {
        let sizes = [11.0, 12.0, 13.0, 13.5, 14.0, 15.0, 16.0, 17.0, 22.0];
        for size in sizes {
            assert!(
                point_on_baseline(size, true),
                "{size} px: {:?}",
                ink("30.2", size, true)
            );
        }
        // plotters' own text misses at some of these sizes (what Crisp is for)
        let missed: Vec<f64> = sizes
            .into_iter()
            .filter(|s| !point_on_baseline(*s, false))
            .collect();
        eprintln!("plotters' own text misses the baseline at {missed:?} px");
        for size in &missed {
            eprintln!("  {size} px: {:?}", ink("30.2", *size, false));
        }
    }
}
