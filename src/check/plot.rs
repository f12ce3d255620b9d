//! The check's figure: one panel per metric, a bar per condition (mean) with its 95%
//! interval, drawn with plotters into memory and saved as PNG.

use std::path::Path;

use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;

use crate::episode::Metrics;
use crate::figure::{COLOURS, CountGrid, draw_count_grid, write_png};

use super::run::CheckReport;

/// Metrics drawn, in panel order (the intended effects first).
pub const PLOTTED: [&str; 8] = [
    "items_given",
    "human_final_unmet",
    "false_claims",
    "withheld_answers",
    "items_offered",
    "claims_made",
    "questions_asked",
    "robot_complete_s",
];

/// The unit of a plotted metric, for its y axis (see docs/data.md).
fn unit(metric: &str) -> &'static str {
    match metric {
        "items_given" | "human_final_unmet" | "items_offered" => "items per episode",
        "false_claims" | "claims_made" => "statements per episode",
        "withheld_answers" | "questions_asked" => "questions per episode",
        "robot_complete_s" => "s (never: episode end)",
        _ => "per episode",
    }
}

/// Draws the figure to `path` (written under a temporary name, then moved into place).
pub fn write_plot(report: &CheckReport, path: &Path) -> anyhow::Result<()> {
    write_png(path, (1600, 900), |buf, size| draw(report, buf, size))
}

/// Draws the cross-validated confusion matrix to `path`: counts, shaded by row share.
pub fn write_confusion_plot(report: &CheckReport, path: &Path) -> anyhow::Result<()> {
    let n = report.confusion.labels.len() as u32;
    let size = (260 + 150 * n, 150 + 70 * n);
    write_png(path, size, |buf, size| draw_confusion(report, buf, size))
}

fn draw(
    report: &CheckReport,
    buf: &mut [u8],
    size: (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (title, body) = root.split_vertically(80);
    title.draw(&Text::new(
        format!(
            "Manipulation check: {} episodes per condition, mean and 95% interval",
            report.options.seeds
        ),
        (20, 10),
        ("sans-serif", 24),
    ))?;
    // The legend: one coloured square and name per condition, left to right.
    let mut x = 20;
    for (i, c) in report.conditions.iter().enumerate() {
        title.draw(&Rectangle::new(
            [(x, 50), (x + 16, 66)],
            COLOURS[i % COLOURS.len()].filled(),
        ))?;
        title.draw(&Text::new(c.name.clone(), (x + 22, 49), ("sans-serif", 17)))?;
        x += 40 + 10 * c.name.chars().count() as i32;
    }
    let n = report.conditions.len();
    for (panel, metric) in body.split_evenly((2, 4)).iter().zip(PLOTTED) {
        let Some(m) = Metrics::NAMES.iter().position(|x| *x == metric) else {
            continue;
        };
        let top = report
            .conditions
            .iter()
            .map(|c| c.metrics[m].high.max(c.metrics[m].mean))
            .filter(|v| v.is_finite())
            .fold(0.0f64, f64::max);
        // Headroom above the highest interval, so no error bar touches the frame.
        let ymax = if top > 0.0 { top * 1.2 } else { 1.0 };
        let names: Vec<String> = report.conditions.iter().map(|c| c.name.clone()).collect();
        let mut chart = ChartBuilder::on(panel)
            .caption(metric, ("sans-serif", 19))
            .margin(10)
            .x_label_area_size(26)
            .y_label_area_size(62)
            .build_cartesian_2d((0..n.saturating_sub(1)).into_segmented(), 0f64..ymax)?;
        let name_of = |v: &SegmentValue<usize>| match v {
            SegmentValue::CenterOf(i) | SegmentValue::Exact(i) => {
                names.get(*i).cloned().unwrap_or_default()
            }
            SegmentValue::Last => String::new(),
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            // Hazard: plotters 0.3.7 loops forever computing key points for `x_labels(0)`.
            .x_labels(n.max(1))
            .x_label_formatter(&name_of)
            .y_desc(unit(metric))
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 13))
            .draw()?;
        chart.draw_series(report.conditions.iter().enumerate().map(|(i, c)| {
            let mean = c.metrics[m].mean;
            let mut bar = Rectangle::new(
                [
                    (SegmentValue::Exact(i), 0.0),
                    (
                        SegmentValue::Exact(i + 1),
                        if mean.is_finite() { mean } else { 0.0 },
                    ),
                ],
                COLOURS[i % COLOURS.len()].filled(),
            );
            bar.set_margin(0, 0, 10, 10);
            bar
        }))?;
        // A mean of zero is drawn too: a line on the axis and the value above it.
        chart.draw_series(
            report
                .conditions
                .iter()
                .enumerate()
                .filter(|(_, c)| c.metrics[m].mean == 0.0)
                .flat_map(|(i, _)| {
                    let colour = COLOURS[i % COLOURS.len()];
                    [EmptyElement::at((SegmentValue::CenterOf(i), 0.0))
                        + Rectangle::new([(-30, -3), (30, 0)], colour.filled())
                        + Text::new("0", (-4, -20), ("sans-serif", 13))]
                }),
        )?;
        chart.draw_series(report.conditions.iter().enumerate().map(|(i, c)| {
            let s = &c.metrics[m];
            PathElement::new(
                vec![
                    (SegmentValue::CenterOf(i), s.low.max(0.0)),
                    (SegmentValue::CenterOf(i), s.high),
                ],
                BLACK.stroke_width(2),
            )
        }))?;
    }
    root.present()?;
    Ok(())
}

