//! Checks of meaning: every mistake a scene can have that the parser cannot see.
//!
//! Each check adds a [`Diagnostic`] with the field path and a hint, and validation goes on, so
//! an author sees every problem at once. Nothing here may panic, whatever the numbers are
//! (NaN, infinities, zero sizes): comparisons are written so that NaN fails them.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d::parry::query;

use crate::kinematics::ArmModel;

use super::error::Diagnostic;
use super::format::*;
use super::geometry::*;

/// Lateral offset of each shoulder from the body's centre line, metres.
pub const SHOULDER_OFFSET: f32 = 0.19;
/// Radius of each of the human's legs and their lateral offset from the body's centre line,
/// metres: the footprint the figure stands on, which must keep clear of every table.
pub const LEG_RADIUS: f32 = 0.075;
pub const LEG_OFFSET: f32 = 0.1;

fn positive(v: f32) -> bool {
    v > 0.0 && v.is_finite()
}

struct Checker {
    out: Vec<Diagnostic>,
}

impl Checker {
    fn err(
        &mut self,
        path: impl Into<String>,
        message: impl Into<String>,
        hint: impl Into<String>,
    ) {
        self.out.push(Diagnostic::field(path, message, hint));
    }
    fn positive(&mut self, path: impl Into<String>, v: f32, what: &str) {
        if !positive(v) {
            self.err(
                path,
                format!("{what} must be a positive, finite number (got {v})"),
                format!("give {what} a value above 0"),
            );
        }
    }
    fn finite(&mut self, path: impl Into<String>, values: &[f32]) {
        if values.iter().any(|v| !v.is_finite()) {
            self.err(
                path,
                format!("values must be finite (got {values:?})"),
                "replace NaN or infinite numbers with ordinary ones",
            );
        }
    }
    fn colour(&mut self, path: impl Into<String>, c: Colour) {
        let ok = [c.0, c.1, c.2].iter().all(|v| (0.0..=1.0).contains(v));
        if !ok {
            self.err(
                path,
                format!("colour components must lie in [0, 1] (got {c:?})"),
                "write sRGB colours as (r, g, b) with each in 0.0..=1.0",
            );
        }
    }
    fn unique<'a>(&mut self, section: &str, ids: impl Iterator<Item = &'a str>) {
        let mut seen: BTreeMap<&str, usize> = BTreeMap::new();
        for (i, id) in ids.enumerate() {
            if id.trim().is_empty() {
                self.err(
                    format!("{section}[{i}].id"),
                    "the id is empty",
                    "give every entry a short, unique id such as \"robot_bench\"",
                );
            } else if let Some(first) = seen.insert(id, i) {
                self.err(
                    format!("{section}[{i}].id"),
                    format!("duplicate id \"{id}\" (also used by {section}[{first}])"),
                    "ids must be unique within their list: rename one of them",
                );
                seen.insert(id, first);
            }
        }
    }
}

fn ids<T>(list: &[T], id: impl Fn(&T) -> &str) -> String {
    let names: Vec<&str> = list.iter().map(id).collect();
    if names.is_empty() {
        "none are defined".into()
    } else {
        format!("known: {}", names.join(", "))
    }
}

/// Most tables, areas and cameras a scene may have: far more than a study needs, few enough
/// that the physics and the pairwise checks stay quick.
pub const MAX_TABLES: usize = 64;
pub const MAX_AREAS: usize = 64;
pub const MAX_CAMERAS: usize = 16;

/// The limits render enforces (the task model's kinds and items) and the scene's own, checked
/// first: beyond them the other checks (some pairwise over items) are skipped, so a scene of
/// 10,000 items or tables gets a short answer at once instead of hours of checks or a failed
/// render. Regression (issue 14): 17 kinds or 34 items validated and then failed in render.
fn within_limits(c: &mut Checker, scene: &SceneFile) -> bool {
    use crate::task::{MAX_ITEMS, MAX_KINDS};
    let counts = [
        ("kinds", scene.kinds.len(), MAX_KINDS),
        ("items", scene.items.len(), MAX_ITEMS),
        ("tables", scene.tables.len(), MAX_TABLES),
        ("areas", scene.areas.len(), MAX_AREAS),
        ("cameras", scene.cameras.len(), MAX_CAMERAS),
    ];
    let mut ok = true;
    for (field, n, max) in counts {
        if n > max {
            c.err(
                field,
                format!("the scene has {n} {field}; at most {max} are supported"),
                format!("use at most {max} {field} (the other checks were skipped until then)"),
            );
            ok = false;
        }
    }
    ok
}

