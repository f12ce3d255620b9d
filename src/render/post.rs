//! CPU post-processing of read-back frames: FXAA, then the text overlay, applied while the
//! pixels are copied out of the staging buffer (so there is no extra full-image pass).
//!
//! Why on the CPU: on llvmpipe every full-screen texture fetch costs ~5 ms at 720p and a
//! shader runs both sides of every branch, so the former GPU FXAA pass cost ~21 ms a frame
//! for every pixel, edge or not, and the overlay fetch another ~5 ms. Here flat pixels are a
//! copy, only edge pixels (a few percent) pay for the filter, and the overlay touches only its
//! own spans. Values are sRGB-encoded bytes throughout, as FXAA and UI blending expect.
//!
//! Hazard: the output alpha is always 255 (the lit pass leaves blended alpha in the image).

use super::canvas::Canvas;

/// A run of overlay pixels with non-zero alpha: row `y`, columns `x0..x1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Span {
    pub y: u32,
    pub x0: u32,
    pub x1: u32,
}

/// The runs of `canvas` that hold anything (recomputed only when the overlay changes; only
/// the rows drawn on since the last clear are scanned).
pub fn spans(canvas: &Canvas, out: &mut Vec<Span>) {
    out.clear();
    let w = canvas.width as usize;
    let rows = canvas.touched_rows();
    let first = rows.start as usize;
    let band = &canvas.pixels[first * w * 4..rows.end as usize * w * 4];
    for (i, row) in band.chunks_exact(w * 4).enumerate() {
        let y = first + i;
        let mut x = 0;
        while x < w {
            if row[x * 4 + 3] == 0 {
                x += 1;
                continue;
            }
            let x0 = x;
            while x < w && row[x * 4 + 3] != 0 {
                x += 1;
            }
            out.push(Span {
                y: y as u32,
                x0: x0 as u32,
                x1: x as u32,
            });
        }
    }
}

/// Reusable scratch memory of the post-process.
#[derive(Default)]
pub struct PostProcess {
    /// One 8-bit luma per pixel.
    luma: Vec<u8>,
    /// Per pixel of the current row: 1 where FXAA must filter.
    edge: Vec<u8>,
}

/// A source image: RGBA8 rows `stride` bytes apart (the staging buffer's padded rows).
pub struct Source<'a> {
    pub pixels: &'a [u8],
    pub stride: usize,
    pub width: usize,
    pub height: usize,
}

const LUMA: [f32; 3] = [0.299, 0.587, 0.114];

impl Source<'_> {
    fn row(&self, y: usize) -> &[u8] {
        &self.pixels[y * self.stride..y * self.stride + self.width * 4]
    }

    #[inline]
    fn texel(&self, x: usize, y: usize) -> [f32; 3] {
        let i = y * self.stride + x * 4;
        let p = &self.pixels[i..i + 3];
        [p[0] as f32, p[1] as f32, p[2] as f32]
    }

    /// Bilinear sample at pixel-space `(x, y)` (integers are texel centres), clamped to the edge.
    fn bilinear(&self, x: f32, y: f32) -> [f32; 3] {
        let (mx, my) = ((self.width - 1) as f32, (self.height - 1) as f32);
        let (x, y) = (x.clamp(0.0, mx), y.clamp(0.0, my));
        let (x0, y0) = (x as usize, y as usize);
        let (fx, fy) = (x - x0 as f32, y - y0 as f32);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (a, b, c, d) = (
            self.texel(x0, y0),
            self.texel(x1, y0),
            self.texel(x0, y1),
            self.texel(x1, y1),
        );
        let mut out = [0.0; 3];
        for k in 0..3 {
            let top = a[k] + (b[k] - a[k]) * fx;
            let bottom = c[k] + (d[k] - c[k]) * fx;
            out[k] = top + (bottom - top) * fy;
        }
        out
    }
}

/// Rec. 601 luma of sRGB-encoded bytes, 0..255 (written so it vectorizes).
fn luma_row(row: &[u8], out: &mut [u8]) {
    for (l, p) in out.iter_mut().zip(row.chunks_exact(4)) {
        *l = ((p[0] as u32 * 77 + p[1] as u32 * 150 + p[2] as u32 * 29 + 128) >> 8) as u8;
    }
}

