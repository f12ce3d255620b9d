//! A CPU RGBA canvas (straight alpha, sRGB-encoded bytes) with anti-aliased shape fills.
//!
//! Used for the text overlay: boxes and glyphs are composited with the "over" operator, and the
//! result is uploaded as a texture and blended over the lit image in the final pass.

/// Straight-alpha sRGB RGBA pixels, row-major, top-left origin.
pub struct Canvas {
    pub width: u32,
    pub height: u32,
    /// Hazard: draw through the methods only; they track the touched rows that `clear` and
    /// the overlay's span scan rely on (a direct write there may never be cleared or shown).
    pub pixels: Vec<u8>,
    /// Rows drawn on since the last clear (`y0..y1`; empty when `y0 >= y1`).
    touched: (u32, u32),
}

impl Canvas {
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            pixels: vec![0; width as usize * height as usize * 4],
            touched: (height, 0),
        }
    }

    /// Clears the canvas (only the rows drawn on since the last clear).
    pub fn clear(&mut self) {
        let rows = self.touched_rows();
        let row = self.width as usize * 4;
        self.pixels[rows.start as usize * row..rows.end as usize * row].fill(0);
        self.touched = (self.height, 0);
    }

    /// The rows that may hold non-transparent pixels (everything outside is transparent).
    pub fn touched_rows(&self) -> std::ops::Range<u32> {
        let (y0, y1) = self.touched;
        if y0 < y1 { y0..y1 } else { 0..0 }
    }

    /// Composites `rgb` with opacity `alpha` (0..1) over the pixel at (x, y); out of range is ignored.
    #[inline]
    pub fn blend(&mut self, x: i32, y: i32, rgb: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i32 || y >= self.height as i32 || alpha <= 0.0 {
            return;
        }
        let (y0, y1) = self.touched;
        self.touched = (y0.min(y as u32), y1.max(y as u32 + 1));
        let i = (y as usize * self.width as usize + x as usize) * 4;
        let p = &mut self.pixels[i..i + 4];
        let sa = alpha.min(1.0);
        if p[3] == 0 {
            // Over an empty pixel (the common case on a fresh canvas): just the source.
            p[..3].copy_from_slice(&rgb);
            p[3] = (sa * 255.0 + 0.5) as u8;
            return;
        }
        let da = p[3] as f32 / 255.0;
        let oa = sa + da * (1.0 - sa);
        if oa <= 0.0 {
            return;
        }
        for c in 0..3 {
            let v = (rgb[c] as f32 * sa + p[c] as f32 * da * (1.0 - sa)) / oa;
            // v is in 0..=255; `as` saturates, +0.5 rounds (round() is a libm call).
            p[c] = (v + 0.5) as u8;
        }
        p[3] = (oa * 255.0 + 0.5) as u8;
    }

    /// Fills a rounded rectangle [x0, x1] x [y0, y1] (pixels, may be fractional), anti-aliased.
    #[allow(clippy::too_many_arguments)]
    pub fn fill_rounded_rect(
        &mut self,
        x0: f32,
        y0: f32,
        x1: f32,
        y1: f32,
        radius: f32,
        rgb: [u8; 3],
        alpha: f32,
    ) {
        let (cx, cy) = ((x0 + x1) * 0.5, (y0 + y1) * 0.5);
        let (hx, hy) = ((x1 - x0) * 0.5, (y1 - y0) * 0.5);
        let r = radius.min(hx).min(hy).max(0.0);
        let (ix0, iy0) = ((x0.floor() as i32).max(0), (y0.floor() as i32).max(0));
        let ix1 = (x1.ceil() as i32).min(self.width as i32);
        let iy1 = (y1.ceil() as i32).min(self.height as i32);
        for y in iy0..iy1 {
            for x in ix0..ix1 {
                let (px, py) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                let qx = px.abs() - (hx - r);
                let qy = py.abs() - (hy - r);
                // The square root is only needed in the corner regions.
                let outside = if qx > 0.0 && qy > 0.0 {
                    (qx * qx + qy * qy).sqrt()
                } else {
                    qx.max(qy).max(0.0)
                };
                let sdf = outside + qx.max(qy).min(0.0) - r;
                let cover = (0.5 - sdf).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.blend(x, y, rgb, alpha * cover);
                }
            }
        }
    }

    /// Fills a triangle, anti-aliased by the signed distance to its edges.
    pub fn fill_triangle(
        &mut self,
        a: [f32; 2],
        b: [f32; 2],
        c: [f32; 2],
        rgb: [u8; 3],
        alpha: f32,
    ) {
        let min_x = a[0].min(b[0]).min(c[0]).floor().max(0.0) as i32;
        let max_x = (a[0].max(b[0]).max(c[0]).ceil() as i32).min(self.width as i32);
        let min_y = a[1].min(b[1]).min(c[1]).floor().max(0.0) as i32;
        let max_y = (a[1].max(b[1]).max(c[1]).ceil() as i32).min(self.height as i32);
        let area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        if area.abs() < 1e-3 {
            return;
        }
        let sign = area.signum();
        let edge = |p: [f32; 2], q: [f32; 2], x: f32, y: f32| {
            let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
            let len = (ex * ex + ey * ey).sqrt().max(1e-6);
            sign * (ex * (y - p[1]) - ey * (x - p[0])) / len
        };
        for y in min_y..max_y {
            for x in min_x..max_x {
                let (fx, fy) = (x as f32 + 0.5, y as f32 + 0.5);
                let d = edge(a, b, fx, fy)
                    .min(edge(b, c, fx, fy))
                    .min(edge(c, a, fx, fy));
                let cover = (d + 0.5).clamp(0.0, 1.0);
                if cover > 0.0 {
                    self.blend(x, y, rgb, alpha * cover);
                }
            }
        }
    }
}