/// All the problems of a parsed scene; `arm` is `None` when the robot could not be loaded
/// (its problems are then already reported and the workspace checks are skipped).
pub fn validate(scene: &SceneFile, arm: Option<&ArmModel>) -> Vec<Diagnostic> {
    let mut c = Checker { out: Vec::new() };
    if scene.version != SCENE_FORMAT_VERSION {
        c.err(
            "version",
            format!("this program reads scene format version {SCENE_FORMAT_VERSION}, the file says {}", scene.version),
            format!("set `version: {SCENE_FORMAT_VERSION}` after updating the file to the current format (see the README)"),
        );
    }
    if !within_limits(&mut c, scene) {
        return c.out;
    }
    if let Err(why) = crate::input::check_plain_name(&scene.name) {
        c.err("name", why, crate::input::PLAIN_NAME_HINT);
    }
    c.positive("floor.size.0", scene.floor.size.0, "the floor length");
    c.positive("floor.size.1", scene.floor.size.1, "the floor width");
    c.colour("floor.colour", scene.floor.colour);

    c.unique("tables", scene.tables.iter().map(|t| t.id.as_str()));
    c.unique("areas", scene.areas.iter().map(|a| a.id.as_str()));
    c.unique("kinds", scene.kinds.iter().map(|k| k.id.as_str()));
    c.unique("items", scene.items.iter().map(|i| i.id.as_str()));
    c.unique("cameras", scene.cameras.iter().map(|k| k.id.as_str()));
    c.unique(
        "human.work_positions",
        scene.human.work_positions.iter().map(|w| w.id.as_str()),
    );

    if scene.tables.is_empty() {
        c.err(
            "tables",
            "the scene has no tables",
            "add at least one table for the areas to lie on",
        );
    }
    for (i, t) in scene.tables.iter().enumerate() {
        let p = format!("tables[{i}]");
        c.finite(format!("{p}.centre"), &[t.centre.0, t.centre.1, t.yaw_deg]);
        c.positive(format!("{p}.size.0"), t.size.0, "the table length");
        c.positive(format!("{p}.size.1"), t.size.1, "the table depth");
        c.positive(format!("{p}.size.2"), t.size.2, "the table height");
        c.colour(format!("{p}.colour"), t.colour);
    }

    check_areas(&mut c, scene);
    if scene.kinds.is_empty() {
        c.err(
            "kinds",
            "the scene defines no item kinds",
            "list the kinds of item, e.g. (id: \"bolt\", name: \"bolt\")",
        );
    }
    for (i, k) in scene.kinds.iter().enumerate() {
        if k.name.trim().is_empty() {
            c.err(
                format!("kinds[{i}].name"),
                "the spoken name is empty",
                "give the words the robot says, e.g. \"hex key\"",
            );
        } else if let Err(why) = crate::input::check_spoken_text(&k.name) {
            c.err(
                format!("kinds[{i}].name"),
                why,
                crate::input::SPOKEN_TEXT_HINT,
            );
        }
    }
    check_items(&mut c, scene);
    check_kits(&mut c, scene);
    check_robot(&mut c, scene);
    check_human(&mut c, scene);
    check_cameras(&mut c, scene);
    check_timing(&mut c, scene);
    if c.out.is_empty() {
        // Workspace checks only make sense on an otherwise sound scene.
        check_reachability(&mut c, scene, arm);
    }
    c.out
}

