//! A top-down sketch of a scene file that does not validate: what can be drawn is drawn
//! (floor, tables, areas, items, the human's work positions, the robot's base), the parts a
//! problem names are outlined in red and numbered, and the problems are listed beside.
//!
//! Issue 14: `preview` refused an invalid scene outright, so an author could not see the
//! layout they were fixing. The 3D preview needs a world, which only a valid scene makes;
//! this sketch needs nothing but the parsed file.

use std::path::Path;

use plotters::prelude::*;

use crate::scene::{Diagnostic, Location, Owner, SceneFile};

const SIZE: (u32, u32) = (1400, 800);
const MAP: (i32, i32) = (820, 760);
const RED: RGBColor = RGBColor(215, 30, 30);

/// The element paths a problem names: `items[3].mass` names `items[3]`.
fn named_element(d: &Diagnostic) -> Option<String> {
    match &d.location {
        Location::Field(path) => {
            let end = path.find(']').map(|i| i + 1)?;
            Some(path[..end].to_string())
        }
        Location::Span { .. } => None,
    }
}

/// World (x, y) metres to map pixels, +y up: the tables, work positions and robot base
/// (with 0.4 m around them) fill the map; the floor when nothing of those can be placed.
struct MapFrame {
    centre: (f32, f32),
    scale: f32,
}

impl MapFrame {
    fn new(file: &SceneFile) -> Self {
        let mut pts: Vec<(f32, f32)> = Vec::new();
        for t in &file.tables {
            pts.extend(corners(t.centre, (t.size.0, t.size.1), t.yaw_deg));
        }
        pts.extend(file.human.work_positions.iter().map(|w| w.at));
        pts.push((file.robot.base.0, file.robot.base.1));
        pts.retain(|(x, y)| x.is_finite() && y.is_finite() && x.abs() < 1e3 && y.abs() < 1e3);
        let (lo, hi) = pts.iter().fold(
            ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN)),
            |(lo, hi), p| {
                (
                    (lo.0.min(p.0), lo.1.min(p.1)),
                    (hi.0.max(p.0), hi.1.max(p.1)),
                )
            },
        );
        let (lo, hi) = if pts.is_empty() {
            ((-3.5, -3.0), (3.5, 3.0))
        } else {
            ((lo.0 - 0.4, lo.1 - 0.4), (hi.0 + 0.4, hi.1 + 0.4))
        };
        let span = ((hi.0 - lo.0).max(0.5), (hi.1 - lo.1).max(0.5));
        Self {
            centre: ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0),
            scale: (MAP.0 as f32 / span.0).min(MAP.1 as f32 / span.1),
        }
    }

    fn px(&self, (x, y): (f32, f32)) -> Option<(i32, i32)> {
        if !(x.is_finite() && y.is_finite()) {
            return None;
        }
        let px = 20.0 + MAP.0 as f32 / 2.0 + (x - self.centre.0) * self.scale;
        let py = 20.0 + MAP.1 as f32 / 2.0 - (y - self.centre.1) * self.scale;
        (px.abs() < 1e6 && py.abs() < 1e6).then_some((px as i32, py as i32))
    }
}

/// The corners of a `size` rectangle centred at `centre`, turned by `yaw_deg`.
fn corners(centre: (f32, f32), size: (f32, f32), yaw_deg: f32) -> [(f32, f32); 4] {
    let (s, c) = crate::math::sin_cos_f32(yaw_deg.to_radians());
    let (hx, hy) = (size.0 / 2.0, size.1 / 2.0);
    [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
        .map(|(x, y)| (centre.0 + c * x - s * y, centre.1 + s * x + c * y))
}

/// Where a point given in a table's frame lies on the floor.
fn on_table(table: ((f32, f32), f32), local: (f32, f32)) -> (f32, f32) {
    let ((cx, cy), yaw) = table;
    let (s, c) = crate::math::sin_cos_f32(yaw.to_radians());
    (
        cx + c * local.0 - s * local.1,
        cy + s * local.0 + c * local.1,
    )
}

/// Draws the sketch of `file` with its `problems` to `path` (PNG).
pub fn write_layout_sketch(
    file: &SceneFile,
    problems: &[Diagnostic],
    path: &Path,
) -> anyhow::Result<()> {
    let (w, h) = SIZE;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    draw(file, problems, &mut buf)
        .map_err(|e| anyhow::anyhow!("drawing the layout sketch: {e}"))?;
    let image = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| anyhow::anyhow!("sketch buffer has the wrong size"))?;
    let rgba = image::DynamicImage::ImageRgb8(image).to_rgba8();
    super::save_png(&rgba, path)?;
    Ok(())
}

