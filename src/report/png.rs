//! PNG drawing: plotters' bitmap backend with text laid out by its glyphs' true positions.
//!
//! plotters 0.3.7 rasterises text with `ab_glyph` but draws every glyph from its pen
//! position, dropping the glyph's left side bearing (`px_bounds().min.x`). Narrow glyphs
//! with wide bearings then sit too far left: a full stop is drawn at the start of its
//! advance, so that `151.9` read `151. 9` and `reached` read `reach ed`. SVG plots are not
//! affected (the viewer lays out SVG text). [`Backend`] wraps [`BitMapBackend`] and draws
//! text itself, each glyph outlined at its pen position (kerning included), keeping
//! plotters' own layout box for anchoring so that the chart's layout is unchanged.

use ab_glyph::{Font, FontRef, ScaleFont, point};
use plotters::prelude::BitMapBackend;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind, text_anchor::HPos,
    text_anchor::VPos,
};
use std::sync::OnceLock;

/// The bundled DejaVu Sans (`assets/fonts`, Bitstream Vera licence): text layout does not
/// depend on the fonts installed on the machine.
pub(crate) const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok()).as_ref()
}

/// Coverage of each pixel of `text` drawn at `size_px` with its pen starting at x = 0 and
/// its baseline at y = `size_px / 2` (plotters' convention), as `(x, y, coverage)`.
pub(crate) fn rasterize(text: &str, size_px: f32, mut pixel: impl FnMut(i32, i32, f32)) {
    let Some(font) = font() else { return };
    let scaled = font.as_scaled(size_px);
    let mut pen = 0.0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(scaled.scale(), point(pen, 0.0));
        if let Some(outline) = scaled.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, (size_px / 2.0 + b.min.y) as i32);
            outline.draw(|x, y, cov| pixel(x0 + x as i32, y0 + y as i32, cov));
        }
        pen += scaled.h_advance(id);
        prev = Some(id);
    }
}

/// [`BitMapBackend`] with its text drawn by [`rasterize`].
pub(crate) struct Backend<'a>(BitMapBackend<'a>);

impl<'a> Backend<'a> {
    /// A backend writing the PNG file `path` of `size` pixels.
    #[must_use]
    pub(crate) fn new(path: &'a std::path::Path, size: (u32, u32)) -> Self {
        Self(BitMapBackend::new(path, size))
    }
}

impl DrawingBackend for Backend<'_> {
    type ErrorType = <BitMapBackend<'static> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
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
        // plotters' layout box, which the chart's layout was made with, anchors the text
        let ((min_x, min_y), (max_x, max_y)) =
            style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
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
        let trans = style.transform();
        let (w, h) = self.get_size();
        let mut result = Ok(());
        rasterize(text, style.size() as f32, |x, y, cov| {
            let (x, y) = trans.transform(x + dx - min_x, y + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if result.is_ok() && x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                result =
                    self.0.draw_pixel((x, y), BackendColor { alpha: color.alpha * f64::from(cov), rgb: color.rgb });
            }
        });
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ink of `text` at `size_px`, as runs of inked columns `(first, last)`.
    fn ink_columns(text: &str, size_px: f32) -> Vec<(i32, i32)> {
        let mut cols = std::collections::BTreeSet::new();
        rasterize(text, size_px, |x, _, cov| {
            if cov > 0.25 {
                cols.insert(x);
            }
        });
        let mut runs: Vec<(i32, i32)> = Vec::new();
        for x in cols {
            match runs.last_mut() {
                Some(r) if x == r.1 + 1 => r.1 = x,
                _ => runs.push((x, x)),
            }
        }
        runs
    }

    #[test]
    fn a_full_stop_sits_between_its_digits() {
        // issue 18, item 24: `151.9` was drawn `151. 9`. DejaVu Sans centres its full stop
        // in its advance and gives a 9 nearly equal bearings, so in `9.9` the gaps either
        // side of the stop are nearly equal; drawn without bearings they differ by twice
        let runs = ink_columns("9.9", 40.0);
        assert_eq!(runs.len(), 3, "{runs:?}");
        let left = runs[1].0 - runs[0].1;
        let right = runs[2].0 - runs[1].1;
        assert!((left - right).abs() <= 1, "gaps {left} and {right} px round the stop: {runs:?}");
        // and the text starts where its first glyph's bearing puts it, not at the pen
        assert!(runs[0].0 >= 1, "{runs:?}");
    }
}
