//! Lays out the frame's texts (subtitles, speech bubbles, labels, researcher overlay) onto a
//! CPU canvas, composited over the read-back image by `post.rs`. The result is cached by
//! content: when the texts and their projected anchor pixels are unchanged between frames
//! nothing is redrawn.

use super::bubble_layout::{BubblePlacement, BubbleSide, Rect, place_bubble};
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
    /// What the last layout did with the bubbles.
    pub bubbles: BubbleReport,
    /// Lay out bubbles without drawing anything (the legibility audit).
    pub measure_only: bool,
}

/// One text with its anchor already in pixels (`None`: off-screen or behind the camera) and,
/// for bubbles and kept-clear regions, the anchor's radius in pixels.
struct Placed<'a> {
    item: &'a TextItem,
    at: Option<(f32, f32)>,
    radius_px: f32,
}

/// What the last layout did with each speech bubble (for the legibility report).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BubbleReport {
    pub bubbles: usize,
    /// Bubbles partly outside the frame.
    pub clipped: usize,
    /// Bubbles over a face or another bubble.
    pub overlapping: usize,
}

/// A world-space radius at `at` in pixels (measured vertically, the camera's up is +Z).
fn radius_px(view_proj: &Mat4, at: glam::Vec3, radius: f32, w: u32, h: u32) -> f32 {
    match (
        project(view_proj, at, w, h),
        project(view_proj, at + glam::Vec3::Z * radius, w, h),
    ) {
        (Some(a), Some(b)) => (a.0 - b.0).hypot(a.1 - b.1),
        _ => 0.0,
    }
}