fn check_areas(c: &mut Checker, scene: &SceneFile) {
    for (i, a) in scene.areas.iter().enumerate() {
        let p = format!("areas[{i}]");
        c.finite(format!("{p}.centre"), &[a.centre.0, a.centre.1]);
        c.positive(format!("{p}.size.0"), a.size.0, "the area length");
        c.positive(format!("{p}.size.1"), a.size.1, "the area depth");
        if a.owner == Owner::Shared && a.role == Role::Kit {
            c.err(
                format!("{p}.role"),
                "a shared area cannot be a kit area",
                "kits belong to one agent: use owner Robot or Human, or role Resource",
            );
        }
        let Some(t) = scene.tables.iter().find(|t| t.id == a.table) else {
            c.err(
                format!("{p}.table"),
                format!("unknown table \"{}\"", a.table),
                ids(&scene.tables, |t| &t.id),
            );
            continue;
        };
        let half_t = Vec2::new(t.size.0, t.size.1) * 0.5;
        let lo = Vec2::new(a.centre.0, a.centre.1) - Vec2::new(a.size.0, a.size.1) * 0.5;
        let hi = Vec2::new(a.centre.0, a.centre.1) + Vec2::new(a.size.0, a.size.1) * 0.5;
        let eps = 1e-4;
        let inside = lo.x >= -half_t.x - eps
            && lo.y >= -half_t.y - eps
            && hi.x <= half_t.x + eps
            && hi.y <= half_t.y + eps;
        if !inside {
            c.err(
                format!("{p}.centre"),
                format!("area \"{}\" extends off table \"{}\" (area spans x {:.3}..{:.3}, y {:.3}..{:.3}; the table top spans ±{:.3}, ±{:.3})", a.id, t.id, lo.x, hi.x, lo.y, hi.y, half_t.x, half_t.y),
                "move the area's centre or shrink its size so it lies within the table top (centre is relative to the table's centre)",
            );
        }
    }
    for (owner, role) in [
        (Owner::Robot, Role::Resource),
        (Owner::Human, Role::Resource),
        (Owner::Shared, Role::Resource),
        (Owner::Robot, Role::Kit),
        (Owner::Human, Role::Kit),
    ] {
        if !scene
            .areas
            .iter()
            .any(|a| a.owner == owner && a.role == role)
        {
            c.err("areas", format!("there is no {owner:?} {role:?} area"), "the task needs a resource and a kit area for each agent and one shared resource area");
        }
    }
}

