//! The check's figure: one panel per metric, a bar per condition (mean) with its 95%
//! interval, drawn with plotters into memory and saved as PNG.

use std::path::Path;

use anyhow::Context;
use plotters::coord::ranged1d::SegmentValue;
use plotters::prelude::*;

use crate::episode::Metrics;

use super::run::CheckReport;

/// Metrics drawn, in panel order (the intended effects first).
pub const PLOTTED: [&str; 8] = [
    "items_given",
    "human_final_unmet",
    "false_claims",
    "withheld_answers",
    "items_offered",
    "claims_made",
    "requests_answered",
    "robot_complete_s",
];

const COLOURS: [RGBColor; 6] = [
    RGBColor(120, 120, 120),
    RGBColor(214, 120, 40),
    RGBColor(50, 110, 190),
    RGBColor(110, 60, 160),
    RGBColor(40, 150, 90),
    RGBColor(190, 50, 60),
];

fn register_font() -> anyhow::Result<()> {
    static SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, SANS)
        .map_err(|_| anyhow::anyhow!("the shipped DejaVu Sans font could not be read"))
}

/// Draws the figure to `path` (written under a temporary name, then moved into place).
pub fn write_plot(report: &CheckReport, path: &Path) -> anyhow::Result<()> {
    register_font()?;
    let (w, h) = (1600u32, 820u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    draw(report, &mut buf, (w, h)).map_err(|e| anyhow::anyhow!("drawing the plot: {e}"))?;
    let img = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| anyhow::anyhow!("plot buffer has the wrong size"))?;
    let tmp = path.with_extension(format!("{}.partial.png", std::process::id()));
    img.save(&tmp)
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", tmp.display()))?;
    Ok(())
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
        let ymax = if top > 0.0 { top * 1.15 } else { 1.0 };
        let mut chart = ChartBuilder::on(panel)
            .caption(metric, ("sans-serif", 19))
            .margin(10)
            .x_label_area_size(10)
            .y_label_area_size(44)
            .build_cartesian_2d((0..n.saturating_sub(1)).into_segmented(), 0f64..ymax)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            // The legend names the bars. Hazard: plotters 0.3.7 loops forever computing key
            // points for `x_labels(0)`, so labels are asked for and left blank instead.
            .x_labels(n.max(1))
            .x_label_formatter(&|_| String::new())
            .label_style(("sans-serif", 12))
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
