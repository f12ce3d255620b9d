//! What a camera sees of the world at this instant, as a [`FrameScene`]: one draw item per
//! collider at its current physics pose, plus the area mats and their labels.
//!
//! This is the only place that knows both the world and the renderer's input, so the video,
//! the preview and the replay re-render all draw exactly the same thing.

use glam::{Quat, Vec3};
use rapier3d::parry::shape::{Shape, TypedShape};

use crate::scene::geometry::{linear_rgb, linear_rgba};
use crate::scene::{CameraSpec, Owner, Role};
use crate::world::World;

use super::frame::{CameraView, DrawItem, FrameScene, Lighting, Primitive, TextAnchor, TextItem};

/// Mat colour of an area (sRGB): a tint of its owner, kit areas a little darker.
pub fn area_colour(owner: Owner, role: Role) -> (f32, f32, f32) {
    let base = match owner {
        Owner::Robot => (0.55, 0.72, 0.92),
        Owner::Human => (0.96, 0.74, 0.50),
        Owner::Shared => (0.62, 0.86, 0.58),
    };
    match role {
        Role::Resource => base,
        Role::Kit => (base.0 * 0.8, base.1 * 0.8, base.2 * 0.8),
    }
}

/// The primitive drawing a parry shape, and the local pose that puts it in place (for
/// capsules given by an arbitrary segment). `None` for shapes the renderer cannot draw.
fn primitive(shape: &dyn Shape) -> Option<(Primitive, Vec3, Quat)> {
    match shape.as_typed_shape() {
        TypedShape::Cuboid(c) => Some((
            Primitive::Cuboid {
                half_extents: c.half_extents,
            },
            Vec3::ZERO,
            Quat::IDENTITY,
        )),
        TypedShape::Ball(b) => Some((
            Primitive::Ball { radius: b.radius },
            Vec3::ZERO,
            Quat::IDENTITY,
        )),
        TypedShape::Cylinder(c) => Some((
            Primitive::Cylinder {
                radius: c.radius,
                half_height: c.half_height,
            },
            Vec3::ZERO,
            Quat::IDENTITY,
        )),
        TypedShape::Capsule(c) => {
            let (a, b) = (c.segment.a, c.segment.b);
            let axis = (b - a).normalize_or(Vec3::Y);
            Some((
                Primitive::Capsule {
                    radius: c.radius,
                    half_height: a.distance(b) * 0.5,
                },
                (a + b) * 0.5,
                Quat::from_rotation_arc(Vec3::Y, axis),
            ))
        }
        _ => None,
    }
}

/// The world as `camera` sees it now, with area labels when `labels` is set.
pub fn frame_scene(world: &World, camera: &CameraSpec, labels: bool) -> FrameScene {
    let scene = &world.scene.file;
    let mut items = Vec::with_capacity(world.visuals.len() + world.zones.len());
    for visual in &world.visuals {
        let Some(collider) = world.physics.colliders.get(visual.collider) else {
            continue;
        };
        let Some((primitive, offset, turn)) = primitive(collider.shape()) else {
            continue;
        };
        let pose = collider.position();
        items.push(DrawItem {
            primitive,
            position: pose.transform_point(offset),
            rotation: pose.rotation * turn,
            colour: visual.colour,
            casts_shadow: visual.casts_shadow,
        });
    }
    let mut texts = Vec::new();
    for (area, zone) in scene.areas.iter().zip(&world.zones) {
        items.push(DrawItem {
            primitive: Primitive::Cuboid {
                half_extents: Vec3::new(zone.half_size.x, zone.half_size.y, 0.0015),
            },
            position: zone.frame.translation + Vec3::Z * 0.0015,
            rotation: zone.frame.rotation,
            colour: linear_rgba(area_colour(area.owner, area.role)),
            casts_shadow: false,
        });
        if labels && !area.label.is_empty() {
            let front = zone
                .frame
                .transform_point(Vec3::new(0.0, -zone.half_size.y - 0.03, 0.0));
            texts.push(TextItem {
                text: area.label.clone(),
                anchor: TextAnchor::Label { world: front },
            });
        }
    }
    let lights = &scene.lights;
    FrameScene {
        camera: CameraView {
            eye: Vec3::from(camera.position),
            target: Vec3::from(camera.look_at),
            fov_y_deg: camera.fov_deg,
        },
        lighting: Lighting {
            key_direction: Vec3::from(lights.key_direction),
            key_colour: linear_rgb(lights.key_colour) * lights.key_intensity,
            ambient: linear_rgb(lights.ambient),
            shadow_centre: Vec3::new(0.0, 0.1, 0.8),
            shadow_radius: 2.2,
        },
        clear_colour: linear_rgb(lights.background),
        items,
        texts,
    }
}