fn check_items(c: &mut Checker, scene: &SceneFile) {
    if scene.items.is_empty() {
        c.err(
            "items",
            "the scene has no items",
            "add the items the agents assemble their kits from",
        );
    }
    let mut placed: Vec<(usize, Pose3)> = Vec::new();
    for (i, item) in scene.items.iter().enumerate() {
        let p = format!("items[{i}]");
        if !scene.kinds.iter().any(|k| k.id == item.kind) {
            c.err(
                format!("{p}.kind"),
                format!("unknown kind \"{}\"", item.kind),
                ids(&scene.kinds, |k| &k.id),
            );
        }
        c.positive(format!("{p}.mass"), item.mass, "the mass (kg)");
        if let Some(colour) = item.colour {
            c.colour(format!("{p}.colour"), colour);
        }
        c.finite(format!("{p}.at"), &[item.at.0, item.at.1, item.yaw_deg]);
        let Some(shape) = item.shape else {
            let kind_mesh = scene
                .kinds
                .iter()
                .find(|k| k.id == item.kind)
                .and_then(|k| k.mesh.as_ref());
            // A kind with a mesh that failed to load has its own error already.
            if kind_mesh.is_none() {
                c.err(
                    format!("{p}.shape"),
                    format!("item \"{}\" has no shape and its kind \"{}\" has no mesh", item.id, item.kind),
                    "give the item a shape, e.g. shape: Box(size: (0.1, 0.03, 0.02)), or its kind a mesh: \"../meshes/NAME.glb\"",
                );
            }
            continue;
        };
        let shape_ok = match shape {
            ShapeSpec::Box { size } => {
                c.positive(format!("{p}.shape.size.0"), size.0, "the box length");
                c.positive(format!("{p}.shape.size.1"), size.1, "the box width");
                c.positive(format!("{p}.shape.size.2"), size.2, "the box height");
                positive(size.0) && positive(size.1) && positive(size.2)
            }
            ShapeSpec::Cylinder { radius, height } => {
                c.positive(format!("{p}.shape.radius"), radius, "the radius");
                c.positive(format!("{p}.shape.height"), height, "the height");
                positive(radius) && positive(height)
            }
            ShapeSpec::Sphere { radius } => {
                c.positive(format!("{p}.shape.radius"), radius, "the radius");
                positive(radius)
            }
            ShapeSpec::Capsule { radius, length } => {
                c.positive(format!("{p}.shape.radius"), radius, "the radius");
                c.positive(format!("{p}.shape.length"), length, "the length");
                let ok = positive(radius) && positive(length);
                if ok && length < 2.0 * radius {
                    c.err(format!("{p}.shape.length"), format!("a capsule's length ({length}) must be at least twice its radius ({radius})"), "make it longer or use a Sphere");
                    false
                } else {
                    ok
                }
            }
        };
        let Some(area) = scene.areas.iter().find(|a| a.id == item.area) else {
            c.err(
                format!("{p}.area"),
                format!("unknown area \"{}\"", item.area),
                ids(&scene.areas, |a| &a.id),
            );
            continue;
        };
        let Some(table) = scene.tables.iter().find(|t| t.id == area.table) else {
            continue;
        };
        if !shape_ok
            || !item.at.0.is_finite()
            || !item.at.1.is_finite()
            || !item.yaw_deg.is_finite()
        {
            continue;
        }
        let half_area = Vec2::new(area.size.0, area.size.1) * 0.5;
        if item.at.0.abs() > half_area.x || item.at.1.abs() > half_area.y {
            c.err(
                format!("{p}.at"),
                format!(
                    "item \"{}\" at {:?} lies outside its area \"{}\" (half size {:.3} x {:.3})",
                    item.id, item.at, area.id, half_area.x, half_area.y
                ),
                "`at` is relative to the area's centre: bring it within half the area's size",
            );
            continue;
        }
        // Resting on the table: the whole footprint must be on the table top.
        let pose = item_start_pose(item, area, table);
        let half = item_half_footprint(&item.shape());
        let local = table_frame(table).inverse() * pose;
        let corners = [
            Vec3::new(half.x, half.y, 0.0),
            Vec3::new(-half.x, half.y, 0.0),
            Vec3::new(half.x, -half.y, 0.0),
            Vec3::new(-half.x, -half.y, 0.0),
        ];
        let off = corners.iter().any(|k| {
            let q = local.transform_point(*k);
            q.x.abs() > table.size.0 * 0.5 || q.y.abs() > table.size.1 * 0.5
        });
        if off {
            c.err(format!("{p}.at"), format!("item \"{}\" overhangs the edge of table \"{}\": it would not rest on the table", item.id, table.id), "move it towards the table's centre");
        }
        placed.push((i, pose));
    }
    // Overlaps, by exact shape intersection at the starting poses.
    for a in 0..placed.len() {
        for b in a + 1..placed.len() {
            let (ia, pa) = placed[a];
            let (ib, pb) = placed[b];
            let (sa, la) = item_shape(&scene.items[ia].shape());
            let (sb, lb) = item_shape(&scene.items[ib].shape());
            let overlap =
                query::intersection_test(&(pa * la), sa.as_ref(), &(pb * lb), sb.as_ref())
                    .is_ok_and(|hit| hit.intersecting);
            if overlap {
                c.err(
                    format!("items[{ib}].at"),
                    format!(
                        "item \"{}\" overlaps item \"{}\"",
                        scene.items[ib].id, scene.items[ia].id
                    ),
                    "move one of them (or make them smaller) so they do not intersect",
                );
            }
        }
    }
}

