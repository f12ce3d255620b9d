//! Keeping the human and the arm apart: the overlap query the tests assert on, and the
//! clearance zone the two agents' reaches respect (one waits while the other is there).
//!
//! The arm and the human are kinematic and in the same collision group, which collides with
//! nothing (`groups.rs`): Rapier reports no contact between them, so nothing physical stops
//! one passing through the other. The agents' executors keep them apart instead (a human
//! reach waits for the arm to leave, an arm motion waits for the human's hand), and
//! [`World::human_arm_penetration`] checks that they did.

use glam::Vec3;
use rapier3d::parry::query;
use rapier3d::prelude::*;

use super::human::Side;
use super::world::World;

/// Radius of the clearance zone around a human hand's reach and around the arm's links:
/// a reach and an arm motion closer than this wait for each other, metres.
pub const CLEARANCE_M: f32 = 0.12;

impl World {
    /// Colliders of the human's bodies, in body order.
    fn human_colliders(&self) -> Vec<ColliderHandle> {
        self.human
            .named_bodies()
            .iter()
            .filter_map(|(_, b)| self.physics.bodies.get(*b))
            .flat_map(|b| b.colliders().iter().copied())
            .collect()
    }

    /// Colliders of the arm's links, in link order.
    fn arm_colliders(&self) -> Vec<ColliderHandle> {
        self.arm
            .link_bodies
            .iter()
            .flatten()
            .filter_map(|b| self.physics.bodies.get(*b))
            .flat_map(|b| b.colliders().iter().copied())
            .collect()
    }

    /// The deepest overlap between any collider of the human and any collider of the arm,
    /// metres (`None` when no pair overlaps; shapes that only touch do not count).
    ///
    /// Computed with parry's exact contact query on the colliders' poses as of the last
    /// physics step (or as built, before the first).
    ///
    /// Hazards: Rapier itself never reports these pairs (the agents' collision group collides
    /// with nothing), so this query is the only witness of an overlap; a pose set between
    /// steps (`set_next_kinematic_position`) is not seen until the next step has moved the
    /// colliders. Items held by either agent are not included (they may pass through the
    /// other agent's hand, which the scenes avoid but this does not check). Cost: one
    /// bounding-box test per pair (15 × 9 colliders in the default scene) and an exact query
    /// for the pairs whose boxes meet.
    pub fn human_arm_penetration(&self) -> Option<f32> {
        let arm: Vec<&Collider> = self
            .arm_colliders()
            .into_iter()
            .filter_map(|h| self.physics.colliders.get(h))
            .collect();
        let mut deepest: Option<f32> = None;
        for h in self.human_colliders() {
            let Some(a) = self.physics.colliders.get(h) else {
                continue;
            };
            let aabb = a.compute_aabb();
            for b in arm.iter().filter(|b| aabb.intersects(&b.compute_aabb())) {
                let depth = query::contact(a.position(), a.shape(), b.position(), b.shape(), 0.0)
                    .ok()
                    .flatten()
                    .map_or(0.0, |c| -c.dist);
                if depth > 0.0 && deepest.is_none_or(|d| depth > d) {
                    deepest = Some(depth);
                }
            }
        }
        deepest
    }
}

impl World {
    /// Whether the arm is in the clearance zone of a reach of the human's hand of `side` to
    /// `target` (an arm collider within [`CLEARANCE_M`] of the segment from the shoulder to
    /// the target), or heading into it (the arm's current motion ends with its tool within
    /// twice that of the segment). A reach holds back while this is true.
    pub fn arm_in_reach_zone(&self, side: Side, target: Vec3) -> bool {
        let shoulder = self.human.shoulder(side);
        if self
            .arm_motion_end()
            .is_some_and(|end| point_segment_distance(end, shoulder, target) < 2.0 * CLEARANCE_M)
        {
            return true;
        }
        let zone = Capsule::new(shoulder, target, CLEARANCE_M);
        let zone_pose = Pose::IDENTITY;
        let zone_box = zone.aabb(&zone_pose);
        self.arm_colliders()
            .into_iter()
            .filter_map(|h| self.physics.colliders.get(h))
            .filter(|c| zone_box.intersects(&c.compute_aabb()))
            .any(|c| {
                query::intersection_test(&zone_pose, &zone, c.position(), c.shape())
                    .map_or(true, |i| i.intersecting)
            })
    }

    /// Where the arm's tool ends its current motion, if it is moving.
    fn arm_motion_end(&self) -> Option<Vec3> {
        let (trajectory, _) = self.arm.motion.as_ref()?;
        let mut q = Vec::new();
        trajectory.sample(trajectory.duration(), &mut q);
        Some(self.arm.model.tool_pose(&q).translation)
    }

    /// Whether an arm motion about to start would bring its tool into the clearance zone of
    /// the human: within twice [`CLEARANCE_M`] of either hand, or of the segment from the
    /// shoulder to the point a hand is reaching for. Checked at 24 points of the motion
    /// and its end; the motion waits while this is true.
    ///
    /// Hazard: only the tool's path is checked, not the links above it; the links sweep
    /// where the tool has been on the robot's side of it, away from the human.
    pub(super) fn arm_path_blocked(&self, trajectory: &super::trajectory::Trajectory) -> bool {
        let hands = SIDES.map(|s| self.human.hand(s));
        let reach = self
            .human_active_reach()
            .map(|(side, target)| (self.human.shoulder(side), target));
        let near = |p: Vec3| {
            hands.iter().any(|h| h.distance(p) < 2.0 * CLEARANCE_M)
                || reach.is_some_and(|(a, b)| point_segment_distance(p, a, b) < 2.0 * CLEARANCE_M)
        };
        let mut q = Vec::new();
        let samples = 24;
        (0..=samples).any(|k| {
            trajectory.sample(trajectory.duration() * k as f32 / samples as f32, &mut q);
            near(self.arm.model.tool_pose(&q).translation)
        })
    }
}

/// The distance from `p` to segment a–b.
pub(super) fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 <= 1e-12 {
        0.0
    } else {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    };
    p.distance(a + ab * t)
}

/// Both sides, in a fixed order.
pub(super) const SIDES: [Side; 2] = [Side::Left, Side::Right];
