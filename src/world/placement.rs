//! Finding a free spot for an item in an area, from the items' current physical positions.

use glam::{Vec2, Vec3};
use rapier3d::glamx::Pose3;

/// A footprint already on the area: centre in the area's frame and a bounding radius.
#[derive(Clone, Copy, Debug)]
pub struct Occupied {
    pub centre: Vec2,
    pub radius: f32,
}

/// The first free spot on a grid over the area (scanned in a fixed order, nearest to
/// `prefer` first), where a disc of `radius` fits inside the area and clear of `occupied`.
/// Returns the spot in the area's frame.
pub fn free_spot(
    half_size: Vec2,
    radius: f32,
    occupied: &[Occupied],
    prefer: Vec2,
) -> Option<Vec2> {
    free_spots(half_size, radius, occupied, prefer).next()
}

/// Every free spot of [`free_spot`]'s grid, nearest to `prefer` first (for callers that
/// must also check each spot, e.g. against a reach).
pub fn free_spots(
    half_size: Vec2,
    radius: f32,
    occupied: &[Occupied],
    prefer: Vec2,
) -> impl Iterator<Item = Vec2> + '_ {
    let margin = 0.006;
    let step = 0.02;
    let mut candidates = Vec::new();
    let nx = ((half_size.x - radius) / step).floor() as i32;
    let ny = ((half_size.y - radius) / step).floor() as i32;
    for ix in -nx..=nx {
        for iy in -ny..=ny {
            candidates.push(Vec2::new(ix as f32 * step, iy as f32 * step));
        }
    }
    // Deterministic: sort by distance to the preferred point, ties by coordinates.
    candidates.sort_by(|a, b| {
        a.distance_squared(prefer)
            .total_cmp(&b.distance_squared(prefer))
            .then(a.x.total_cmp(&b.x))
            .then(a.y.total_cmp(&b.y))
    });
    candidates.into_iter().filter(move |c| {
        occupied
            .iter()
            .all(|o| o.centre.distance(*c) >= o.radius + radius + margin)
    })
}

/// An area's frame and size, for placement.
#[derive(Clone, Copy, Debug)]
pub struct AreaZone {
    pub frame: Pose3,
    pub half_size: Vec2,
}

impl AreaZone {
    /// Whether a world point lies over the area, within `height` above its surface.
    pub fn contains(&self, point: Vec3, height: f32) -> bool {
        let local = self.frame.inverse_transform_point(point);
        local.x.abs() <= self.half_size.x
            && local.y.abs() <= self.half_size.y
            && local.z >= -0.01
            && local.z <= height
    }
}

impl super::world::World {
    /// Footprints of the items lying in an area (not held), except `except`, in the area's
    /// frame: what a free spot must keep clear of, from where the items physically are.
    pub(super) fn occupied_footprints(&self, area: usize, except: usize) -> Vec<Occupied> {
        let Some(zone) = self.zones.get(area) else {
            return Vec::new();
        };
        (0..self.items.len())
            .filter(|&i| i != except && self.items[i].held.is_none())
            .filter_map(|i| {
                let p = self.item_pose(i).translation;
                zone.contains(p, 0.2).then(|| {
                    let local = zone.frame.inverse_transform_point(p);
                    Occupied {
                        centre: Vec2::new(local.x, local.y),
                        radius: crate::scene::geometry::item_half_footprint(
                            &self.scene.file.items[i].shape,
                        )
                        .length(),
                    }
                })
            })
            .collect()
    }
}