/// Copies a row of RGBA pixels with alpha forced to 255.
fn copy_opaque(src: &[u8], dst: &mut [u8]) {
    // As little-endian u32 pixels with the alpha byte or-ed in (this form vectorizes).
    for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
        let p = u32::from_le_bytes([s[0], s[1], s[2], s[3]]) | 0xff00_0000;
        d.copy_from_slice(&p.to_le_bytes());
    }
}

/// Marks the pixels of a row whose diagonal 3x3 neighbourhood has enough contrast for FXAA
/// (`up`, `mid`, `down`: luma rows, clamped at the image edge). Branch-free, so it vectorizes.
fn mark_edges(up: &[u8], mid: &[u8], down: &[u8], edge: &mut [u8]) {
    let w = mid.len();
    // FXAA's threshold max(0.0312, 0.125 * l_max) in 8-bit units.
    let test = |m: u8, nw: u8, ne: u8, sw: u8, se: u8| {
        let lo = m.min(nw).min(ne).min(sw).min(se);
        let hi = m.max(nw).max(ne).max(sw).max(se);
        u8::from(hi - lo >= (hi >> 3).max(8))
    };
    edge[0] = test(mid[0], up[0], up[1], down[0], down[1]);
    edge[w - 1] = test(mid[w - 1], up[w - 2], up[w - 1], down[w - 2], down[w - 1]);
    let inner = edge[1..w - 1]
        .iter_mut()
        .zip(&mid[1..w - 1])
        .zip(up[..w - 2].iter().zip(&up[2..]))
        .zip(down[..w - 2].iter().zip(&down[2..]));
    for (((e, &m), (&nw, &ne)), (&sw, &se)) in inner {
        *e = test(m, nw, ne, sw, se);
    }
}

impl PostProcess {
    /// Writes `src` tightly packed into `out` (`width * height * 4` bytes), with FXAA if `fxaa`,
    /// then composites `overlay` (straight alpha) over the pixels of `spans`.
    pub fn run(
        &mut self,
        src: &Source,
        out: &mut [u8],
        fxaa: bool,
        overlay: Option<(&Canvas, &[Span])>,
    ) {
        let (w, h) = (src.width, src.height);
        if fxaa && w >= 2 && h >= 2 {
            self.fxaa(src, out);
        } else {
            for (y, dst) in out.chunks_exact_mut(w * 4).enumerate() {
                copy_opaque(src.row(y), dst);
            }
        }
        if let Some((canvas, spans)) = overlay {
            composite(out, w, canvas, spans);
        }
    }