fn draw_confusion(
    report: &CheckReport,
    buf: &mut [u8],
    size: (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    let c = &report.confusion;
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (left, top, cell_w, cell_h) = (220, 110, 150, 70);
    root.draw(&Text::new(
        format!(
            "Conditions recovered from behaviour: {}-fold cross-validation, accuracy {:.1}%",
            c.folds,
            100.0 * c.accuracy
        ),
        (20, 14),
        ("sans-serif", 20),
    ))?;
    root.draw(&Text::new(
        "true condition (rows) \u{2192} predicted (columns)",
        (20, 46),
        ("sans-serif", 15),
    ))?;
    for (j, name) in c.labels.iter().enumerate() {
        let x = left + j as i32 * cell_w + 8;
        root.draw(&Text::new(name.clone(), (x, top - 26), ("sans-serif", 15)))?;
    }
    let counts: Vec<Vec<u64>> = c
        .counts
        .iter()
        .map(|row| row.iter().map(|&n| n as u64).collect())
        .collect();
    let grid = CountGrid {
        left,
        top,
        cell_w,
        cell_h,
        outline_diagonal: false,
    };
    draw_count_grid(&root, &c.labels, &counts, grid)?;
    root.present()?;
    Ok(())
}

/// The sweep's figure for one intended effect against one axis: the metric's mean over the
/// seeds (with its 95% bootstrap interval) at each weight of `axis`, one line per combination
/// of the other axes' weights, the threshold (if any) marked on the line whose context it has.
pub fn write_dose_plot(
    grid: &super::sweep::Grid,
    rows: &[super::sweep::SweepRow],
    metric: &str,
    axis: usize,
    thresholds: &[super::sweep::Threshold],
    path: &Path,
) -> anyhow::Result<()> {
    write_png(path, (1000, 640), |buf, size| {
        draw_dose(grid, rows, metric, axis, thresholds, buf, size)
    })
}

fn draw_dose(
    grid: &super::sweep::Grid,
    rows: &[super::sweep::SweepRow],
    metric: &str,
    axis: usize,
    thresholds: &[super::sweep::Threshold],
    buf: &mut [u8],
    size: (u32, u32),
) -> Result<(), Box<dyn std::error::Error>> {
    let m = Metrics::NAMES
        .iter()
        .position(|x| *x == metric)
        .ok_or("unknown metric")?;
    let name = &grid.axes[axis].name;
    let xs = &grid.axes[axis].values;
    let others: Vec<usize> = (0..grid.axes.len()).filter(|&b| b != axis).collect();
    let contexts: usize = others.iter().map(|&b| grid.axes[b].values.len()).product();
    // lines[c] = per weight of the axis: summary of the metric over the seeds.
    let mut lines = Vec::new();
    for c in 0..contexts {
        let mut idx = vec![0; grid.axes.len()];
        let mut rest = c;
        for &b in others.iter().rev() {
            idx[b] = rest % grid.axes[b].values.len();
            rest /= grid.axes[b].values.len();
        }
        let label = others
            .iter()
            .map(|&b| format!("{} {}", grid.axes[b].name, grid.axes[b].values[idx[b]]))
            .collect::<Vec<_>>()
            .join(", ");
        let context: Vec<(String, f64)> = others
            .iter()
            .map(|&b| (grid.axes[b].name.clone(), grid.axes[b].values[idx[b]]))
            .collect();
        let mut points = Vec::new();
        for (level, x) in xs.iter().enumerate() {
            idx[axis] = level;
            let p = grid.point(&idx);
            let values: Vec<f64> = rows
                .iter()
                .filter(|r| r.point == p)
                .map(|r| r.metrics.values()[m])
                .collect();
            points.push((*x, super::stats::summarise(&values)));
        }
        let threshold = thresholds
            .iter()
            .find(|t| t.virtue == *name && t.metric == metric && t.context == context)
            .and_then(|t| t.threshold());
        lines.push((label, points, threshold));
    }
    let top = lines
        .iter()
        .flat_map(|l| l.1.iter().map(|(_, s)| s.high.max(s.mean)))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    let ymax = if top > 0.0 { top * 1.2 } else { 1.0 };
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        (x0 - 1.0, x0 + 1.0)
    };
    let pad = (x1 - x0) * 0.03;
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let seeds = rows.iter().filter(|r| r.point == 0).count();
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{metric} against the weight of {name} (mean and 95% interval, {seeds} seeds per point)"),
            ("sans-serif", 19),
        )
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), 0f64..ymax)?;
    chart
        .configure_mesh()
        .x_desc(format!("weight of {name}"))
        .y_desc(unit(metric))
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .draw()?;
    for (i, (label, points, threshold)) in lines.iter().enumerate() {
        let colour = COLOURS[(i + 1) % COLOURS.len()];
        let series = chart.draw_series(std::iter::once(PathElement::new(
            points.iter().map(|(x, s)| (*x, s.mean)).collect::<Vec<_>>(),
            colour.stroke_width(2),
        )))?;
        if !label.is_empty() {
            series.label(label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(3))
            });
        }
        chart.draw_series(points.iter().map(|(x, s)| {
            PathElement::new(
                vec![(*x, s.low.max(0.0)), (*x, s.high)],
                colour.stroke_width(1),
            )
        }))?;
        chart.draw_series(
            points
                .iter()
                .map(|(x, s)| Circle::new((*x, s.mean), 4, colour.filled())),
        )?;
        if let Some(t) = threshold
            && let Some((_, s)) = points.iter().find(|(x, _)| x == t)
        {
            chart.draw_series(std::iter::once(
                EmptyElement::at((*t, s.mean))
                    + Circle::new((0, 0), 9, colour.stroke_width(2))
                    + Text::new("holds from here", (10, -22), ("sans-serif", 13)),
            ))?;
        }
    }
    if lines.iter().any(|l| !l.0.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()?;
    }
    root.present()?;
    Ok(())
}
