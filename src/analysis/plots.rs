//! The analysis's figures, drawn with plotters into memory and saved as PNG: `means.png`
//! (one panel per construct, a bar per condition with its 95% interval) and `confusion.png`
//! (intended × perceived conditions, counts shaded by row share).

use std::path::Path;

use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;

use crate::figure::{COLOURS, CountGrid, DrawResult, draw_count_grid};
use crate::study::StudyDesign;

use super::analyze::Analysis;

/// The figures' PNG output, with errors as the analysis reports them.
fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&mut [u8], (u32, u32)) -> DrawResult,
) -> Result<(), String> {
    crate::figure::write_png(path, size, draw).map_err(|e| format!("{e:#}"))
}

/// The panels' grid for `p` constructs: (columns, rows).
fn grid(p: usize) -> (usize, usize) {
    let cols = (1..=p.max(1)).find(|c| c * c >= p).unwrap_or(1);
    (cols, p.max(1).div_ceil(cols))
}

/// `means.png`.
pub fn write_means_plot(a: &Analysis, design: &StudyDesign, path: &Path) -> Result<(), String> {
    let (cols, rows) = grid(a.scores.constructs.len());
    let size = (80 + 640 * cols as u32, 70 + 400 * rows as u32);
    write_png(path, size, |buf, size| draw_means(a, design, buf, size))
}

fn draw_means(a: &Analysis, design: &StudyDesign, buf: &mut [u8], size: (u32, u32)) -> DrawResult {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(60);
    let n = a.included.len();
    title.draw(&Text::new(
        format!("Construct scores per condition: mean and 95% t interval, n = {n} participants"),
        (20, 16),
        ("sans-serif", 22),
    ))?;
    let scale = &design.survey.scale;
    let (ymin, ymax) = (f64::from(scale.min), f64::from(scale.max));
    let conditions = &a.scores.conditions;
    let v = conditions.len();
    let (cols, rows) = grid(a.scores.constructs.len());
    for (panel, construct) in body
        .split_evenly((rows, cols))
        .iter()
        .zip(&a.scores.constructs)
    {
        let label = design
            .survey
            .construct(construct)
            .map(|c| c.label.clone())
            .unwrap_or_else(|| construct.clone());
        let mut chart = ChartBuilder::on(panel)
            .caption(label, ("sans-serif", 19))
            .margin(12)
            .x_label_area_size(28)
            .y_label_area_size(56)
            .build_cartesian_2d((0..v.saturating_sub(1)).into_segmented(), ymin..ymax)?;
        let name_of = |x: &SegmentValue<usize>| match x {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                conditions.get(*i).cloned().unwrap_or_default()
            }
            SegmentValue::Last => String::new(),
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            // Hazard: plotters 0.3.7 loops forever computing key points for `x_labels(0)`.
            .x_labels(v.max(1))
            .x_label_formatter(&name_of)
            .y_desc(format!("score ({}–{})", scale.min, scale.max))
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 13))
            .draw()?;
        let of = |c: usize| {
            a.means
                .iter()
                .find(|m| m.condition == conditions[c] && &m.construct == construct)
        };
        chart.draw_series((0..v).filter_map(|c| {
            let m = of(c)?;
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(c), ymin),
                    (SegmentValue::Exact(c + 1), m.mean.clamp(ymin, ymax)),
                ],
                COLOURS[c % COLOURS.len()].filled(),
            );
            bar.set_margin(0, 0, 14, 14);
            Some(bar)
        }))?;
        chart.draw_series((0..v).filter_map(|c| {
            let m = of(c)?;
            (m.low.is_finite() && m.high.is_finite()).then(|| {
                PathElement::new(
                    vec![
                        (SegmentValue::CenterOf(c), m.low.clamp(ymin, ymax)),
                        (SegmentValue::CenterOf(c), m.high.clamp(ymin, ymax)),
                    ],
                    BLACK.stroke_width(2),
                )
            })
        }))?;
    }
    root.present()?;
    Ok(())
}

/// `confusion.png`.
pub fn write_confusion_plot(a: &Analysis, path: &Path) -> Result<(), String> {
    let n = a.rq2.labels.len() as u32;
    let widest = a
        .rq2
        .labels
        .iter()
        .map(|l| l.chars().count())
        .max()
        .unwrap_or(8) as u32;
    let cell_w = (9 * widest + 24).max(110);
    let left = 40 + 9 * widest;
    let size = ((left + cell_w * n + 40).max(760), 170 + 70 * n);
    write_png(path, size, |buf, size| {
        draw_confusion(a, (left as i32, cell_w as i32), buf, size)
    })
}

fn draw_confusion(
    a: &Analysis,
    (left, cell_w): (i32, i32),
    buf: &mut [u8],
    size: (u32, u32),
) -> DrawResult {
    let r = &a.rq2;
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, cell_h) = (130, 70);
    root.draw(&Text::new(
        format!(
            "Perceived conditions: accuracy {}/{} = {:.1}% [95% CI {:.1}%, {:.1}%], chance {:.1}%",
            r.correct,
            r.total,
            100.0 * r.accuracy,
            100.0 * r.low,
            100.0 * r.high,
            100.0 * r.chance
        ),
        (20, 14),
        ("sans-serif", 19),
    ))?;
    root.draw(&Text::new(
        format!(
            "intended condition (rows) \u{2192} perceived (columns); ties (score = own mean, read as low): {}",
            r.ties
        ),
        (20, 46),
        ("sans-serif", 15),
    ))?;
    for (j, name) in r.labels.iter().enumerate() {
        let x = left + j as i32 * cell_w + 6;
        root.draw(&Text::new(name.clone(), (x, top - 28), ("sans-serif", 15)))?;
    }
    let grid = CountGrid {
        left,
        top,
        cell_w,
        cell_h,
        outline_diagonal: true,
    };
    draw_count_grid(&root, &r.labels, &r.counts, grid)?;
    root.present()?;
    Ok(())
}