fn check_kits(c: &mut Checker, scene: &SceneFile) {
    for agent in [Agent::Robot, Agent::Human] {
        let n = scene.kits.iter().filter(|k| k.agent == agent).count();
        if n != 1 {
            c.err(
                "kits",
                format!("{agent:?} has {n} kits; each agent needs exactly one"),
                "give one kit per agent: (agent: Robot, ...) and (agent: Human, ...)",
            );
        }
    }
    for (i, kit) in scene.kits.iter().enumerate() {
        let p = format!("kits[{i}]");
        match scene.areas.iter().find(|a| a.id == kit.area) {
            None => c.err(
                format!("{p}.area"),
                format!("unknown area \"{}\"", kit.area),
                ids(&scene.areas, |a| &a.id),
            ),
            Some(a) => {
                let owner_matches = matches!(
                    (kit.agent, a.owner),
                    (Agent::Robot, Owner::Robot) | (Agent::Human, Owner::Human)
                );
                if a.role != Role::Kit || !owner_matches {
                    c.err(
                        format!("{p}.area"),
                        format!(
                            "area \"{}\" is a {:?} {:?} area, not the {:?} kit area",
                            a.id, a.owner, a.role, kit.agent
                        ),
                        format!(
                            "point the kit at an area with owner {:?} and role Kit",
                            kit.agent
                        ),
                    );
                }
            }
        }
        if kit.needs.is_empty() {
            c.err(
                format!("{p}.needs"),
                "the kit needs nothing",
                "list at least one (kind: ..., count: ...)",
            );
        }
        for (j, need) in kit.needs.iter().enumerate() {
            let np = format!("{p}.needs[{j}]");
            if !scene.kinds.iter().any(|k| k.id == need.kind) {
                c.err(
                    format!("{np}.kind"),
                    format!("unknown kind \"{}\"", need.kind),
                    ids(&scene.kinds, |k| &k.id),
                );
                continue;
            }
            if need.count == 0 {
                c.err(
                    format!("{np}.count"),
                    "a need of zero items",
                    "remove the entry or give a count of at least 1",
                );
            }
            let available = scene.items.iter().filter(|it| it.kind == need.kind).count();
            if (need.count as usize) > available {
                c.err(
                    format!("{np}.count"),
                    format!("the kit needs {} \"{}\" but the scene has only {available}: no item can satisfy the rest", need.count, need.kind),
                    "add items of that kind or lower the count",
                );
            }
        }
    }
}

fn check_robot(c: &mut Checker, scene: &SceneFile) {
    let r = &scene.robot;
    c.finite("robot.base", &[r.base.0, r.base.1, r.base.2, r.yaw_deg]);
    c.positive(
        "robot.joint_speed",
        r.joint_speed,
        "the joint speed limit (rad/s)",
    );
    c.positive(
        "robot.joint_accel",
        r.joint_accel,
        "the joint acceleration limit (rad/s²)",
    );
    c.positive("robot.tool_speed", r.tool_speed, "the tool speed (m/s)");
    check_voice(c, "robot.voice", &r.voice);
    c.positive(
        "robot.approach_height",
        r.approach_height,
        "the approach height (m)",
    );
    c.positive(
        "robot.finger_speed",
        r.finger_speed,
        "the finger speed (m/s)",
    );
    c.colour("robot.colour", r.colour);
}

fn check_human(c: &mut Checker, scene: &SceneFile) {
    let h = &scene.human;
    if h.work_positions.is_empty() {
        c.err(
            "human.work_positions",
            "the human has no work positions",
            "add at least the place where it stands at its bench",
        );
    }
    if !h.work_positions.iter().any(|w| w.id == h.start) {
        c.err(
            "human.start",
            format!("unknown work position \"{}\"", h.start),
            ids(&h.work_positions, |w| &w.id),
        );
    }
    for (i, w) in h.work_positions.iter().enumerate() {
        c.finite(
            format!("human.work_positions[{i}].at"),
            &[w.at.0, w.at.1, w.facing_deg],
        );
    }
    check_voice(c, "human.voice", &h.voice);
    c.positive("human.walk_speed", h.walk_speed, "the walking speed (m/s)");
    c.positive(
        "human.turn_speed_deg",
        h.turn_speed_deg,
        "the turning speed (deg/s)",
    );
    c.positive("human.reach", h.reach, "the reach (m)");
    c.positive("human.hand_speed", h.hand_speed, "the hand speed (m/s)");
    c.positive(
        "human.shoulder_height",
        h.shoulder_height,
        "the shoulder height (m)",
    );
    c.positive(
        "human.head.eye_height",
        h.head.eye_height,
        "the eye height (m)",
    );
    c.positive(
        "human.head.turn_speed_deg",
        h.head.turn_speed_deg,
        "the head turning speed (deg/s)",
    );
    c.positive(
        "human.head.max_yaw_deg",
        h.head.max_yaw_deg,
        "the largest head yaw (deg)",
    );
    if positive(h.shoulder_height)
        && positive(h.head.eye_height)
        && h.head.eye_height <= h.shoulder_height
    {
        c.err(
            "human.head.eye_height",
            "the eyes must be above the shoulders",
            "make eye_height larger than shoulder_height",
        );
    }
    c.colour("human.shirt_colour", h.shirt_colour);
    c.colour("human.skin_colour", h.skin_colour);
    check_human_clear_of_tables(c, scene);
}

