//! Text layout and glyph rasterization with ab_glyph from the shipped DejaVu fonts.
//!
//! Glyph coverage bitmaps are cached by (font, glyph, pixel size), so redrawing the same
//! subtitle costs only the blending. Glyphs are placed on whole pixels (crisp, no subpixel).

use super::canvas::Canvas;
use super::error::RenderError;
use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont, point};
use std::collections::HashMap;

static SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static MONO: &[u8] = include_bytes!("../../assets/fonts/DejaVuSansMono.ttf");

/// Which of the shipped fonts to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Face {
    Sans,
    Mono,
}

struct GlyphBitmap {
    /// Offset of the bitmap's top-left from the pen position on the baseline.
    left: i32,
    top: i32,
    width: u32,
    coverage: Vec<u8>,
}

/// The fonts plus a cache of rasterized glyphs.
pub struct TextRasterizer {
    sans: FontRef<'static>,
    mono: FontRef<'static>,
    cache: HashMap<(Face, GlyphId, u32), Option<GlyphBitmap>>,
}

/// Vertical metrics of a face at a pixel size.
#[derive(Clone, Copy, Debug)]
pub struct LineMetrics {
    pub ascent: f32,
    pub descent: f32,
    pub line_height: f32,
}

impl TextRasterizer {
    pub fn new() -> Result<Self, RenderError> {
        let load = |b: &'static [u8]| {
            FontRef::try_from_slice(b).map_err(|e| RenderError::Font(e.to_string()))
        };
        Ok(Self {
            sans: load(SANS)?,
            mono: load(MONO)?,
            cache: HashMap::new(),
        })
    }

    fn font(&self, face: Face) -> &FontRef<'static> {
        match face {
            Face::Sans => &self.sans,
            Face::Mono => &self.mono,
        }
    }

    pub fn metrics(&self, face: Face, px: f32) -> LineMetrics {
        let f = self.font(face).as_scaled(PxScale::from(px));
        LineMetrics {
            ascent: f.ascent(),
            descent: f.descent(),
            line_height: f.height() + f.line_gap(),
        }
    }

    /// Width in pixels of `text` on one line.
    pub fn width(&self, face: Face, px: f32, text: &str) -> f32 {
        let f = self.font(face).as_scaled(PxScale::from(px));
        let mut w = 0.0;
        let mut prev: Option<GlyphId> = None;
        for c in text.chars() {
            let id = f.glyph_id(c);
            if let Some(p) = prev {
                w += f.kern(p, id);
            }
            w += f.h_advance(id);
            prev = Some(id);
        }
        w
    }

    /// Greedy word wrap into lines no wider than `max_width` (a longer single word stays whole).
    /// Explicit `\n` always breaks.
    pub fn wrap(&self, face: Face, px: f32, text: &str, max_width: f32) -> Vec<String> {
        let mut lines = Vec::new();
        for para in text.split('\n') {
            let mut line = String::new();
            for word in para.split_whitespace() {
                let candidate = if line.is_empty() {
                    word.to_string()
                } else {
                    format!("{line} {word}")
                };
                if !line.is_empty() && self.width(face, px, &candidate) > max_width {
                    lines.push(std::mem::take(&mut line));
                    line = word.to_string();
                } else {
                    line = candidate;
                }
            }
            lines.push(line);
        }
        lines
    }

    /// Draws one line with its baseline starting at (x, baseline), in `rgb` at `alpha`.
    #[allow(clippy::too_many_arguments)]
    pub fn draw_line(
        &mut self,
        canvas: &mut Canvas,
        face: Face,
        px: f32,
        text: &str,
        x: f32,
        baseline: f32,
        rgb: [u8; 3],
        alpha: f32,
    ) {
        let scale = PxScale::from(px);
        let key_px = (px * 4.0).round() as u32;
        let mut pen = x.round();
        let base = baseline.round() as i32;
        let mut prev: Option<GlyphId> = None;
        for c in text.chars() {
            let (id, adv, kern) = {
                let f = self.font(face).as_scaled(scale);
                let id = f.glyph_id(c);
                let kern = prev.map(|p| f.kern(p, id)).unwrap_or(0.0);
                (id, f.h_advance(id), kern)
            };
            pen += kern;
            let font = match face {
                Face::Sans => &self.sans,
                Face::Mono => &self.mono,
            };
            let glyph = self.cache.entry((face, id, key_px)).or_insert_with(|| {
                let g = id.with_scale_and_position(scale, point(0.0, 0.0));
                font.outline_glyph(g).map(|og| {
                    let b = og.px_bounds();
                    let width = (b.max.x - b.min.x) as u32;
                    let height = (b.max.y - b.min.y) as u32;
                    let mut coverage = vec![0u8; (width * height) as usize];
                    og.draw(|gx, gy, v| {
                        if gx < width && gy < height {
                            coverage[(gy * width + gx) as usize] = (v * 255.0).round() as u8;
                        }
                    });
                    GlyphBitmap {
                        left: b.min.x as i32,
                        top: b.min.y as i32,
                        width,
                        coverage,
                    }
                })
            });
            if let Some(g) = glyph.as_ref().filter(|g| g.width > 0) {
                let ox = pen.round() as i32 + g.left;
                let oy = base + g.top;
                for (i, &cov) in g.coverage.iter().enumerate() {
                    if cov > 0 {
                        let gx = (i as u32 % g.width) as i32;
                        let gy = (i as u32 / g.width) as i32;
                        canvas.blend(ox + gx, oy + gy, rgb, alpha * cov as f32 / 255.0);
                    }
                }
            }
            pen += adv;
            prev = Some(id);
        }
    }
}
