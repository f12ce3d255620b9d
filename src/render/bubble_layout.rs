//! Where speech bubbles go: beside the speaker's head, inside the frame, never over a face
//! or another bubble (issue 16). Pure geometry in pixels, so it is tested without drawing.

/// An axis-aligned rectangle in pixels (origin top-left, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x0: f32,
    pub y0: f32,
    pub x1: f32,
    pub y1: f32,
}

impl Rect {
    pub fn around(centre: (f32, f32), half: f32) -> Rect {
        Rect {
            x0: centre.0 - half,
            y0: centre.1 - half,
            x1: centre.0 + half,
            y1: centre.1 + half,
        }
    }
    pub fn width(&self) -> f32 {
        self.x1 - self.x0
    }
    pub fn height(&self) -> f32 {
        self.y1 - self.y0
    }
    pub fn centre(&self) -> (f32, f32) {
        ((self.x0 + self.x1) * 0.5, (self.y0 + self.y1) * 0.5)
    }
    /// Area shared with `other` (0 when they only touch).
    pub fn overlap(&self, other: &Rect) -> f32 {
        let w = self.x1.min(other.x1) - self.x0.max(other.x0);
        let h = self.y1.min(other.y1) - self.y0.max(other.y0);
        if w > 0.0 && h > 0.0 { w * h } else { 0.0 }
    }
    /// Whether it lies within `0..width` x `0..height` less `margin`.
    pub fn inside(&self, width: f32, height: f32, margin: f32) -> bool {
        self.x0 >= margin - 1e-3
            && self.y0 >= margin - 1e-3
            && self.x1 <= width - margin + 1e-3
            && self.y1 <= height - margin + 1e-3
    }
    fn shifted(&self, dx: f32, dy: f32) -> Rect {
        Rect {
            x0: self.x0 + dx,
            y0: self.y0 + dy,
            x1: self.x1 + dx,
            y1: self.y1 + dy,
        }
    }
}

/// Which side of the speaker's head a bubble sits on (the tail leaves the opposite edge).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BubbleSide {
    Left,
    Right,
    Above,
}

/// Where a bubble went, and whether it had to break a rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BubblePlacement {
    pub rect: Rect,
    pub side: BubbleSide,
    /// Part of it lies outside the frame (it did not fit anywhere).
    pub clipped: bool,
    /// It covers a face or an earlier bubble (no free place was found).
    pub overlapping: bool,
}