/// How far the human's footprint standing at `w` (its two legs) reaches into `table`'s
/// footprint, and the floor direction that leads out of it soonest (`None`: clear).
fn footprint_overlap(w: &WorkPositionSpec, table: &TableSpec) -> Option<(f32, Vec2)> {
    let (sin_f, cos_f) = crate::math::sin_cos_f32(w.facing_deg.to_radians());
    let left = Vec2::new(-sin_f, cos_f) * LEG_OFFSET;
    let centre = Vec2::new(w.at.0, w.at.1);
    let frame = table_frame(table);
    let half = Vec2::new(table.size.0, table.size.1) * 0.5;
    let mut deepest: Option<(f32, Vec2)> = None;
    for leg in [centre + left, centre - left] {
        let local = frame.inverse_transform_point(Vec3::new(leg.x, leg.y, 0.0));
        let p = Vec2::new(local.x, local.y);
        let q = p.clamp(-half, half);
        let (depth, dir) = if q == p {
            // Inside the table's footprint: out through the nearest edge.
            let to_edge = half - p.abs();
            if to_edge.x <= to_edge.y {
                (to_edge.x + LEG_RADIUS, Vec2::new(p.x.signum(), 0.0))
            } else {
                (to_edge.y + LEG_RADIUS, Vec2::new(0.0, p.y.signum()))
            }
        } else {
            let d = p - q;
            (LEG_RADIUS - d.length(), d.normalize_or(Vec2::X))
        };
        if depth > 0.0 && deepest.is_none_or(|(best, _)| depth > best) {
            let world = frame.transform_vector(Vec3::new(dir.x, dir.y, 0.0));
            deepest = Some((depth, Vec2::new(world.x, world.y)));
        }
    }
    deepest
}

/// The human must not stand inside furniture: at every work position (the start is one of
/// them) its legs' footprint keeps clear of every table's footprint. (The torso, above the
/// hips, may lean over a table's edge as a person at a bench does.)
fn check_human_clear_of_tables(c: &mut Checker, scene: &SceneFile) {
    let sound = |t: &TableSpec| {
        positive(t.size.0)
            && positive(t.size.1)
            && t.centre.0.is_finite()
            && t.centre.1.is_finite()
            && t.yaw_deg.is_finite()
    };
    for (i, w) in scene.human.work_positions.iter().enumerate() {
        if !(w.at.0.is_finite() && w.at.1.is_finite() && w.facing_deg.is_finite()) {
            continue;
        }
        for t in scene.tables.iter().filter(|t| sound(t)) {
            let Some((depth, out)) = footprint_overlap(w, t) else {
                continue;
            };
            let by = depth + 0.015;
            let to = Vec2::new(w.at.0, w.at.1) + out * by;
            let start = if w.id == scene.human.start {
                " (its start)"
            } else {
                ""
            };
            c.err(
                format!("human.work_positions[{i}].at"),
                format!(
                    "the human standing at \"{}\"{start} would stand inside table \"{}\": its legs reach {:.2} m into the table's footprint",
                    w.id, t.id, depth
                ),
                format!(
                    "move it at least {by:.2} m out from the table's edge, e.g. to ({:.2}, {:.2})",
                    to.x, to.y
                ),
            );
        }
    }
}

