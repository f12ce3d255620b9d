//! The default tool meshes: each kind a shape a viewer can name, at a real tool's size.
//!
//! Every tool lies on a table with its long side along +X, its lowest point at z = 0.
//! Its *identifying colour* covers the largest part of its surface (a handle, a sleeve or
//! the whole body); those colours come from Okabe & Ito's palette for colour-vision
//! deficiency and are tested to stay apart under simulated protanopia and deuteranopia
//! (`tests/item_meshes.rs`).

use glam::{Quat, Vec3};

use super::builder::{Material, MeshBuilder, circle};

const STEEL: Material = Material {
    name: "steel",
    srgb: [0.58, 0.60, 0.63],
};
const DARK_STEEL: Material = Material {
    name: "dark steel",
    srgb: [0.36, 0.37, 0.39],
};
const BLACK: Material = Material {
    name: "black",
    srgb: [0.10, 0.10, 0.11],
};
/// Okabe–Ito blue.
const BLUE: Material = Material {
    name: "blue grip",
    srgb: [0.0, 0.447, 0.698],
};
/// Okabe–Ito bluish green.
const GREEN: Material = Material {
    name: "green handle",
    srgb: [0.0, 0.620, 0.451],
};
/// Okabe–Ito vermillion.
const VERMILLION: Material = Material {
    name: "vermillion grips",
    srgb: [0.835, 0.369, 0.0],
};
/// Okabe–Ito yellow.
const YELLOW: Material = Material {
    name: "yellow case",
    srgb: [0.941, 0.894, 0.259],
};
/// Dark wood. (Okabe–Ito's reddish purple came within 6.4 CIEDE2000 of the bolt's zinc
/// under simulated protanopia and deuteranopia.)
const WOOD: Material = Material {
    name: "wooden handle",
    srgb: [0.45, 0.25, 0.10],
};
/// Zinc-plated steel: a little bluer and darker than the tools' steel, so a bolt stands out
/// on the light mats.
const ZINC: Material = Material {
    name: "zinc",
    srgb: [0.50, 0.53, 0.58],
};

/// The default tools: file stem and mesh.
pub fn all() -> Vec<(&'static str, MeshBuilder)> {
    vec![
        ("wrench", wrench()),
        ("screwdriver", screwdriver()),
        ("hex_key", hex_key()),
        ("bolt", bolt()),
        ("pliers", pliers()),
        ("tape_measure", tape_measure()),
        ("hammer", hammer()),
    ]
}

fn v(x: f32, y: f32, z: f32) -> Vec3 {
    Vec3::new(x, y, z)
}

/// A 19 mm combination spanner, 22 cm: ring end, blue grip, open jaw.
fn wrench() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let t = 0.010;
    // Steel necks between the grip and the heads (none inside the grip: hidden surface
    // would count towards the colour a viewer is taken to see).
    for (x, half) in [(-0.072, 0.006), (0.068, 0.006)] {
        m.cuboid(
            STEEL,
            v(x, 0.0, t * 0.5),
            v(half, 0.008, t * 0.4),
            Quat::IDENTITY,
        );
    }
    m.cuboid(
        BLUE,
        v(-0.002, 0.0, 0.006),
        v(0.066, 0.0125, 0.006),
        Quat::IDENTITY,
    );
    // Open end: a block with two prongs around a 19 mm gap.
    m.cuboid(
        STEEL,
        v(0.083, 0.0, t * 0.5),
        v(0.011, 0.021, t * 0.45),
        Quat::IDENTITY,
    );
    for y in [-0.0145, 0.0145] {
        m.cuboid(
            STEEL,
            v(0.103, y, t * 0.5),
            v(0.010, 0.0065, t * 0.45),
            Quat::IDENTITY,
        );
    }
    // Ring end: sixteen segments of a flat ring.
    let (outer, inner) = (0.019, 0.0095);
    m.ring(STEEL, [-0.092, 0.0], inner, outer, 0.0, t * 0.9, 16);
    m
}

/// A 20 cm flat screwdriver: green handle with a black band, steel shaft, flat tip.
fn screwdriver() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let r = 0.015;
    m.prism(GREEN, v(-0.105, 0.0, r), v(-0.022, 0.0, r), r, 10, true);
    m.prism(
        BLACK,
        v(-0.022, 0.0, r),
        v(-0.012, 0.0, r),
        r * 0.92,
        10,
        true,
    );
    m.prism(STEEL, v(-0.012, 0.0, r), v(-0.002, 0.0, r), 0.0075, 8, true);
    m.prism(STEEL, v(-0.002, 0.0, r), v(0.088, 0.0, r), 0.0035, 8, true);
    m.cuboid(
        DARK_STEEL,
        v(0.094, 0.0, r),
        v(0.006, 0.0038, 0.0012),
        Quat::IDENTITY,
    );
    m
}