/// Places a `size` bubble for a speaker whose head covers `face`, avoiding `avoid` (other
/// faces, earlier bubbles, subtitles), inside a `frame` of width x height with `margin`.
/// Candidates are tried beside the head towards the frame's centre first, then above, then
/// the other side; each is slid vertically (or horizontally when above) to stay inside the
/// frame. The first candidate that breaks no rule wins; else the one covering least.
pub fn place_bubble(
    size: (f32, f32),
    face: Rect,
    avoid: &[Rect],
    frame: (f32, f32),
    margin: f32,
    gap: f32,
) -> BubblePlacement {
    let (bw, bh) = size;
    let (fx, fy) = face.centre();
    let towards_left = fx > frame.0 * 0.5;
    let beside = |side: BubbleSide| {
        let x0 = match side {
            BubbleSide::Left => face.x0 - gap - bw,
            _ => face.x1 + gap,
        };
        // Level with the top of the head, the bubble a little higher than the face.
        let y0 = (fy - bh * 0.75).clamp(margin, (frame.1 - margin - bh).max(margin));
        Rect {
            x0,
            y0,
            x1: x0 + bw,
            y1: y0 + bh,
        }
    };
    let above = |lean: f32| {
        let y1 = face.y0 - gap;
        let x0 =
            (fx - bw * 0.5 + lean * bw * 0.5).clamp(margin, (frame.0 - margin - bw).max(margin));
        Rect {
            x0,
            y0: y1 - bh,
            x1: x0 + bw,
            y1,
        }
    };
    let (near, far) = if towards_left {
        (BubbleSide::Left, BubbleSide::Right)
    } else {
        (BubbleSide::Right, BubbleSide::Left)
    };
    let lean = if towards_left { -1.0 } else { 1.0 };
    let mut candidates = vec![
        (beside(near), near),
        (above(lean), BubbleSide::Above),
        (above(0.0), BubbleSide::Above),
        (beside(far), far),
    ];
    // Also the near side pushed up or down past whatever is in the way.
    for r in avoid {
        let base = beside(near);
        for dy in [r.y0 - gap - base.y1, r.y1 + gap - base.y0] {
            candidates.push((base.shifted(0.0, dy), near));
        }
    }
    let mut best: Option<(f32, BubblePlacement)> = None;
    for (rect, side) in candidates {
        let inside = rect.inside(frame.0, frame.1, margin);
        let covered: f32 = rect.overlap(&face) + avoid.iter().map(|a| rect.overlap(a)).sum::<f32>();
        let outside = {
            let clipped = Rect {
                x0: rect.x0.max(0.0),
                y0: rect.y0.max(0.0),
                x1: rect.x1.min(frame.0),
                y1: rect.y1.min(frame.1),
            };
            bw * bh - clipped.width().max(0.0) * clipped.height().max(0.0)
        };
        let placement = BubblePlacement {
            rect,
            side,
            clipped: !inside,
            overlapping: covered > 0.0,
        };
        if inside && covered <= 0.0 {
            return placement;
        }
        // Cutting text off is worse than covering: weigh pixels outside the frame double.
        let cost = covered + 2.0 * outside + if inside { 0.0 } else { 1.0 };
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, placement));
        }
    }
    best.map(|(_, p)| p).unwrap_or(BubblePlacement {
        rect: beside(near),
        side: near,
        clipped: true,
        overlapping: true,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME: (f32, f32) = (1280.0, 720.0);

    #[test]
    fn a_bubble_goes_beside_the_head_towards_the_centre_and_inside_the_frame() {
        let face = Rect::around((1000.0, 200.0), 30.0);
        let p = place_bubble((300.0, 80.0), face, &[], FRAME, 8.0, 10.0);
        assert_eq!(p.side, BubbleSide::Left);
        assert!(!p.clipped && !p.overlapping, "{p:?}");
        assert!(p.rect.x1 <= face.x0);
        let face = Rect::around((200.0, 200.0), 30.0);
        assert_eq!(
            place_bubble((300.0, 80.0), face, &[], FRAME, 8.0, 10.0).side,
            BubbleSide::Right
        );
    }

    #[test]
    fn a_head_at_the_top_edge_does_not_push_the_bubble_out_of_the_frame() {
        let face = Rect::around((640.0, 10.0), 30.0);
        let p = place_bubble((300.0, 80.0), face, &[], FRAME, 8.0, 10.0);
        assert!(p.rect.inside(FRAME.0, FRAME.1, 8.0), "{p:?}");
        assert!(!p.overlapping);
    }

    #[test]
    fn a_second_bubble_avoids_the_first() {
        let face = Rect::around((1000.0, 300.0), 30.0);
        let first = place_bubble((300.0, 80.0), face, &[], FRAME, 8.0, 10.0);
        let second = place_bubble((300.0, 80.0), face, &[first.rect], FRAME, 8.0, 10.0);
        assert_eq!(
            second.rect.overlap(&first.rect),
            0.0,
            "{first:?} {second:?}"
        );
        assert!(!second.overlapping && !second.clipped);
    }

    #[test]
    fn a_bubble_too_big_for_the_frame_is_reported_clipped() {
        let face = Rect::around((640.0, 360.0), 30.0);
        let p = place_bubble((1400.0, 80.0), face, &[], FRAME, 8.0, 10.0);
        assert!(p.clipped);
    }
}
