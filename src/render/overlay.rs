//! Lays out the frame's texts (subtitles, speech bubbles, labels, researcher overlay) onto a
//! CPU canvas, composited over the read-back image by `post.rs`. The result is cached by
//! content: when the texts and their projected anchor pixels are unchanged between frames
//! nothing is redrawn.

use super::camera::project;
use super::canvas::Canvas;
use super::error::RenderError;
use super::frame::{TextAnchor, TextItem};
use super::text::{Face, TextRasterizer};
use glam::Mat4;
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};

const WHITE: [u8; 3] = [255, 255, 255];
const INK: [u8; 3] = [20, 22, 28];
const DARK: [u8; 3] = [12, 14, 18];

/// The overlay image and what it currently shows.
pub struct OverlayPainter {
    text: TextRasterizer,
    pub canvas: Canvas,
    key: Option<u64>,
    /// Whether the canvas holds anything at all.
    pub has_content: bool,
}

/// One text with its anchor already in pixels (`None`: off-screen or behind the camera).
struct Placed<'a> {
    item: &'a TextItem,
    at: Option<(f32, f32)>,
}

impl OverlayPainter {
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Ok(Self {
            text: TextRasterizer::new()?,
            canvas: Canvas::new(width, height),
            key: None,
            has_content: false,
        })
    }

    /// Redraws the canvas if the texts changed; returns whether it changed.
    pub fn update(&mut self, texts: &[TextItem], view_proj: &Mat4) -> bool {
        let (w, h) = (self.canvas.width, self.canvas.height);
        let placed: Vec<Placed> = texts
            .iter()
            .map(|item| {
                let at = match &item.anchor {
                    TextAnchor::Bubble { world } | TextAnchor::Label { world } => {
                        project(view_proj, *world, w, h)
                    }
                    _ => None,
                };
                Placed { item, at }
            })
            .collect();
        let mut hasher = DefaultHasher::new();
        for p in &placed {
            p.item.text.hash(&mut hasher);
            std::mem::discriminant(&p.item.anchor).hash(&mut hasher);
            p.at.map(|(x, y)| (x.round() as i32, y.round() as i32))
                .hash(&mut hasher);
        }
        let key = hasher.finish();
        if self.key == Some(key) {
            return false;
        }
        self.key = Some(key);
        self.canvas.clear();
        self.has_content = false;
        let mut subtitles = Vec::new();
        let mut overlay = Vec::new();
        for p in &placed {
            match p.item.anchor {
                TextAnchor::Subtitle => subtitles.push(p.item.text.as_str()),
                TextAnchor::Overlay => overlay.push(p.item.text.as_str()),
                TextAnchor::Label { .. } => {
                    if let Some(at) = p.at {
                        self.label(&p.item.text, at);
                    }
                }
                TextAnchor::Bubble { .. } => {
                    if let Some(at) = p.at {
                        self.bubble(&p.item.text, at);
                    }
                }
            }
        }
        if !overlay.is_empty() {
            self.researcher_overlay(&overlay);
        }
        if !subtitles.is_empty() {
            self.subtitles(&subtitles);
        }
        true
    }

    fn h(&self) -> f32 {
        self.canvas.height as f32
    }

    fn w(&self) -> f32 {
        self.canvas.width as f32
    }

    /// Draws `lines` left-aligned (or centred in `box_w` when `centre`) from top `y`.
    #[allow(clippy::too_many_arguments)]
    fn lines(
        &mut self,
        face: Face,
        px: f32,
        lines: &[String],
        x: f32,
        y: f32,
        box_w: f32,
        centre: bool,
        rgb: [u8; 3],
    ) {
        let m = self.text.metrics(face, px);
        for (i, line) in lines.iter().enumerate() {
            let lw = self.text.width(face, px, line);
            let lx = if centre { x + (box_w - lw) * 0.5 } else { x };
            let baseline = y + m.ascent + i as f32 * m.line_height;
            self.text
                .draw_line(&mut self.canvas, face, px, line, lx, baseline, rgb, 1.0);
        }
        self.has_content = true;
    }

    fn block_size(&self, face: Face, px: f32, lines: &[String]) -> (f32, f32) {
        let m = self.text.metrics(face, px);
        let w = lines
            .iter()
            .map(|l| self.text.width(face, px, l))
            .fold(0.0, f32::max);
        let h = m.ascent - m.descent + (lines.len().max(1) - 1) as f32 * m.line_height;
        (w, h)
    }

    /// Bottom-centre subtitles: white text on a translucent dark box, later items above.
    fn subtitles(&mut self, texts: &[&str]) {
        let px = (self.h() * 0.042).max(11.0);
        let pad_x = px * 0.6;
        let pad_y = px * 0.35;
        let mut bottom = self.h() * 0.95;
        for text in texts.iter().rev() {
            let lines = self.text.wrap(Face::Sans, px, text, self.w() * 0.8);
            let (tw, th) = self.block_size(Face::Sans, px, &lines);
            let (bw, bh) = (tw + 2.0 * pad_x, th + 2.0 * pad_y);
            let x0 = (self.w() - bw) * 0.5;
            let y0 = bottom - bh;
            self.canvas
                .fill_rounded_rect(x0, y0, x0 + bw, y0 + bh, px * 0.3, DARK, 0.62);
            self.lines(
                Face::Sans,
                px,
                &lines,
                x0 + pad_x,
                y0 + pad_y,
                tw,
                true,
                WHITE,
            );
            bottom = y0 - px * 0.3;
        }
    }

    /// A white speech bubble above `at` with a tail pointing at it, clamped into the image.
    fn bubble(&mut self, text: &str, at: (f32, f32)) {
        let px = (self.h() * 0.034).max(10.0);
        let lines = self
            .text
            .wrap(Face::Sans, px, text, (self.w() * 0.32).max(px * 10.0));
        let (tw, th) = self.block_size(Face::Sans, px, &lines);
        let pad = px * 0.45;
        // At least wide enough for the tail's base between the rounded corners. Regression
        // (issue 14): an empty or one-character line made the bubble narrower than that and
        // the tail's clamp panicked (min > max), losing the condition's video.
        let (bw, bh) = ((tw + 2.0 * pad).max(2.0 * px), th + 2.0 * pad);
        let tail = px * 1.2;
        let margin = 2.0;
        let x0 = (at.0 - bw * 0.5).clamp(margin, (self.w() - bw - margin).max(margin));
        let y0 = (at.1 - tail - bh).clamp(margin, (self.h() - bh - margin).max(margin));
        let (x1, y1) = (x0 + bw, y0 + bh);
        let radius = px * 0.5;
        // Tail base on the bubble's bottom edge, as close to the speaker as the corners allow.
        let base_x = at.0.clamp(x0 + radius + px * 0.4, x1 - radius - px * 0.4);
        let half = px * 0.35;
        let outline = (px * 0.08).max(1.0);
        let tip = [at.0, at.1];
        let draw_tail = at.1 > y1;
        if draw_tail {
            self.canvas.fill_triangle(
                [base_x - half - outline, y1 - 1.0],
                [base_x + half + outline, y1 - 1.0],
                tip,
                INK,
                0.9,
            );
        }
        self.canvas.fill_rounded_rect(
            x0 - outline,
            y0 - outline,
            x1 + outline,
            y1 + outline,
            radius + outline,
            INK,
            0.9,
        );
        self.canvas
            .fill_rounded_rect(x0, y0, x1, y1, radius, WHITE, 1.0);
        if draw_tail {
            let t = [tip[0], tip[1] - outline * 2.0];
            self.canvas.fill_triangle(
                [base_x - half, y1 - 2.0],
                [base_x + half, y1 - 2.0],
                t,
                WHITE,
                1.0,
            );
        }
        self.lines(Face::Sans, px, &lines, x0 + pad, y0 + pad, tw, true, INK);
    }

    /// A small label centred just above a world point.
    fn label(&mut self, text: &str, at: (f32, f32)) {
        let px = (self.h() * 0.026).max(9.0);
        let lines = vec![text.to_string()];
        let (tw, th) = self.block_size(Face::Sans, px, &lines);
        let pad = px * 0.3;
        let x0 = at.0 - tw * 0.5 - pad;
        let y0 = at.1 - th - 2.0 * pad;
        self.canvas
            .fill_rounded_rect(x0, y0, x0 + tw + 2.0 * pad, at.1, px * 0.25, DARK, 0.5);
        self.lines(Face::Sans, px, &lines, x0 + pad, y0 + pad, tw, false, WHITE);
    }

    /// Researcher overlay: top-left lines in the mono face on one translucent box.
    fn researcher_overlay(&mut self, texts: &[&str]) {
        let px = (self.h() * 0.024).max(9.0);
        let lines: Vec<String> = texts
            .iter()
            .flat_map(|t| t.split('\n'))
            .map(str::to_string)
            .collect();
        let (tw, th) = self.block_size(Face::Mono, px, &lines);
        let pad = px * 0.4;
        let m = self.h() * 0.02;
        self.canvas.fill_rounded_rect(
            m,
            m,
            m + tw + 2.0 * pad,
            m + th + 2.0 * pad,
            px * 0.25,
            DARK,
            0.55,
        );
        self.lines(
            Face::Mono,
            px,
            &lines,
            m + pad,
            m + pad,
            tw,
            false,
            [235, 235, 200],
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_or_one_character_line_draws_a_bubble_without_panicking() {
        for (w, h) in [(1280, 720), (320, 180), (16, 16)] {
            let mut p = OverlayPainter::new(w, h).expect("painter");
            for text in ["", ".", "a", " ", "Sorry, there are no more bolts."] {
                for at in [
                    (w as f32 * 0.5, h as f32 * 0.5),
                    (0.0, 0.0),
                    (w as f32, h as f32),
                ] {
                    p.bubble(text, at);
                }
            }
        }
    }
}
