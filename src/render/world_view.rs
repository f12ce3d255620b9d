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

/// Which labels a frame shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Labels {
    pub areas: bool,
    pub items: bool,
}

impl Labels {
    pub const NONE: Labels = Labels {
        areas: false,
        items: false,
    };
    /// What the scene file asks the videos to show.
    pub fn of_scene(labels: &crate::scene::LabelsSpec) -> Labels {
        Labels {
            areas: labels.areas,
            items: labels.items,
        }
    }
}

/// The world as `camera` sees it now, with the `labels` asked for.
pub fn frame_scene(world: &World, camera: &CameraSpec, labels: Labels) -> FrameScene {
    let scene = &world.scene.file;
    let mut items = Vec::with_capacity(world.visuals.len() + world.zones.len());
    for visual in &world.visuals {
        let Some(collider) = world.physics.colliders.get(visual.collider) else {
            continue;
        };
        let drawn = match visual.mesh {
            Some(index) => Some((Primitive::Mesh { index }, Vec3::ZERO, Quat::IDENTITY)),
            None => primitive(collider.shape()),
        };
        let Some((primitive, offset, turn)) = drawn else {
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
        if labels.areas && !area.label.is_empty() {
            let front = zone
                .frame
                .transform_point(Vec3::new(0.0, -zone.half_size.y - 0.03, 0.0));
            texts.push(TextItem {
                text: area.label.clone(),
                anchor: TextAnchor::Label { world: front },
            });
        }
    }
    if labels.items {
        for (i, item) in scene.items.iter().enumerate() {
            let name = world.scene.kind(&item.kind).map(|k| k.name.clone());
            let (Some(name), Some(body)) = (name, world.items.get(i)) else {
                continue;
            };
            if let Some(b) = world.physics.bodies.get(body.body) {
                texts.push(TextItem {
                    text: name,
                    anchor: TextAnchor::Label {
                        world: b.translation() + Vec3::Z * 0.05,
                    },
                });
            }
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
        meshes: world.scene.meshes.clone(),
        inset: None,
    }
}

/// How large each item appears to `camera` now: the longest distance in pixels between two
/// points of its drawn surface (a mesh's vertices, else its collision box's corners), in
/// scene item order. An item behind the camera measures 0.
pub fn item_pixel_sizes(world: &World, camera: &CameraSpec) -> Vec<f32> {
    let (w, h) = camera.resolution;
    let view = CameraView {
        eye: Vec3::from(camera.position),
        target: Vec3::from(camera.look_at),
        fov_y_deg: camera.fov_deg,
    };
    let vp = super::camera::view_proj(&view, w as f32 / h.max(1) as f32);
    let mut sizes = Vec::with_capacity(world.items.len());
    for (i, item) in world.items.iter().enumerate() {
        let Some(collider) = world.physics.colliders.get(item.collider) else {
            sizes.push(0.0);
            continue;
        };
        let pose = collider.position();
        let points: Vec<Vec3> = match world.scene.item_mesh(i) {
            Some(m) => hull_sample(&world.scene.meshes.meshes[m].positions),
            None => {
                let aabb = collider.shape().compute_local_aabb();
                let (lo, hi) = (aabb.mins, aabb.maxs);
                (0..8)
                    .map(|k| {
                        Vec3::new(
                            if k & 1 == 0 { lo.x } else { hi.x },
                            if k & 2 == 0 { lo.y } else { hi.y },
                            if k & 4 == 0 { lo.z } else { hi.z },
                        )
                    })
                    .collect()
            }
        };
        let px: Option<Vec<(f32, f32)>> = points
            .iter()
            .map(|p| super::camera::project(&vp, pose.transform_point(*p), w, h))
            .collect();
        let size = px.map_or(0.0, |px| {
            let mut best = 0.0f32;
            for a in 0..px.len() {
                for b in a + 1..px.len() {
                    best = best.max((px[a].0 - px[b].0).hypot(px[a].1 - px[b].1));
                }
            }
            best
        });
        sizes.push(size);
    }
    sizes
}

/// The extreme points of a mesh along 13 directions (axes, face and edge diagonals): enough
/// to measure its projected length within a few percent, far cheaper than every vertex.
fn hull_sample(positions: &[[f32; 3]]) -> Vec<Vec3> {
    let mut dirs = vec![Vec3::X, Vec3::Y, Vec3::Z];
    for (a, b) in [(Vec3::X, Vec3::Y), (Vec3::Y, Vec3::Z), (Vec3::X, Vec3::Z)] {
        dirs.push(a + b);
        dirs.push(a - b);
    }
    for s in [
        Vec3::new(1., 1., 1.),
        Vec3::new(1., -1., 1.),
        Vec3::new(-1., 1., 1.),
        Vec3::new(1., 1., -1.),
    ] {
        dirs.push(s);
    }
    let mut out = Vec::with_capacity(dirs.len() * 2);
    for d in dirs {
        let key = |p: &&[f32; 3]| Vec3::from(**p).dot(d);
        if let Some(p) = positions.iter().min_by(|a, b| key(a).total_cmp(&key(b))) {
            out.push(Vec3::from(*p));
        }
        if let Some(p) = positions.iter().max_by(|a, b| key(a).total_cmp(&key(b))) {
            out.push(Vec3::from(*p));
        }
    }
    out
}