/// A 10 mm hex key, long series (L-shaped, black oxide), 15 cm by 5 cm.
fn hex_key() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let r = 0.0058;
    let h = r * 0.866;
    let (x0, x1, y0, y1) = (-0.075, 0.070, -0.017, 0.033);
    m.prism(BLACK, v(x0, y0, h), v(x1 + r, y0, h), r, 6, false);
    m.prism(BLACK, v(x1, y0, h), v(x1, y1, h), r, 6, false);
    // Bright ends where the key was cut: they show it is a hex bar.
    let cut = 0.001;
    m.prism(STEEL, v(x0 - cut, y0, h), v(x0, y0, h), r * 0.98, 6, false);
    m.prism(STEEL, v(x1, y1, h), v(x1, y1 + cut, h), r * 0.98, 6, false);
    m
}

/// An M16 x 100 hex bolt, zinc plated: hex head, shaft, thread rings.
fn bolt() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let head = 0.0139;
    let axis = head * 0.866;
    m.prism(
        ZINC,
        v(-0.058, 0.0, axis),
        v(-0.048, 0.0, axis),
        head,
        6,
        false,
    );
    m.prism(
        ZINC,
        v(-0.048, 0.0, axis),
        v(0.057, 0.0, axis),
        0.008,
        10,
        true,
    );
    for k in 0..10 {
        let x = 0.012 + k as f32 * 0.0045;
        m.prism(
            DARK_STEEL,
            v(x, 0.0, axis),
            v(x + 0.0016, 0.0, axis),
            0.0087,
            10,
            true,
        );
    }
    m
}

/// 19 cm combination pliers: steel jaws and pivot, vermillion grips.
fn pliers() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let t = 0.011;
    m.plate(
        STEEL,
        &[
            [0.028, -0.010],
            [0.092, -0.003],
            [0.092, 0.003],
            [0.028, 0.010],
        ],
        0.0,
        t,
    );
    m.plate(
        DARK_STEEL,
        &circle([0.028, 0.0], 0.012, 12, 0.0, std::f32::consts::TAU)[..12],
        0.0,
        t * 1.15,
    );
    for (sign, turn) in [(1.0f32, -0.2f32), (-1.0, 0.2)] {
        m.cuboid(
            STEEL,
            v(0.006, sign * 0.006, t * 0.5),
            v(0.018, 0.004, t * 0.4),
            Quat::from_rotation_z(turn * 0.5),
        );
        m.cuboid(
            VERMILLION,
            v(-0.052, sign * 0.0175, t * 0.5),
            v(0.052, 0.0068, t * 0.5),
            Quat::from_rotation_z(turn),
        );
    }
    m
}

/// A 10 m tape measure lying on its side: yellow case, dark hub, steel blade and hook.
fn tape_measure() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let r = 0.045;
    let mut outline = circle(
        [0.0, 0.0],
        r,
        12,
        std::f32::consts::FRAC_PI_2,
        1.5 * std::f32::consts::PI,
    );
    outline.extend([[r, -r], [r, r]]);
    m.plate(YELLOW, &outline, 0.0, 0.042);
    let hub = circle([0.0, 0.0], 0.024, 12, 0.0, std::f32::consts::TAU);
    m.plate(BLACK, &hub[..12], 0.042, 0.0435);
    m.cuboid(
        STEEL,
        v(r + 0.007, 0.0, 0.004),
        v(0.007, 0.012, 0.0012),
        Quat::IDENTITY,
    );
    m.cuboid(
        DARK_STEEL,
        v(r + 0.0145, 0.0, 0.006),
        v(0.0012, 0.013, 0.0035),
        Quat::IDENTITY,
    );
    m
}

/// A claw hammer, 30 cm: wooden handle, steel head with face and claw.
fn hammer() -> MeshBuilder {
    let mut m = MeshBuilder::default();
    let r = 0.014;
    m.prism(WOOD, v(-0.150, 0.0, r), v(0.108, 0.0, r), 0.013, 10, true);
    m.cuboid(
        STEEL,
        v(0.122, 0.008, r),
        v(0.015, 0.040, r),
        Quat::IDENTITY,
    );
    m.prism(
        STEEL,
        v(0.122, -0.032, r),
        v(0.122, -0.058, r),
        0.0145,
        10,
        true,
    );
    for dx in [-0.008, 0.008] {
        m.cuboid(
            DARK_STEEL,
            v(0.122 + dx, 0.062, r * 0.8),
            v(0.005, 0.016, r * 0.75),
            Quat::IDENTITY,
        );
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The module's promise: each tool's identifying colour covers most of its surface.
    #[test]
    fn each_tools_identifying_colour_covers_the_largest_part_of_it() {
        let identity = [
            ("wrench", BLUE),
            ("screwdriver", GREEN),
            ("hex_key", BLACK),
            ("bolt", ZINC),
            ("pliers", VERMILLION),
            ("tape_measure", YELLOW),
            ("hammer", WOOD),
        ];
        for ((name, mesh), (want_name, want)) in all().into_iter().zip(identity) {
            assert_eq!(name, want_name);
            let areas = mesh.areas();
            let (best, _) = areas
                .iter()
                .enumerate()
                .fold((0, 0.0f32), |b, (i, a)| if *a > b.1 { (i, *a) } else { b });
            let table: Vec<_> = mesh.materials.iter().map(|m| m.name).zip(&areas).collect();
            assert_eq!(mesh.materials[best], want, "{name}: {table:?}");
        }
    }
}