impl OverlayPainter {
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        Ok(Self {
            text: TextRasterizer::new()?,
            canvas: Canvas::new(width, height),
            key: None,
            has_content: false,
            bubbles: BubbleReport::default(),
            measure_only: false,
        })
    }

    /// Redraws the canvas if the texts changed; returns whether it changed.
    pub fn update(&mut self, texts: &[TextItem], view_proj: &Mat4) -> bool {
        let (w, h) = (self.canvas.width, self.canvas.height);
        let placed: Vec<Placed> = texts
            .iter()
            .map(|item| {
                let (at, radius_px) = match &item.anchor {
                    TextAnchor::Label { world } => (project(view_proj, *world, w, h), 0.0),
                    TextAnchor::Bubble {
                        speaker: world,
                        radius,
                    }
                    | TextAnchor::KeepClear { world, radius } => (
                        project(view_proj, *world, w, h),
                        radius_px(view_proj, *world, *radius, w, h),
                    ),
                    _ => (None, 0.0),
                };
                Placed {
                    item,
                    at,
                    radius_px,
                }
            })
            .collect();
        let mut hasher = DefaultHasher::new();
        for p in &placed {
            p.item.text.hash(&mut hasher);
            std::mem::discriminant(&p.item.anchor).hash(&mut hasher);
            p.at.map(|(x, y)| (x.round() as i32, y.round() as i32))
                .hash(&mut hasher);
            (p.radius_px.round() as i32).hash(&mut hasher);
        }
        let key = hasher.finish();
        if self.key == Some(key) {
            return false;
        }
        self.key = Some(key);
        self.canvas.clear();
        self.has_content = false;
        self.bubbles = BubbleReport::default();
        let mut subtitles = Vec::new();
        let mut overlay = Vec::new();
        for p in &placed {
            match p.item.anchor {
                TextAnchor::Subtitle => subtitles.push(p.item.text.as_str()),
                TextAnchor::Overlay => overlay.push(p.item.text.as_str()),
                TextAnchor::Label { .. } => {
                    if let (Some(at), false) = (p.at, self.measure_only) {
                        self.label(&p.item.text, at);
                    }
                }
                TextAnchor::Bubble { .. }
                | TextAnchor::KeepClear { .. }
                | TextAnchor::KeepClearOfImage { .. } => {}
            }
        }
        // Bubbles last, over labels: each keeps clear of every face and of earlier bubbles.
        let mut avoid: Vec<Rect> = placed
            .iter()
            .filter(|p| {
                matches!(
                    p.item.anchor,
                    TextAnchor::KeepClear { .. } | TextAnchor::Bubble { .. }
                )
            })
            .filter_map(|p| p.at.map(|at| Rect::around(at, p.radius_px)))
            .collect();
        for p in &placed {
            if let TextAnchor::KeepClearOfImage { rect } = p.item.anchor {
                avoid.push(Rect {
                    x0: rect[0] * self.w(),
                    y0: rect[1] * self.h(),
                    x1: rect[2] * self.w(),
                    y1: rect[3] * self.h(),
                });
            }
        }
        if !subtitles.is_empty() {
            avoid.push(Rect {
                x0: 0.0,
                y0: self.h() * 0.8,
                x1: self.w(),
                y1: self.h(),
            });
        }
        for p in &placed {
            if let (TextAnchor::Bubble { .. }, Some(at)) = (&p.item.anchor, p.at) {
                let face = Rect::around(at, p.radius_px);
                let others: Vec<Rect> = avoid.iter().copied().filter(|r| *r != face).collect();
                let placement = self.bubble(&p.item.text, face, &others);
                avoid.push(placement.rect);
                self.bubbles.bubbles += 1;
                self.bubbles.clipped += usize::from(placement.clipped);
                self.bubbles.overlapping += usize::from(placement.overlapping);
            }
        }
        if self.measure_only {
            return true;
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

    /// Font size of speech bubbles: relative to the frame's height (readable at 640x360).
    pub fn bubble_px(&self) -> f32 {
        (self.h() * 0.036).max(11.0)
    }

    /// A white speech bubble beside the speaker's `face`, with a tail pointing at the face's
    /// edge, placed by [`place_bubble`] clear of `avoid`.
    fn bubble(&mut self, text: &str, face: Rect, avoid: &[Rect]) -> BubblePlacement {
        let px = self.bubble_px();
        let lines = self
            .text
            .wrap(Face::Sans, px, text, (self.w() * 0.3).max(px * 10.0));
        let (tw, th) = self.block_size(Face::Sans, px, &lines);
        let pad = px * 0.45;
        // At least wide enough for the tail's base between the rounded corners. Regression
        // (issue 14): an empty or one-character line made the bubble narrower than that and
        // the tail's clamp panicked (min > max), losing the condition's video.
        let (bw, bh) = ((tw + 2.0 * pad).max(2.0 * px), th + 2.0 * pad);
        let margin = (self.h() * 0.015).max(2.0);
        let gap = px * 0.9;
        let placement = place_bubble((bw, bh), face, avoid, (self.w(), self.h()), margin, gap);
        if self.measure_only {
            return placement;
        }
        let Rect { x0, y0, x1, y1 } = placement.rect;
        let radius = px * 0.5;
        let outline = (px * 0.08).max(1.0);
        let (fx, fy) = face.centre();
        // The tail leaves the edge facing the speaker and stops at the face's edge.
        let reach = (face.width() * 0.5 + 1.0).max(2.0);
        let (base, across, tip) = match placement.side {
            BubbleSide::Left => {
                let y = fy.clamp(
                    y0 + radius + px * 0.4,
                    (y1 - radius - px * 0.4).max(y0 + radius + px * 0.4),
                );
                ([x1 - 1.0, y], [0.0, 1.0], [fx - reach, fy])
            }
            BubbleSide::Right => {
                let y = fy.clamp(
                    y0 + radius + px * 0.4,
                    (y1 - radius - px * 0.4).max(y0 + radius + px * 0.4),
                );
                ([x0 + 1.0, y], [0.0, 1.0], [fx + reach, fy])
            }
            BubbleSide::Above => {
                let x = fx.clamp(
                    x0 + radius + px * 0.4,
                    (x1 - radius - px * 0.4).max(x0 + radius + px * 0.4),
                );
                ([x, y1 - 1.0], [1.0, 0.0], [fx, fy - reach])
            }
        };
        let half = px * 0.35;
        let corner = |s: f32, grow: f32| {
            [
                base[0] + across[0] * s * (half + grow),
                base[1] + across[1] * s * (half + grow),
            ]
        };
        let draw_tail = placement.rect.overlap(&Rect::around((tip[0], tip[1]), 0.5)) <= 0.0;
        if draw_tail {
            self.canvas
                .fill_triangle(corner(-1.0, outline), corner(1.0, outline), tip, INK, 0.9);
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
            // Pull the white tip back along the tail so the ink outline shows at its end.
            let (dx, dy) = (tip[0] - base[0], tip[1] - base[1]);
            let len = dx.hypot(dy).max(1.0);
            let t = [
                tip[0] - dx / len * outline * 2.0,
                tip[1] - dy / len * outline * 2.0,
            ];
            let inset = |c: [f32; 2]| [c[0] - dx / len, c[1] - dy / len];
            self.canvas.fill_triangle(
                inset(corner(-1.0, 0.0)),
                inset(corner(1.0, 0.0)),
                t,
                WHITE,
                1.0,
            );
        }
        self.lines(Face::Sans, px, &lines, x0 + pad, y0 + pad, tw, true, INK);
        placement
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

/// Lays out a frame's speech bubbles exactly as the video does, without drawing, and says
/// how many were clipped or overlapping (the legibility report).
pub struct BubbleAudit {
    painter: OverlayPainter,
}

impl BubbleAudit {
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        let mut painter = OverlayPainter::new(width, height)?;
        painter.measure_only = true;
        Ok(Self { painter })
    }

    /// The bubbles of `frame` as the renderer would place them.
    pub fn audit(&mut self, frame: &super::frame::FrameScene) -> BubbleReport {
        let (w, h) = (self.painter.canvas.width, self.painter.canvas.height);
        let vp = super::camera::view_proj(&frame.camera, w as f32 / h.max(1) as f32);
        self.painter.update(&frame.texts, &vp);
        self.painter.bubbles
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
                    p.bubble(text, Rect::around(at, 10.0), &[]);
                }
            }
        }
    }
}
