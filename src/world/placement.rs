//! Finding a free spot for an item in an area, from the items' current physical positions.

use glam::{Vec2, Vec3};
use rapier3d::glamx::Pose3;

/// An item's footprint on an area: a rectangle with its centre and yaw in the area's frame.
///
/// Regression (issue 16): footprints were bounding discs, so a 22 cm wrench claimed a disc
/// of 23 cm across and no longer fitted a kit beside two bolts that a rectangle leaves room
/// for; the robot gave up on its own wrench.
#[derive(Clone, Copy, Debug)]
pub struct Occupied {
    pub centre: Vec2,
    pub half: Vec2,
    pub yaw: f32,
}

/// Whether two footprints come closer than `margin` (separating axes of two rectangles).
fn overlaps(a: &Occupied, b: &Occupied, margin: f32) -> bool {
    let axes = |yaw: f32| {
        let (s, c) = crate::math::sin_cos_f32(yaw);
        [Vec2::new(c, s), Vec2::new(-s, c)]
    };
    let (aa, ba) = (axes(a.yaw), axes(b.yaw));
    let d = b.centre - a.centre;
    let extent = |axis: Vec2, r: &[Vec2; 2], half: Vec2| {
        half.x * r[0].dot(axis).abs() + half.y * r[1].dot(axis).abs()
    };
    aa.iter().chain(ba.iter()).all(|&axis| {
        d.dot(axis).abs() < extent(axis, &aa, a.half) + extent(axis, &ba, b.half) + margin
    })
}

/// The first free spot on a grid over the area (scanned in a fixed order, nearest to
/// `prefer` first), where `item` (its half size and yaw; its centre is ignored) fits inside
/// the area and clear of `occupied`. Returns the spot in the area's frame.
pub fn free_spot(
    half_size: Vec2,
    item: Occupied,
    occupied: &[Occupied],
    prefer: Vec2,
) -> Option<Vec2> {
    free_spots(half_size, item, occupied, prefer).next()
}

/// Every free spot of [`free_spot`]'s grid, nearest to `prefer` first (for callers that
/// must also check each spot, e.g. against a reach).
pub fn free_spots(
    half_size: Vec2,
    item: Occupied,
    occupied: &[Occupied],
    prefer: Vec2,
) -> impl Iterator<Item = Vec2> + '_ {
    let margin = 0.006;
    let step = 0.02;
    let (s, c) = crate::math::sin_cos_f32(item.yaw);
    // The rotated rectangle's half extents along the area's axes.
    let reach = Vec2::new(
        item.half.x * c.abs() + item.half.y * s.abs(),
        item.half.x * s.abs() + item.half.y * c.abs(),
    );
    let mut candidates = Vec::new();
    let nx = ((half_size.x - reach.x) / step).floor() as i32;
    let ny = ((half_size.y - reach.y) / step).floor() as i32;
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
        let here = Occupied { centre: *c, ..item };
        occupied.iter().all(|o| !overlaps(o, &here, margin))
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
                zone.contains(p, 0.2).then(|| self.item_footprint(area, i))
            })
            .collect()
    }

    /// An item's footprint in an area's frame, where it is now and as it is turned now (an
    /// item keeps its yaw when it is carried and put down).
    pub fn item_footprint(&self, area: usize, item: usize) -> Occupied {
        let pose = self.item_pose(item);
        let frame = self.zones.get(area).map_or(Pose3::IDENTITY, |z| z.frame);
        let local = frame.inverse() * pose;
        let x_axis = local.rotation * Vec3::X;
        Occupied {
            centre: Vec2::new(local.translation.x, local.translation.y),
            half: crate::scene::geometry::item_half_footprint(&self.scene.file.items[item].shape()),
            yaw: crate::math::atan2_f32(x_axis.y, x_axis.x),
        }
    }
}
