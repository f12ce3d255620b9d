//! A representative study scene (for benchmarks, demos and tests): a floor, five area mats,
//! two tables, fifteen items, a seven-link robot arm and a seven-part human with a nose.

use super::frame::{CameraView, DrawItem, FrameScene, Lighting, Primitive, TextAnchor, TextItem};
use glam::{Quat, Vec3};

fn item(primitive: Primitive, position: Vec3, rotation: Quat, colour: [f32; 4]) -> DrawItem {
    DrawItem {
        primitive,
        position,
        rotation,
        colour,
        casts_shadow: true,
    }
}

fn cuboid(h: Vec3, p: Vec3, c: [f32; 4]) -> DrawItem {
    item(Primitive::Cuboid { half_extents: h }, p, Quat::IDENTITY, c)
}

/// Rotation taking local +Y (cylinder/capsule axis) onto `axis`.
pub fn y_to(axis: Vec3) -> Quat {
    Quat::from_rotation_arc(Vec3::Y, axis.normalize_or(Vec3::Z))
}

/// A table: top at height `top_z` centred at `centre` (x, y), with four legs.
pub fn table(items: &mut Vec<DrawItem>, centre: Vec3, half: Vec3, top_z: f32) {
    let wood = [0.42, 0.26, 0.13, 1.0];
    items.push(cuboid(
        half,
        Vec3::new(centre.x, centre.y, top_z - half.z),
        wood,
    ));
    let leg_h = (top_z - 2.0 * half.z) * 0.5;
    for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
        items.push(item(
            Primitive::Cylinder {
                radius: 0.03,
                half_height: leg_h,
            },
            Vec3::new(
                centre.x + sx * (half.x - 0.06),
                centre.y + sy * (half.y - 0.06),
                leg_h,
            ),
            y_to(Vec3::Z),
            [0.25, 0.16, 0.09, 1.0],
        ));
    }
}

/// A standing human at `feet` facing `yaw` (radians from +X), head turned by `head_yaw`.
pub fn human(items: &mut Vec<DrawItem>, feet: Vec3, yaw: f32, head_yaw: f32) {
    let facing = Quat::from_rotation_z(yaw);
    let at = |v: Vec3| feet + facing * v;
    let shirt = [0.12, 0.32, 0.65, 1.0];
    let skin = [0.80, 0.58, 0.45, 1.0];
    let trousers = [0.18, 0.18, 0.22, 1.0];
    let up = y_to(Vec3::Z);
    for side in [-1.0f32, 1.0] {
        items.push(item(
            Primitive::Capsule {
                radius: 0.07,
                half_height: 0.33,
            },
            at(Vec3::new(0.0, side * 0.1, 0.42)),
            facing * up,
            trousers,
        ));
        items.push(item(
            Primitive::Capsule {
                radius: 0.045,
                half_height: 0.26,
            },
            at(Vec3::new(0.03, side * 0.25, 1.12)),
            facing * Quat::from_rotation_x(side * 0.12) * up,
            shirt,
        ));
    }
    items.push(item(
        Primitive::Capsule {
            radius: 0.17,
            half_height: 0.2,
        },
        at(Vec3::new(0.0, 0.0, 1.18)),
        facing * up,
        shirt,
    ));
    let head = at(Vec3::new(0.0, 0.0, 1.66));
    items.push(item(
        Primitive::Ball { radius: 0.12 },
        head,
        Quat::IDENTITY,
        skin,
    ));
    let look = facing * Quat::from_rotation_z(head_yaw);
    items.push(item(
        Primitive::Cuboid {
            half_extents: Vec3::new(0.05, 0.022, 0.03),
        },
        head + look * Vec3::new(0.12, 0.0, -0.01),
        look,
        [0.72, 0.45, 0.35, 1.0],
    ));
}

/// A 7-link arm on `base`: pedestal, 5 links (angles from `t`), gripper.
pub fn arm(items: &mut Vec<DrawItem>, base: Vec3, t: f32) -> Vec3 {
    let grey = [0.75, 0.76, 0.78, 1.0];
    let orange = [0.95, 0.45, 0.08, 1.0];
    items.push(item(
        Primitive::Cylinder {
            radius: 0.09,
            half_height: 0.05,
        },
        base + Vec3::Z * 0.05,
        y_to(Vec3::Z),
        [0.2, 0.2, 0.22, 1.0],
    ));
    let yaw = Quat::from_rotation_z(-0.4 + 0.6 * (t * 0.7).sin());
    let mut p = base + Vec3::Z * 0.1;
    let mut elevation = 1.45f32;
    let lengths = [0.3, 0.28, 0.2, 0.12, 0.08];
    let bends = [0.0, 0.9 + 0.3 * (t * 1.1).sin(), 0.6, 0.3, 0.2];
    for (i, (len, bend)) in lengths.iter().zip(bends).enumerate() {
        elevation -= bend;
        let dir = yaw * Vec3::new(elevation.cos(), 0.0, elevation.sin());
        items.push(item(
            Primitive::Cuboid {
                half_extents: Vec3::new(0.04, 0.045, len * 0.5),
            },
            p + dir * (len * 0.5),
            Quat::from_rotation_arc(Vec3::Z, dir),
            if i % 2 == 0 { orange } else { grey },
        ));
        p += dir * *len;
    }
    items.push(cuboid(
        Vec3::new(0.05, 0.07, 0.02),
        p,
        [0.15, 0.15, 0.16, 1.0],
    ));
    p
}