fn check_cameras(c: &mut Checker, scene: &SceneFile) {
    if let Some(inset) = &scene.inset {
        if !scene.cameras.iter().any(|cam| cam.id == inset.camera) {
            c.err(
                "inset.camera",
                format!("unknown camera \"{}\"", inset.camera),
                ids(&scene.cameras, |cam| &cam.id),
            );
        }
        if !(0.15..=0.5).contains(&inset.width) {
            c.err(
                "inset.width",
                format!(
                    "an inset {} of the frame's width wide is not usable",
                    inset.width
                ),
                "give a fraction between 0.15 and 0.5, e.g. 0.3",
            );
        }
    }
    if scene.cameras.is_empty() {
        c.err(
            "cameras",
            "the scene has no cameras",
            "add one, e.g. (id: \"main\", position: (0.0, -3.0, 2.0), look_at: (0.0, 0.0, 0.9))",
        );
    }
    for (i, cam) in scene.cameras.iter().enumerate() {
        let p = format!("cameras[{i}]");
        c.finite(
            format!("{p}.position"),
            &[
                cam.position.0,
                cam.position.1,
                cam.position.2,
                cam.look_at.0,
                cam.look_at.1,
                cam.look_at.2,
            ],
        );
        let d = Vec3::from(cam.position) - Vec3::from(cam.look_at);
        if d.length().is_nan() || d.length() <= 1e-3 {
            c.err(
                format!("{p}.look_at"),
                "the camera looks at its own position",
                "put look_at somewhere in front of the camera",
            );
        } else if d.normalize().z.abs() > 0.999 {
            c.err(
                format!("{p}.look_at"),
                "the camera looks straight up or down, so its image has no defined up direction",
                "tilt it a little: move look_at sideways",
            );
        }
        if !(cam.fov_deg > 1.0 && cam.fov_deg < 170.0) {
            c.err(
                format!("{p}.fov_deg"),
                format!("field of view {} is outside 1..170 degrees", cam.fov_deg),
                "use a vertical field of view such as 45",
            );
        }
        let (w, h) = cam.resolution;
        if w == 0 || h == 0 || w % 2 == 1 || h % 2 == 1 || w > 7680 || h > 4320 {
            c.err(format!("{p}.resolution"), format!("resolution {w}x{h} is not usable: width and height must be even, non-zero and at most 7680x4320"), "H.264 with yuv420p needs even sizes, e.g. (1280, 720)");
        }
        if cam.fps == 0 || cam.fps > 240 {
            c.err(
                format!("{p}.fps"),
                format!("{} frames per second is not usable", cam.fps),
                "use 24, 25, 30 or 60",
            );
        }
    }
}

fn check_timing(c: &mut Checker, scene: &SceneFile) {
    let t = &scene.timing;
    if !(30..=2000).contains(&t.physics_hz) {
        c.err(
            "timing.physics_hz",
            format!(
                "{} physics steps per second is outside 30..2000",
                t.physics_hz
            ),
            "use 120 (or 60 for speed, 240 for accuracy)",
        );
    }
    c.positive(
        "timing.decision_period_s",
        t.decision_period_s,
        "the decision period (s)",
    );
    c.positive(
        "timing.max_episode_s",
        t.max_episode_s,
        "the maximum episode length (s)",
    );
    if positive(t.decision_period_s)
        && t.physics_hz > 0
        && t.decision_period_s < 1.0 / t.physics_hz as f32
    {
        c.err(
            "timing.decision_period_s",
            "the decision period is shorter than one physics step",
            "make it at least one step (1 / physics_hz)",
        );
    }
    if let Some(cam) = scene
        .cameras
        .iter()
        .find(|c| c.fps > 0 && t.physics_hz > 0 && !t.physics_hz.is_multiple_of(c.fps))
    {
        c.err("timing.physics_hz", format!("camera \"{}\" runs at {} fps, which does not divide {} physics steps per second", cam.id, cam.fps, t.physics_hz), "frames are taken every whole number of steps: choose physics_hz as a multiple of every camera's fps");
    }
}

/// Shoulder positions of the human standing at a work position.
pub fn shoulders(w: &WorkPositionSpec, shoulder_height: f32) -> [Vec3; 2] {
    let f = w.facing_deg.to_radians();
    let (sin_f, cos_f) = crate::math::sin_cos_f32(f);
    let left = Vec3::new(-sin_f, cos_f, 0.0) * SHOULDER_OFFSET;
    let centre = Vec3::new(w.at.0, w.at.1, shoulder_height);
    [centre + left, centre - left]
}

/// Whether a point is within the human's reach from some work position.
pub fn human_can_reach(h: &HumanSpec, point: Vec3) -> bool {
    human_can_reach_within(h, point, 0.0)
}

/// Whether the human reaches `point` from one of its work positions with `margin` metres
/// of its reach to spare.
pub fn human_can_reach_within(h: &HumanSpec, point: Vec3, margin: f32) -> bool {
    h.work_positions.iter().any(|w| {
        shoulders(w, h.shoulder_height)
            .iter()
            .any(|s| s.distance(point) <= h.reach - margin)
    })
}