fn draw(
    file: &SceneFile,
    problems: &[Diagnostic],
    buf: &mut [u8],
) -> Result<(), Box<dyn std::error::Error>> {
    static SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
    plotters::style::register_font("sans-serif", FontStyle::Normal, SANS)
        .map_err(|_| "the shipped DejaVu Sans font could not be read")?;
    let root = BitMapBackend::with_buffer(buf, SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let named: Vec<String> = problems.iter().filter_map(named_element).collect();
    let marked = |element: &str| named.iter().any(|n| n == element);
    let frame = MapFrame::new(file);
    let polygon = |pts: [(f32, f32); 4]| -> Option<Vec<(i32, i32)>> {
        pts.iter().map(|p| frame.px(*p)).collect()
    };
    let rgb = |c: (f32, f32, f32)| {
        let u = |v: f32| (v.clamp(0.0, 1.0) * 255.0) as u8;
        RGBColor(u(c.0), u(c.1), u(c.2))
    };
    // The floor, as far as the map shows it.
    root.draw(&Rectangle::new(
        [(20, 20), (20 + MAP.0, 20 + MAP.1)],
        rgb(file.floor.colour).mix(0.35).filled(),
    ))?;
    // A table's pose on the floor (centre, yaw), by id.
    let table_pose = |id: &str| {
        file.tables
            .iter()
            .find(|t| t.id == id)
            .map(|t| (t.centre, t.yaw_deg))
    };
    let closed = |p: &[(i32, i32)]| [p, &p[..1]].concat();
    for (i, t) in file.tables.iter().enumerate() {
        if let Some(p) = polygon(corners(t.centre, (t.size.0, t.size.1), t.yaw_deg)) {
            root.draw(&Polygon::new(p.clone(), rgb(t.colour).filled()))?;
            if marked(&format!("tables[{i}]")) {
                root.draw(&PathElement::new(closed(&p), RED.stroke_width(4)))?;
            }
        }
    }
    for (i, a) in file.areas.iter().enumerate() {
        let Some(table) = table_pose(&a.table) else {
            continue;
        };
        let centre = on_table(table, a.centre);
        let fill = match a.owner {
            Owner::Robot => RGBColor(120, 190, 230),
            Owner::Human => RGBColor(240, 190, 120),
            Owner::Shared => RGBColor(170, 220, 150),
        };
        if let Some(p) = polygon(corners(centre, a.size, table.1)) {
            root.draw(&Polygon::new(p.clone(), fill.filled()))?;
            let red = marked(&format!("areas[{i}]"));
            let style = if red {
                RED.stroke_width(4)
            } else {
                BLACK.stroke_width(1)
            };
            root.draw(&PathElement::new(closed(&p), style))?;
            root.draw(&Text::new(a.id.clone(), p[0], ("sans-serif", 13)))?;
        }
    }
    for (i, item) in file.items.iter().enumerate() {
        let Some(area) = file.areas.iter().find(|a| a.id == item.area) else {
            continue;
        };
        let Some(table) = table_pose(&area.table) else {
            continue;
        };
        let local = (area.centre.0 + item.at.0, area.centre.1 + item.at.1);
        if let Some(p) = frame.px(on_table(table, local)) {
            let red = marked(&format!("items[{i}]"));
            root.draw(&Circle::new(
                p,
                7,
                rgb(item.colour.unwrap_or((0.8, 0.8, 0.8))).filled(),
            ))?;
            root.draw(&Text::new(
                item.id.clone(),
                (p.0 + 9, p.1 - 6),
                ("sans-serif", 11),
            ))?;
            if red {
                root.draw(&Circle::new(p, 12, RED.stroke_width(3)))?;
            }
        }
    }
    for (i, wp) in file.human.work_positions.iter().enumerate() {
        if let Some(p) = frame.px(wp.at) {
            let red = marked(&format!("human.work_positions[{i}]"));
            root.draw(&Circle::new(
                p,
                10,
                if red { RED } else { BLUE }.stroke_width(3),
            ))?;
            root.draw(&Text::new(
                format!("human: {}", wp.id),
                (p.0 + 12, p.1 - 6),
                ("sans-serif", 13),
            ))?;
        }
    }
    if let Some(p) = frame.px((file.robot.base.0, file.robot.base.1)) {
        root.draw(&Rectangle::new(
            [(p.0 - 8, p.1 - 8), (p.0 + 8, p.1 + 8)],
            BLACK.filled(),
        ))?;
        root.draw(&Text::new(
            "robot base",
            (p.0 + 12, p.1 - 6),
            ("sans-serif", 13),
        ))?;
    }
    // The problems, beside the map.
    let x = MAP.0 + 50;
    root.draw(&Text::new(
        format!(
            "{}: {} problem(s), layout as far as it can be drawn",
            file.name,
            problems.len()
        ),
        (x, 20),
        ("sans-serif", 16),
    ))?;
    root.draw(&Text::new(
        "red: named by a problem",
        (x, 44),
        ("sans-serif", 14).into_font().color(&RED),
    ))?;
    let mut y = 76;
    for d in problems.iter().take(18) {
        let place = match &d.location {
            Location::Field(f) => f.clone(),
            Location::Span { line, col } => format!("{line}:{col}"),
        };
        let text: String = format!("{place}: {}", d.message)
            .chars()
            .take(140)
            .collect();
        for line in wrap(&text, 62).into_iter().take(3) {
            root.draw(&Text::new(line, (x, y), ("sans-serif", 13)))?;
            y += 17;
        }
        y += 6;
    }
    if problems.len() > 18 {
        root.draw(&Text::new(
            format!("… and {} more", problems.len() - 18),
            (x, y),
            ("sans-serif", 13),
        ))?;
    }
    root.present()?;
    Ok(())
}

/// `text` cut into lines of at most `width` characters, at spaces where it can.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_problem_names_the_element_its_field_path_starts_with() {
        let d = Diagnostic::field("items[3].mass", "is 0", "give a mass");
        assert_eq!(named_element(&d).as_deref(), Some("items[3]"));
        let d = Diagnostic::field("human.work_positions[1].at", "x", "y");
        assert_eq!(
            named_element(&d).as_deref(),
            Some("human.work_positions[1]")
        );
        assert_eq!(named_element(&Diagnostic::field("timing", "x", "y")), None);
        assert_eq!(wrap("aaa bbb ccc", 7), vec!["aaa bbb", "ccc"]);
    }
}
