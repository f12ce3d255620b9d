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
/// faces, earlier bubbles, subtitles, insets), inside a `frame` of width x height with
/// `margin`. Candidates lie beside the head (either side, level with it or slid past
/// whatever is in the way) and above it; of those that break no rule, the one nearest the
/// head wins (a short tail), beside before above and the side towards the frame's centre
/// before the other. When none is
/// free, the one covering least is taken and reported.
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
    let clamp_y = |y0: f32| y0.clamp(margin, (frame.1 - margin - bh).max(margin));
    let clamp_x = |x0: f32| x0.clamp(margin, (frame.0 - margin - bw).max(margin));
    let rect = |x0: f32, y0: f32| Rect {
        x0,
        y0,
        x1: x0 + bw,
        y1: y0 + bh,
    };
    let mut candidates: Vec<(Rect, BubbleSide)> = Vec::new();
    // Beside: level with the head (a little higher), then slid above or below each obstacle.
    let mut levels = vec![clamp_y(fy - bh * 0.75)];
    for r in avoid {
        levels.push(clamp_y(r.y0 - gap - bh));
        levels.push(clamp_y(r.y1 + gap));
    }
    for side in [BubbleSide::Left, BubbleSide::Right] {
        let x0 = match side {
            BubbleSide::Left => face.x0 - gap - bw,
            _ => face.x1 + gap,
        };
        for &y0 in &levels {
            // Only where the tail can still reach the head from the bubble's side.
            if y0 <= fy && y0 + bh >= fy - face.height() {
                candidates.push((rect(x0, y0), side));
            }
        }
    }
    // Above: centred on the head, leaning either way, or slid past each obstacle.
    let y0 = face.y0 - gap - bh;
    let mut xs = vec![fx - bw * 0.5, fx - bw * 0.9, fx - bw * 0.1];
    for r in avoid {
        xs.push(r.x0 - gap - bw);
        xs.push(r.x1 + gap);
    }
    for x0 in xs {
        let x0 = clamp_x(x0);
        if x0 <= fx && x0 + bw >= fx {
            candidates.push((rect(x0, y0), BubbleSide::Above));
        }
    }
    let distance = |r: &Rect| {
        let dx = (r.x0 - fx).max(fx - r.x1).max(0.0);
        let dy = (r.y0 - fy).max(fy - r.y1).max(0.0);
        dx.hypot(dy)
    };
    let towards = |side: BubbleSide| match side {
        BubbleSide::Left => towards_left,
        BubbleSide::Right => !towards_left,
        BubbleSide::Above => true,
    };
    let mut best_free: Option<(f32, BubblePlacement)> = None;
    let mut best_any: Option<(f32, BubblePlacement)> = None;
    for (rect, side) in candidates {
        let inside = rect.inside(frame.0, frame.1, margin);
        let covered: f32 = rect.overlap(&face) + avoid.iter().map(|a| rect.overlap(a)).sum::<f32>();
        let placement = BubblePlacement {
            rect,
            side,
            clipped: !inside,
            overlapping: covered > 0.0,
        };
        // Beside the head is preferred: above it costs as much as 40 px more of tail (else
        // a bubble level with the head ties with one above it, and rounding picks the one
        // above, near the frame's top edge); away from the centre costs the same.
        let reach = distance(&rect)
            + if towards(side) { 0.0 } else { 40.0 }
            + if side == BubbleSide::Above { 40.0 } else { 0.0 };
        if inside && covered <= 0.0 {
            if best_free.as_ref().is_none_or(|(d, _)| reach < *d) {
                best_free = Some((reach, placement));
            }
            continue;
        }
        let outside = {
            let seen = Rect {
                x0: rect.x0.max(0.0),
                y0: rect.y0.max(0.0),
                x1: rect.x1.min(frame.0),
                y1: rect.y1.min(frame.1),
            };
            bw * bh - seen.width().max(0.0) * seen.height().max(0.0)
        };
        // Cutting text off is worse than covering: pixels outside the frame count double.
        let cost = covered + 2.0 * outside + if inside { 0.0 } else { 1.0 };
        if best_any.as_ref().is_none_or(|(c, _)| cost < *c) {
            best_any = Some((cost, placement));
        }
    }
    best_free
        .or(best_any)
        .map(|(_, p)| p)
        .unwrap_or(BubblePlacement {
            rect: rect(clamp_x(fx - bw * 0.5), clamp_y(face.y0 - gap - bh)),
            side: BubbleSide::Above,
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

    /// Regression (issue 16): a bubble level with the head and one above it were about
    /// equally near, and the one above won, at the frame's top edge. Beside is preferred
    /// unless it is much farther (here the face is a little wider than tall, so above is
    /// 5 px nearer).
    #[test]
    fn a_bubble_goes_beside_the_head_not_above_it_when_both_are_free() {
        // The human at the shared table in the default camera, its chest kept clear.
        let face = Rect {
            x0: 650.5068,
            y0: 85.9691,
            x1: 771.9832,
            y1: 197.44554,
        };
        let chest = Rect {
            x0: 620.5155,
            y0: 205.33759,
            x1: 793.2363,
            y1: 378.0584,
        };
        let p = place_bubble((330.019, 49.247993), face, &[chest], FRAME, 10.8, 23.328);
        assert_eq!(p.side, BubbleSide::Left, "{p:?}");
        assert!(p.rect.y0 > 60.0, "{p:?}");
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