/// The demo scene at time `t` seconds (the arm moves, the human turns her head).
pub fn demo_scene(t: f32) -> FrameScene {
    let mut items = Vec::new();
    let mut floor = cuboid(
        Vec3::new(5.0, 4.0, 0.02),
        Vec3::new(0.0, 0.0, -0.02),
        [0.45, 0.45, 0.43, 1.0],
    );
    floor.casts_shadow = false;
    items.push(floor);
    let mats = [
        (Vec3::new(-1.8, -1.2, 0.002), [0.9, 0.2, 0.2, 0.55]),
        (Vec3::new(-1.8, 1.2, 0.002), [0.2, 0.7, 0.25, 0.55]),
        (Vec3::new(1.9, -1.5, 0.002), [0.2, 0.4, 0.9, 0.55]),
        (Vec3::new(1.9, 1.5, 0.002), [0.9, 0.8, 0.2, 0.55]),
        (Vec3::new(0.0, -2.2, 0.002), [0.6, 0.3, 0.8, 0.55]),
    ];
    for (p, c) in mats {
        let mut m = cuboid(Vec3::new(0.5, 0.4, 0.002), p, c);
        m.casts_shadow = false;
        items.push(m);
    }
    let t1 = Vec3::new(-0.7, 0.0, 0.0);
    let t2 = Vec3::new(0.9, 0.3, 0.0);
    table(&mut items, t1, Vec3::new(0.6, 0.4, 0.025), 0.75);
    table(&mut items, t2, Vec3::new(0.45, 0.45, 0.025), 0.72);
    let top1 = 0.75;
    let top2 = 0.72;
    let palette = [
        [0.85, 0.1, 0.1, 1.0],
        [0.1, 0.6, 0.2, 1.0],
        [0.15, 0.3, 0.85, 1.0],
        [0.9, 0.75, 0.1, 1.0],
        [0.6, 0.2, 0.7, 1.0],
    ];
    for i in 0..15 {
        let c = palette[i % 5];
        let (base, top) = if i < 9 { (t1, top1) } else { (t2, top2) };
        let k = if i < 9 { i } else { i - 9 };
        let off = Vec3::new(
            -0.4 + 0.2 * (k % 5) as f32,
            -0.2 + 0.25 * (k / 5) as f32,
            0.0,
        );
        let p = base + off;
        let it = match i % 4 {
            0 => cuboid(Vec3::splat(0.04), Vec3::new(p.x, p.y, top + 0.04), c),
            1 => item(
                Primitive::Cylinder {
                    radius: 0.035,
                    half_height: 0.05,
                },
                Vec3::new(p.x, p.y, top + 0.05),
                y_to(Vec3::Z),
                c,
            ),
            2 => item(
                Primitive::Ball { radius: 0.04 },
                Vec3::new(p.x, p.y, top + 0.04),
                Quat::IDENTITY,
                c,
            ),
            _ => item(
                Primitive::Capsule {
                    radius: 0.025,
                    half_height: 0.05,
                },
                Vec3::new(p.x, p.y, top + 0.025),
                y_to(Vec3::X),
                c,
            ),
        };
        items.push(it);
    }
    let arm_base = Vec3::new(-0.7, 0.32, top1);
    arm(&mut items, arm_base, t);
    let feet = Vec3::new(1.0, 1.3, 0.0);
    human(&mut items, feet, -1.9, 0.6 * (t * 0.8).sin());
    FrameScene {
        camera: CameraView {
            eye: Vec3::new(3.4, -3.6, 2.5),
            target: Vec3::new(0.0, -0.1, 0.7),
            fov_y_deg: 42.0,
        },
        lighting: Lighting {
            key_direction: Vec3::new(-0.45, 0.35, -1.0),
            key_colour: Vec3::new(1.05, 1.0, 0.93),
            ambient: Vec3::new(0.24, 0.26, 0.30),
            shadow_centre: Vec3::new(0.0, 0.0, 0.5),
            shadow_radius: 3.5,
        },
        clear_colour: Vec3::new(0.55, 0.68, 0.85),
        items,
        texts: vec![
            TextItem {
                text: "Robot: I will hand you the red cup.".into(),
                anchor: TextAnchor::Subtitle,
            },
            TextItem {
                text: "Thank you!".into(),
                anchor: TextAnchor::Bubble {
                    speaker: feet + Vec3::Z * 1.62,
                    radius: 0.14,
                },
            },
            TextItem {
                text: "hand-over area".into(),
                anchor: TextAnchor::Label {
                    world: Vec3::new(-1.8, -1.2, 0.05),
                },
            },
            TextItem {
                text: format!("t = {t:5.2} s\ncondition: demo"),
                anchor: TextAnchor::Overlay,
            },
        ],
        meshes: Default::default(),
        inset: None,
    }
}