    /// FXAA, the cheap "console" variant (as the former GPU pass): a 3x3 contrast test, and on
    /// edges a blur along the edge from four bilinear taps. Flat pixels are copied.
    fn fxaa(&mut self, src: &Source, out: &mut [u8]) {
        let (w, h) = (src.width, src.height);
        self.luma.resize(w * h, 0);
        self.edge.resize(w, 0);
        luma_row(src.row(0), &mut self.luma[..w]);
        for (y, dst_row) in out.chunks_exact_mut(w * 4).enumerate() {
            let (up, down) = (y.saturating_sub(1), (y + 1).min(h - 1));
            if down > y {
                // One row ahead, so each source row is read from memory once and is still in
                // cache for the copy below (the frame is far larger than the caches).
                luma_row(src.row(down), &mut self.luma[down * w..(down + 1) * w]);
            }
            copy_opaque(src.row(y), dst_row);
            let luma = &self.luma;
            let row = |y: usize| &luma[y * w..(y + 1) * w];
            mark_edges(row(up), row(y), row(down), &mut self.edge);
            for x in 0..w {
                if self.edge[x] == 0 {
                    continue;
                }
                let (xl, xr) = (x.saturating_sub(1), (x + 1).min(w - 1));
                let l = |r: usize, x: usize| luma[r * w + x] as f32 * (1.0 / 255.0);
                let (nw, ne, sw, se) = (l(up, xl), l(up, xr), l(down, xl), l(down, xr));
                let l_m = l(y, x);
                let l_min = l_m.min(nw.min(ne).min(sw.min(se)));
                let l_max = l_m.max(nw.max(ne).max(sw.max(se)));
                let (dx, dy) = (-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
                let reduce = ((nw + ne + sw + se) * (0.25 / 8.0)).max(1.0 / 128.0);
                let rcp_min = 1.0 / (dx.abs().min(dy.abs()) + reduce);
                let (dx, dy) = (
                    (dx * rcp_min).clamp(-8.0, 8.0),
                    (dy * rcp_min).clamp(-8.0, 8.0),
                );
                let (fx, fy) = (x as f32, y as f32);
                let tap = |t: f32| src.bilinear(fx + dx * t, fy + dy * t);
                let a = add(tap(1.0 / 3.0 - 0.5), tap(2.0 / 3.0 - 0.5), 0.5);
                let outer = add(tap(-0.5), tap(0.5), 0.25);
                let b = [
                    a[0] * 0.5 + outer[0],
                    a[1] * 0.5 + outer[1],
                    a[2] * 0.5 + outer[2],
                ];
                let l_b = (b[0] * LUMA[0] + b[1] * LUMA[1] + b[2] * LUMA[2]) * (1.0 / 255.0);
                let c = if l_b < l_min || l_b > l_max { a } else { b };
                let dst = &mut dst_row[x * 4..x * 4 + 3];
                for k in 0..3 {
                    // Values stay in 0..=255 (averages of bytes): +0.5 and truncation round.
                    dst[k] = (c[k] + 0.5) as u8;
                }
            }
        }
    }
}

fn add(a: [f32; 3], b: [f32; 3], s: f32) -> [f32; 3] {
    [(a[0] + b[0]) * s, (a[1] + b[1]) * s, (a[2] + b[2]) * s]
}

/// `out = mix(out, overlay.rgb, overlay.a)` on the overlay's spans, in encoded values.
fn composite(out: &mut [u8], width: usize, canvas: &Canvas, spans: &[Span]) {
    for s in spans {
        let (y, x0, x1) = (s.y as usize, s.x0 as usize, s.x1 as usize);
        let i0 = (y * width + x0) * 4;
        let i1 = (y * width + x1) * 4;
        for (d, o) in out[i0..i1]
            .chunks_exact_mut(4)
            .zip(canvas.pixels[i0..i1].chunks_exact(4))
        {
            let a = o[3] as u32;
            for k in 0..3 {
                let v = d[k] as u32 * (255 - a) + o[k] as u32 * a;
                d[k] = ((v + 127) / 255) as u8;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: usize, h: usize, f: impl Fn(usize, usize) -> u8) -> Vec<u8> {
        let mut v = vec![0; w * h * 4];
        for y in 0..h {
            for x in 0..w {
                let g = f(x, y);
                v[(y * w + x) * 4..(y * w + x) * 4 + 4].copy_from_slice(&[g, g, g, 7]);
            }
        }
        v
    }

    #[test]
    fn flat_image_is_copied_with_opaque_alpha() {
        let (w, h) = (8, 4);
        let px = image(w, h, |_, _| 100);
        let src = Source {
            pixels: &px,
            stride: w * 4,
            width: w,
            height: h,
        };
        let mut out = vec![0; w * h * 4];
        PostProcess::default().run(&src, &mut out, true, None);
        assert!(out.chunks(4).all(|p| p == [100, 100, 100, 255]));
    }

    #[test]
    fn diagonal_edge_is_smoothed() {
        let (w, h) = (16, 16);
        let px = image(w, h, |x, y| if x > y { 255 } else { 0 });
        let src = Source {
            pixels: &px,
            stride: w * 4,
            width: w,
            height: h,
        };
        let mut out = vec![0; w * h * 4];
        PostProcess::default().run(&src, &mut out, true, None);
        let mid = (0..w * h)
            .filter(|i| (1..255).contains(&out[i * 4]))
            .count();
        assert!(
            mid > 8,
            "expected intermediate values along the edge, got {mid}"
        );
    }

    #[test]
    fn overlay_spans_blend_only_where_drawn() {
        let mut c = Canvas::new(4, 2);
        c.blend(1, 0, [255, 0, 0], 1.0);
        c.blend(2, 0, [255, 0, 0], 0.5);
        let mut s = Vec::new();
        spans(&c, &mut s);
        assert_eq!(s, vec![Span { y: 0, x0: 1, x1: 3 }]);
        let mut out = vec![0u8; 4 * 2 * 4];
        composite(&mut out, 4, &c, &s);
        assert_eq!(&out[4..8], &[255, 0, 0, 0]);
        assert_eq!(out[8], 128);
        assert_eq!(out[0], 0);
    }
}