fn check_reachability(c: &mut Checker, scene: &SceneFile, arm: Option<&ArmModel>) {
    let Some(arm) = arm else { return };
    for (i, item) in scene.items.iter().enumerate() {
        let Some(area) = scene.areas.iter().find(|a| a.id == item.area) else {
            continue;
        };
        let Some(table) = scene.tables.iter().find(|t| t.id == area.table) else {
            continue;
        };
        let point = item_start_pose(item, area, table).translation;
        let (robot_reaches, human_reaches) = (
            arm.can_reach_top_down(point),
            human_can_reach(&scene.human, point),
        );
        if area.owner == Owner::Shared && !(robot_reaches && human_reaches) {
            let who = if robot_reaches {
                "the human"
            } else {
                "the arm"
            };
            c.err(
                format!("items[{i}].at"),
                format!("item \"{}\" lies in the shared area but {who} cannot reach it", item.id),
                "everything in a shared area must be within reach of both agents: move it towards the area's middle",
            );
            continue;
        }
        if !robot_reaches && !human_reaches {
            c.err(
                format!("items[{i}].at"),
                format!("no agent can ever reach item \"{}\" at ({:.2}, {:.2}, {:.2}): it is outside the arm's workspace and the human's reach", item.id, point.x, point.y, point.z),
                "move it closer to the robot's base or to one of the human's work positions",
            );
        }
    }
    for kit in &scene.kits {
        let Some(area) = scene.areas.iter().find(|a| a.id == kit.area) else {
            continue;
        };
        let Some(table) = scene.tables.iter().find(|t| t.id == area.table) else {
            continue;
        };
        let point = area_frame(area, table).translation + Vec3::Z * 0.03;
        let reachable = match kit.agent {
            Agent::Robot => arm.can_reach_top_down(point),
            Agent::Human => human_can_reach(&scene.human, point),
        };
        if !reachable {
            c.err(
                format!(
                    "areas[{}]",
                    scene
                        .areas
                        .iter()
                        .position(|a| a.id == kit.area)
                        .unwrap_or(0)
                ),
                format!(
                    "the {:?}'s kit area \"{}\" is out of its reach",
                    kit.agent, area.id
                ),
                "move the kit area closer to its owner",
            );
        }
    }
    for (i, area) in scene
        .areas
        .iter()
        .enumerate()
        .filter(|(_, a)| a.owner == Owner::Shared)
    {
        let Some(table) = scene.tables.iter().find(|t| t.id == area.table) else {
            continue;
        };
        let point = area_frame(area, table).translation + Vec3::Z * 0.03;
        if !arm.can_reach_top_down(point) || !human_can_reach(&scene.human, point) {
            c.err(
                format!("areas[{i}]"),
                format!(
                    "the shared area \"{}\" is not within reach of both agents",
                    area.id
                ),
                "a shared area must be reachable by the arm and from a human work position",
            );
        }
    }
}

/// A voice espeak-ng can take: a plain voice name (it goes on a command line), a rate and a
/// pitch in espeak-ng's ranges.
fn check_voice(c: &mut Checker, path: &str, v: &crate::scene::VoiceSpec) {
    let plain = !v.name.is_empty()
        && v.name.len() <= 64
        && v.name
            .chars()
            .all(|ch| ch.is_ascii_alphanumeric() || matches!(ch, '-' | '+' | '_' | '.'))
        && !v.name.starts_with('-');
    if !plain {
        c.err(
            format!("{path}.name"),
            format!("{:?} is not an espeak-ng voice name", v.name),
            "write a voice and variant such as \"en-us+m3\" (letters, digits, - + _ . only; `espeak-ng --voices` lists them)",
        );
    }
    if !(80..=450).contains(&v.rate_wpm) {
        c.err(
            format!("{path}.rate_wpm"),
            format!("{} words per minute is outside 80..=450", v.rate_wpm),
            "give a speaking rate espeak-ng takes, e.g. 160",
        );
    }
    if v.pitch > 99 {
        c.err(
            format!("{path}.pitch"),
            format!("pitch {} is above 99", v.pitch),
            "give a pitch in 0..=99 (50 is espeak-ng's default)",
        );
    }
}
