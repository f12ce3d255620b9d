//! What every figure the program draws shares (the check's, the sweep's and the analysis's):
//! the palette, the shipped font, PNG output moved into place whole, and the shaded grid of
//! counts of a confusion matrix.

use std::path::Path;

use anyhow::Context;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The result of drawing into a buffer.
pub type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Bar and line colours, in order (the first, grey, for a baseline).
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(120, 120, 120),
    RGBColor(214, 120, 40),
    RGBColor(50, 110, 190),
    RGBColor(110, 60, 160),
    RGBColor(40, 150, 90),
    RGBColor(190, 50, 60),
];

fn register_font() -> anyhow::Result<()> {
    static SANS: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, SANS)
        .map_err(|_| anyhow::anyhow!("the shipped DejaVu Sans font could not be read"))
}

/// Draws into an RGB buffer of `(w, h)` and saves it as PNG at `path` (written under a
/// temporary name, then moved into place).
pub fn write_png(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(&mut [u8], (u32, u32)) -> DrawResult,
) -> anyhow::Result<()> {
    register_font()?;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    draw(&mut buf, (w, h)).map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
    let img = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| anyhow::anyhow!("plot buffer has the wrong size"))?;
    let tmp = crate::cleanup::TempPath::new(
        path.with_extension(format!("{}.partial.png", std::process::id())),
    );
    img.save(tmp.path())
        .with_context(|| format!("cannot write {}", tmp.path().display()))?;
    std::fs::rename(tmp.path(), path)
        .with_context(|| format!("cannot move {} into place", tmp.path().display()))?;
    tmp.keep();
    Ok(())
}

/// Where a grid of counts goes: its top-left cell's corner and the cells' size, pixels.
#[derive(Clone, Copy, Debug)]
pub struct CountGrid {
    pub left: i32,
    pub top: i32,
    pub cell_w: i32,
    pub cell_h: i32,
    /// Outline the diagonal (the cells that should be full).
    pub outline_diagonal: bool,
}

/// Draws each row's label at the left edge and its counts as cells shaded from white (none)
/// to blue (all of the row).
pub fn draw_count_grid(
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    labels: &[String],
    counts: &[Vec<u64>],
    g: CountGrid,
) -> DrawResult {
    for (i, row) in counts.iter().enumerate() {
        let y = g.top + i as i32 * g.cell_h;
        root.draw(&Text::new(
            labels.get(i).cloned().unwrap_or_default(),
            (20, y + g.cell_h / 2 - 9),
            ("sans-serif", 15),
        ))?;
        let total = row.iter().sum::<u64>().max(1) as f64;
        for (j, &count) in row.iter().enumerate() {
            let x = g.left + j as i32 * g.cell_w;
            let share = count as f64 / total;
            let shade = |full: u8| (255.0 - share * (255.0 - f64::from(full))) as u8;
            let fill = RGBColor(shade(50), shade(110), shade(190));
            let cell = [(x, y), (x + g.cell_w - 4, y + g.cell_h - 4)];
            root.draw(&Rectangle::new(cell, fill.filled()))?;
            if g.outline_diagonal && i == j {
                root.draw(&Rectangle::new(cell, BLACK.stroke_width(2)))?;
            }
            let colour = if share > 0.55 { WHITE } else { BLACK };
            root.draw(&Text::new(
                count.to_string(),
                (x + g.cell_w / 2 - 14, y + g.cell_h / 2 - 12),
                ("sans-serif", 22).into_font().color(&colour),
            ))?;
        }
    }
    Ok(())
}
