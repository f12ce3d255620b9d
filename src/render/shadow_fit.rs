//! Fits the key light's shadow map to the shadow casters of the frame.
//!
//! In an orthographic light view a shadow falls at the same light-space (x, y) as its
//! caster, so the map only has to cover the casters' footprint, not the whole shadow sphere
//! of [`Lighting`]: the demo scene's casters fill about a quarter of its sphere's square, so a
//! fitted 1024 map is as sharp as an unfitted 2048 one and four times cheaper to draw.
//!
//! Hazards: the rectangle is rounded outwards to a coarse grid so that moving casters (the
//! arm) rarely change it: each change shifts the texel grid and makes shadow edges shimmer
//! for a frame. Casters outside the shadow sphere are cut off as before.

use super::camera::{light_proj, light_view};
use super::frame::Lighting;
use super::instances::{Instance, InstanceLists};
use glam::{Mat4, Quat, Vec2, Vec3};

/// The light matrix of a frame and the world size of one shadow texel (for the normal offset).
#[derive(Clone, Copy, Debug)]
pub struct LightFit {
    pub view_proj: Mat4,
    pub texel: f32,
}

/// Grid steps per shadow radius that the fitted rectangle snaps outwards to.
const GRID: f32 = 16.0;

/// Light-space (x, y) half extents of an instance's unit mesh (all fit the unit cube).
fn half_extent(view: &Mat4, inst: &Instance) -> Vec2 {
    let q = Quat::from_array(inst.rotation);
    let s = Vec3::from_slice(&inst.scale[..3]).abs();
    let mut e = Vec2::ZERO;
    for (axis, len) in [(Vec3::X, s.x), (Vec3::Y, s.y), (Vec3::Z, s.z)] {
        let a = view.transform_vector3(q * axis) * len;
        e += Vec2::new(a.x.abs(), a.y.abs());
    }
    e
}

/// The light matrix for the casters of `lists` (the opaque casters and translucent casters).
pub fn fit(lighting: &Lighting, lists: &InstanceLists, map_size: u32) -> LightFit {
    let r = lighting.shadow_radius.max(0.1);
    let view = light_view(lighting);
    let mut min = Vec2::splat(f32::INFINITY);
    let mut max = Vec2::splat(f32::NEG_INFINITY);
    let casters = lists.opaque[..lists.opaque_casters]
        .iter()
        .chain(&lists.translucent_casters);
    for b in casters {
        for inst in &lists.instances[b.first as usize..(b.first + b.count) as usize] {
            let c = view.transform_point3(Vec3::from_slice(&inst.position[..3]));
            let e = half_extent(&view, inst);
            min = min.min(c.truncate() - e);
            max = max.max(c.truncate() + e);
        }
    }
    let step = r / GRID;
    let (min, max) = if min.x <= max.x {
        (
            ((min / step).floor() * step).max(Vec2::splat(-r)),
            ((max / step).ceil() * step).min(Vec2::splat(r)),
        )
    } else {
        (Vec2::splat(-r), Vec2::splat(r))
    };
    // Degenerate (all casters outside the sphere): any valid rectangle, nothing casts.
    let max = max.max(min + Vec2::splat(step));
    let size = max - min;
    LightFit {
        view_proj: light_proj(lighting, min, max) * view,
        texel: size.x.max(size.y) / map_size as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::frame::{DrawItem, Primitive};

    fn lighting() -> Lighting {
        Lighting {
            key_direction: Vec3::new(-0.45, 0.35, -1.0),
            key_colour: Vec3::ONE,
            ambient: Vec3::splat(0.2),
            shadow_centre: Vec3::ZERO,
            shadow_radius: 3.0,
        }
    }

    #[test]
    fn map_covers_every_caster_corner() {
        let items = vec![
            DrawItem {
                primitive: Primitive::Cuboid {
                    half_extents: Vec3::new(0.3, 0.2, 0.1),
                },
                position: Vec3::new(0.5, -0.4, 0.7),
                rotation: Quat::from_rotation_z(0.7),
                colour: [1.0; 4],
                casts_shadow: true,
            },
            DrawItem {
                primitive: Primitive::Ball { radius: 0.1 },
                position: Vec3::new(-0.8, 0.9, 0.3),
                rotation: Quat::IDENTITY,
                colour: [1.0; 4],
                casts_shadow: true,
            },
        ];
        let mut lists = InstanceLists::default();
        lists.rebuild(&items, Vec3::new(3.0, -3.0, 2.0));
        let f = fit(&lighting(), &lists, 1024);
        for (sx, sy, sz) in [(1., 1., 1.), (-1., 1., -1.), (1., -1., -1.), (-1., -1., 1.)] {
            let corner =
                items[0].position + items[0].rotation * Vec3::new(0.3 * sx, 0.2 * sy, 0.1 * sz);
            let p = f.view_proj.project_point3(corner);
            assert!(
                p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && (0.0..=1.0).contains(&p.z),
                "{p}"
            );
        }
        // Fitted: clearly smaller than the unfitted 6 m square.
        assert!(f.texel < 0.5 * 6.0 / 1024.0, "texel {}", f.texel);
    }

    #[test]
    fn no_casters_gives_a_valid_matrix() {
        let f = fit(&lighting(), &InstanceLists::default(), 1024);
        assert!(f.view_proj.is_finite() && f.texel > 0.0);
    }
}
