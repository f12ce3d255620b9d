//! Where things are, derived from the scene file: table, area and item poses and item shapes.
//!
//! Both the validator and the world use these functions, so the world is built exactly where
//! the validator checked it.

use glam::{Quat, Vec2, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d::parry::shape::SharedShape;

use super::format::{AreaSpec, Colour, ItemSpec, ShapeSpec, TableSpec};

/// Thickness of a table's top slab, metres.
pub const TABLE_TOP_THICKNESS: f32 = 0.04;

/// Pose of the table's frame: on the floor at its centre, turned by its yaw.
pub fn table_frame(table: &TableSpec) -> Pose3 {
    Pose3::from_parts(
        Vec3::new(table.centre.0, table.centre.1, 0.0),
        Quat::from_rotation_z(table.yaw_deg.to_radians()),
    )
}

/// Height of the table's top surface.
pub fn table_top(table: &TableSpec) -> f32 {
    table.size.2
}

/// Pose of an area's centre on its table's top surface (z up, x along the table's x).
pub fn area_frame(area: &AreaSpec, table: &TableSpec) -> Pose3 {
    table_frame(table)
        * Pose3::from_translation(Vec3::new(area.centre.0, area.centre.1, table_top(table)))
}

/// Half the height of an item as it lies (its centre's height above the surface).
pub fn item_half_height(shape: &ShapeSpec) -> f32 {
    match *shape {
        ShapeSpec::Box { size } => size.2 * 0.5,
        ShapeSpec::Cylinder { height, .. } => height * 0.5,
        ShapeSpec::Sphere { radius } => radius,
        ShapeSpec::Capsule { radius, .. } => radius,
    }
}

/// Half extents of the item's footprint in its own frame (x, y).
pub fn item_half_footprint(shape: &ShapeSpec) -> Vec2 {
    match *shape {
        ShapeSpec::Box { size } => Vec2::new(size.0, size.1) * 0.5,
        ShapeSpec::Cylinder { radius, .. } | ShapeSpec::Sphere { radius } => Vec2::splat(radius),
        ShapeSpec::Capsule { radius, length } => Vec2::new(length * 0.5, radius),
    }
}

/// Width the gripper must close to across the item (its narrowest horizontal extent).
pub fn item_grasp_width(shape: &ShapeSpec) -> f32 {
    let half = item_half_footprint(shape);
    2.0 * half.x.min(half.y)
}

/// Yaw offset (radians, in the item frame) of the axis the fingers close along: across the
/// narrow side, so the finger pads press on the long faces.
pub fn item_grasp_yaw(shape: &ShapeSpec) -> f32 {
    let half = item_half_footprint(shape);
    if half.x < half.y {
        std::f32::consts::FRAC_PI_2
    } else {
        0.0
    }
}

/// The item's collision shape and its pose relative to the item's frame (parry's cylinders
/// and capsules run along Y, the scene's along Z and X).
pub fn item_shape(shape: &ShapeSpec) -> (SharedShape, Pose3) {
    match *shape {
        ShapeSpec::Box { size } => (
            SharedShape::cuboid(size.0 * 0.5, size.1 * 0.5, size.2 * 0.5),
            Pose3::IDENTITY,
        ),
        ShapeSpec::Cylinder { radius, height } => (
            SharedShape::cylinder(height * 0.5, radius),
            Pose3::from_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ),
        ShapeSpec::Sphere { radius } => (SharedShape::ball(radius), Pose3::IDENTITY),
        ShapeSpec::Capsule { radius, length } => (
            SharedShape::capsule_y((length * 0.5 - radius).max(0.0), radius),
            Pose3::from_rotation(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
        ),
    }
}

/// The item's starting pose: resting on its area's table at its offset in the area.
pub fn item_start_pose(item: &ItemSpec, area: &AreaSpec, table: &TableSpec) -> Pose3 {
    area_frame(area, table)
        * Pose3::from_parts(
            Vec3::new(item.at.0, item.at.1, item_half_height(&item.shape())),
            Quat::from_rotation_z(item.yaw_deg.to_radians()),
        )
}

/// sRGB colour in [0, 1] to linear RGBA.
pub fn linear_rgba(c: Colour) -> [f32; 4] {
    fn lin(v: f32) -> f32 {
        let v = v.clamp(0.0, 1.0);
        if v <= 0.04045 {
            v / 12.92
        } else {
            crate::math::pow_f32((v + 0.055) / 1.055, 2.4)
        }
    }
    [lin(c.0), lin(c.1), lin(c.2), 1.0]
}

/// One linear component in [0, 1] to sRGB.
pub fn srgb(v: f32) -> f32 {
    let v = v.clamp(0.0, 1.0);
    if v <= 0.0031308 {
        v * 12.92
    } else {
        1.055 * crate::math::pow_f32(v, 1.0 / 2.4) - 0.055
    }
}

/// Linear RGB of an sRGB colour.
pub fn linear_rgb(c: Colour) -> Vec3 {
    let [r, g, b, _] = linear_rgba(c);
    Vec3::new(r, g, b)
}
