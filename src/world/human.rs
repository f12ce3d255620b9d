//! The simulated human: a kinematic articulated figure (legs, torso, head with a nose and eyes,
//! two-segment arms, hands) posed every step from a few variables: where it stands, which way
//! it faces, where its head looks and where its hands are.

use glam::{Quat, Vec2, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d::prelude::*;

// The legs' footprint is the scene validator's (it keeps it clear of every table).
use crate::scene::{HumanSpec, SHOULDER_OFFSET};
use crate::scene::{LEG_OFFSET, LEG_RADIUS};

use super::groups;

/// Upper arm and forearm lengths, metres: fixed, the IK never stretches them.
pub const UPPER_ARM: f32 = 0.30;
pub const FOREARM: f32 = 0.30;
const HIP_HEIGHT: f32 = 0.92;
/// Most the torso leans forward to reach, radians.
pub const MAX_LEAN: f32 = 0.9;
/// Radius of the torso's capsule, metres.
pub const TORSO_RADIUS: f32 = 0.17;
/// Radius of a hand's ball, metres.
pub const HAND_RADIUS: f32 = 0.045;
const UPPER_ARM_RADIUS: f32 = 0.05;
const FOREARM_RADIUS: f32 = 0.042;
/// How far below the shoulder a hand is held out at a hand-over (chest height), metres.
pub const CHEST_BELOW_SHOULDER: f32 = 0.15;
/// How far in front of the shoulder the hand is held out at a hand-over, metres (the arm
/// clearly extended).
const HANDOVER_FORWARD: f32 = 0.43;
/// Gap kept between a hand or elbow and the torso's surface, metres.
const TORSO_GAP: f32 = 0.012;
/// Bend-plane turns tried (multiples of 15°, nearest the natural bend first) to keep the
/// elbow and forearm outside the torso.
const BEND_TRIES: [i8; 13] = [0, 1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6, -6];

/// Which hand.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Side {
    Left,
    Right,
}

/// Where a hand is meant to be: hanging at the side, holding an item in front of the body
/// (both follow the body as it turns and walks), or at a world point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum HandTarget {
    Rest,
    Carry,
    At(Vec3),
}

/// A solved arm: shoulder, elbow and hand in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmPose {
    pub shoulder: Vec3,
    pub elbow: Vec3,
    pub hand: Vec3,
}

/// The pose variables of the human.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanPose {
    /// Floor position of the body's centre.
    pub position: Vec2,
    /// Body facing, radians about +Z (0 = +X).
    pub facing: f32,
    /// Head yaw relative to the body and pitch (down positive), radians.
    pub head_yaw: f32,
    pub head_pitch: f32,
    /// Forward lean of the torso, radians.
    pub lean: f32,
    /// Where each hand is meant to be; the arm's IK ([`HumanBodies::arm`]) decides where it
    /// can be.
    pub hands: [HandTarget; 2],
}

/// The human's bodies.
#[derive(Clone, Debug)]
pub struct HumanBodies {
    pub spec: HumanSpec,
    pub pose: HumanPose,
    legs: [RigidBodyHandle; 2],
    torso: RigidBodyHandle,
    pub head: RigidBodyHandle,
    upper_arms: [RigidBodyHandle; 2],
    forearms: [RigidBodyHandle; 2],
    pub hands: [RigidBodyHandle; 2],
    /// The pose the bodies were last placed at.
    posed: Option<HumanPose>,
}

/// Index of a side in per-hand arrays.
pub fn side_index(side: Side) -> usize {
    side as usize
}

/// +1 for the left side, −1 for the right (the sign of its lateral offsets).
fn side_sign(side: Side) -> f32 {
    if side == Side::Left { 1.0 } else { -1.0 }
}

fn segment_pose(a: Vec3, b: Vec3) -> Pose3 {
    let dir = (b - a).normalize_or(Vec3::Z);
    Pose3::from_parts((a + b) * 0.5, Quat::from_rotation_arc(Vec3::Y, dir))
}

impl HumanBodies {
    /// The figure's bodies with part names, in a fixed order.
    pub fn named_bodies(&self) -> [(&'static str, RigidBodyHandle); 10] {
        [
            ("leg_left", self.legs[0]),
            ("leg_right", self.legs[1]),
            ("torso", self.torso),
            ("head", self.head),
            ("upper_arm_left", self.upper_arms[0]),
            ("upper_arm_right", self.upper_arms[1]),
            ("forearm_left", self.forearms[0]),
            ("forearm_right", self.forearms[1]),
            ("hand_left", self.hands[0]),
            ("hand_right", self.hands[1]),
        ]
    }

    /// Inserts the figure standing at `position` facing `facing`; returns the colliders to draw.
    pub fn insert(
        spec: &HumanSpec,
        position: Vec2,
        facing: f32,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> (Self, Vec<(ColliderHandle, [f32; 4])>) {
        let shirt = crate::scene::geometry::linear_rgba(spec.shirt_colour);
        let skin = crate::scene::geometry::linear_rgba(spec.skin_colour);
        let trousers = crate::scene::geometry::linear_rgba((0.18, 0.2, 0.26));
        let dark = crate::scene::geometry::linear_rgba((0.08, 0.08, 0.1));
        let hair = crate::scene::geometry::linear_rgba((0.25, 0.16, 0.1));
        let mut visuals = Vec::new();
        let mut body = |shapes: Vec<(SharedShape, Pose3, [f32; 4])>,
                        bodies: &mut RigidBodySet,
                        colliders: &mut ColliderSet| {
            let handle = bodies.insert(RigidBodyBuilder::kinematic_position_based().build());
            for (shape, local, colour) in shapes {
                let c = ColliderBuilder::new(shape)
                    .position(local)
                    .collision_groups(groups::agents())
                    .solver_groups(groups::agents())
                    .density(0.0)
                    .build();
                visuals.push((colliders.insert_with_parent(c, handle, bodies), colour));
            }
            handle
        };
        let leg = || {
            vec![(
                SharedShape::capsule_y(HIP_HEIGHT * 0.5 - 0.07, LEG_RADIUS),
                Pose3::IDENTITY,
                trousers,
            )]
        };
        let legs = [
            body(leg(), bodies, colliders),
            body(leg(), bodies, colliders),
        ];
        let torso = body(
            vec![(
                SharedShape::capsule_y(torso_half_length(spec), TORSO_RADIUS),
                Pose3::IDENTITY,
                shirt,
            )],
            bodies,
            colliders,
        );
        // Head frame: origin at the eyes' centre, +X forward. The nose and eyes show the gaze.
        let head_radius = 0.11;
        let head = body(
            vec![
                (
                    SharedShape::ball(head_radius),
                    Pose3::from_translation(Vec3::new(-0.02, 0.0, 0.0)),
                    skin,
                ),
                (
                    SharedShape::ball(0.085),
                    Pose3::from_translation(Vec3::new(-0.05, 0.0, 0.05)),
                    hair,
                ),
                (
                    SharedShape::cuboid(0.03, 0.014, 0.022),
                    Pose3::from_translation(Vec3::new(0.095, 0.0, -0.03)),
                    skin,
                ),
                (
                    SharedShape::ball(0.018),
                    Pose3::from_translation(Vec3::new(0.08, 0.04, 0.01)),
                    dark,
                ),
                (
                    SharedShape::ball(0.018),
                    Pose3::from_translation(Vec3::new(0.08, -0.04, 0.01)),
                    dark,
                ),
            ],
            bodies,
            colliders,
        );
        let arm =
            |r: f32, len: f32| vec![(SharedShape::capsule_y(len * 0.5, r), Pose3::IDENTITY, shirt)];
        let upper_arms = [
            body(arm(UPPER_ARM_RADIUS, UPPER_ARM), bodies, colliders),
            body(arm(UPPER_ARM_RADIUS, UPPER_ARM), bodies, colliders),
        ];
        let forearm = || {
            vec![(
                SharedShape::capsule_y(FOREARM * 0.5, FOREARM_RADIUS),
                Pose3::IDENTITY,
                skin,
            )]
        };
        let forearms = [
            body(forearm(), bodies, colliders),
            body(forearm(), bodies, colliders),
        ];
        let hand = || vec![(SharedShape::ball(HAND_RADIUS), Pose3::IDENTITY, skin)];
        let hands = [
            body(hand(), bodies, colliders),
            body(hand(), bodies, colliders),
        ];
        let mut human = Self {
            spec: spec.clone(),
            pose: HumanPose {
                position,
                facing,
                head_yaw: 0.0,
                head_pitch: 0.35,
                lean: 0.0,
                hands: [HandTarget::Rest; 2],
            },
            legs,
            torso,
            head,
            upper_arms,
            forearms,
            hands,
            posed: None,
        };
        human.place(bodies, true);
        (human, visuals)
    }

    fn forward(&self) -> Vec3 {
        let (s, c) = crate::math::sin_cos_f32(self.pose.facing);
        Vec3::new(c, s, 0.0)
    }
    fn left(&self) -> Vec3 {
        let (s, c) = crate::math::sin_cos_f32(self.pose.facing);
        Vec3::new(-s, c, 0.0)
    }
    fn hip(&self) -> Vec3 {
        Vec3::new(self.pose.position.x, self.pose.position.y, HIP_HEIGHT)
    }
    /// Torso rotation: facing, then lean forward.
    fn torso_rotation(&self) -> Quat {
        Quat::from_rotation_z(self.pose.facing) * Quat::from_rotation_y(self.pose.lean)
    }
    fn up_axis(&self) -> Vec3 {
        self.torso_rotation() * Vec3::Z
    }
    fn torso_centre(&self) -> Vec3 {
        let torso_len = self.spec.shoulder_height - HIP_HEIGHT;
        self.hip() + self.up_axis() * (torso_len * 0.5 + 0.02)
    }

    /// The torso collider's axis, bottom and top end (a capsule of [`TORSO_RADIUS`] about it).
    pub fn torso_axis(&self) -> (Vec3, Vec3) {
        let half = self.up_axis() * torso_half_length(&self.spec);
        let centre = self.torso_centre();
        (centre - half, centre + half)
    }

    /// How far a point lies outside the torso's collider (negative inside), metres.
    pub fn torso_clearance(&self, p: Vec3) -> f32 {
        let (a, b) = self.torso_axis();
        p.distance(closest_on_segment(a, b, p)) - TORSO_RADIUS
    }

    /// The torso's rigid body (for tests and the interference queries).
    pub fn torso_body(&self) -> RigidBodyHandle {
        self.torso
    }

    /// Shoulder position of a side under the current lean.
    pub fn shoulder(&self, side: Side) -> Vec3 {
        self.hip()
            + self.up_axis() * (self.spec.shoulder_height - HIP_HEIGHT)
            + self.left() * (side_sign(side) * SHOULDER_OFFSET)
    }

    /// Where a hand hangs when not reaching: at the side of the hip, the arm nearly straight
    /// (elbow slightly bent), clear of the torso.
    pub fn rest_hand(&self, side: Side) -> Vec3 {
        self.hip() + self.forward() * 0.05 + self.left() * (side_sign(side) * 0.25) - Vec3::Z * 0.04
    }

    /// Where a hand holds a carried item: in front of the body at waist height.
    pub fn carry_hand(&self, side: Side) -> Vec3 {
        self.hip() + Vec3::Z * 0.13 + self.forward() * 0.32 + self.left() * (side_sign(side) * 0.12)
    }

    /// Where the hand of `side` is meant to be (before the IK).
    pub fn hand_target(&self, side: Side) -> Vec3 {
        match self.pose.hands[side_index(side)] {
            HandTarget::Rest => self.rest_hand(side),
            HandTarget::Carry => self.carry_hand(side),
            HandTarget::At(p) => p,
        }
    }

    /// Where the hand of `side` is: its target as the arm can reach it.
    pub fn hand(&self, side: Side) -> Vec3 {
        self.arm(side).hand
    }

    /// The arm of `side` solved by two-bone IK: the hand at its target where the arm reaches
    /// it (else as far towards it as the fixed upper arm and forearm go: limbs never stretch),
    /// kept out of the torso, and the elbow swung outward and down, turned further out when
    /// the natural bend would put the elbow or forearm into the torso.
    ///
    /// Hazard: a target beyond reach leaves the hand short of it; callers that need the hand
    /// there (a grasp) check the solved hand, not the target.
    pub fn arm(&self, side: Side) -> ArmPose {
        let shoulder = self.shoulder(side);
        let wanted = self.keep_out_of_torso(self.hand_target(side), HAND_RADIUS);
        let reach = UPPER_ARM + FOREARM - 1e-3;
        let d = wanted - shoulder;
        let hand = if d.length() > reach {
            shoulder + d.normalize_or(Vec3::NEG_Z) * reach
        } else {
            wanted
        };
        let elbow = self.elbow(side, shoulder, hand);
        ArmPose {
            shoulder,
            elbow,
            hand,
        }
    }

    /// `p` moved out of the torso far enough for a ball of `radius` to clear it.
    fn keep_out_of_torso(&self, p: Vec3, radius: f32) -> Vec3 {
        let (a, b) = self.torso_axis();
        let c = closest_on_segment(a, b, p);
        let need = TORSO_RADIUS + radius + TORSO_GAP;
        let d = p - c;
        if d.length() >= need {
            return p;
        }
        let up = self.up_axis();
        let along = d.dot(up);
        let radial = (d - up * along).normalize_or(self.forward());
        let out = (need * need - along * along).max(0.0).sqrt();
        c + up * along + radial * out
    }

    /// The elbow of a two-bone arm from `shoulder` to `hand`: bent outward, down and a little
    /// back; the bend plane is turned in 15° steps (nearest first) until the elbow and the
    /// forearm clear the torso (the clearest try if none does).
    fn elbow(&self, side: Side, shoulder: Vec3, hand: Vec3) -> Vec3 {
        let d = hand - shoulder;
        let len = d.length().clamp(1e-4, UPPER_ARM + FOREARM - 1e-4);
        let dir = d.normalize_or(Vec3::NEG_Z);
        // Distance along the shoulder–hand line to the elbow's projection, and the elbow's offset.
        let a = (UPPER_ARM * UPPER_ARM - FOREARM * FOREARM + len * len) / (2.0 * len);
        let h = (UPPER_ARM * UPPER_ARM - a * a).max(0.0).sqrt();
        let outward = self.left() * side_sign(side);
        let pole = outward + Vec3::NEG_Z * 0.8 - self.forward() * 0.4;
        let bend0 = (pole - dir * pole.dot(dir))
            .normalize_or((outward - dir * outward.dot(dir)).normalize_or(Vec3::X));
        let twist = dir.cross(bend0);
        let base = shoulder + dir * a;
        let (mut best, mut best_clearance) = (base + bend0 * h, f32::NEG_INFINITY);
        for k in BEND_TRIES {
            let (s, c) = crate::math::sin_cos_f32(f32::from(k) * 15f32.to_radians());
            let elbow = base + (bend0 * c + twist * s) * h;
            let (ta, tb) = self.torso_axis();
            let forearm = segment_distance(elbow, hand, ta, tb) - TORSO_RADIUS - FOREARM_RADIUS;
            let clearance = (self.torso_clearance(elbow) - TORSO_GAP).min(forearm);
            if clearance >= 0.0 {
                return elbow;
            }
            if clearance > best_clearance {
                (best, best_clearance) = (elbow, clearance);
            }
        }
        best
    }

    /// Eye position (head origin).
    pub fn eyes(&self) -> Vec3 {
        self.hip() + self.up_axis() * (self.spec.head.eye_height - HIP_HEIGHT)
    }

    /// Unit gaze direction G_h: the head's forward axis.
    pub fn gaze(&self) -> Vec3 {
        self.head_rotation() * Vec3::X
    }

    /// The head's yaw in the world, radians about +Z (0 = +X).
    pub fn head_world_yaw(&self) -> f32 {
        super::trajectory::wrap_angle(self.pose.facing + self.pose.head_yaw)
    }

    fn head_rotation(&self) -> Quat {
        Quat::from_rotation_z(self.pose.facing + self.pose.head_yaw)
            * Quat::from_rotation_y(self.pose.head_pitch)
    }

    /// Lean that brings the shoulder of `side` within arm's length of `target` (0 if not needed).
    pub fn lean_for(&self, side: Side, target: Vec3) -> f32 {
        let reach = UPPER_ARM + FOREARM - 0.02;
        if self.shoulder_at(side, 0.0).distance(target) <= reach {
            return 0.0;
        }
        // 14 halvings: 0.9 rad / 2^14 ≈ 0.00005 rad, far below what a frame shows.
        let (mut lo, mut hi) = (0.0f32, MAX_LEAN);
        for _ in 0..14 {
            let mid = 0.5 * (lo + hi);
            if self.shoulder_at(side, mid).distance(target) <= reach {
                hi = mid
            } else {
                lo = mid
            }
        }
        hi
    }

    /// The shoulder of `side` if the torso leaned by `lean` (the current pose otherwise).
    fn shoulder_at(&self, side: Side, lean: f32) -> Vec3 {
        // Rz(facing)·Ry(lean)·Z, written out.
        let (sl, cl) = crate::math::sin_cos_f32(lean);
        let (sf, cf) = crate::math::sin_cos_f32(self.pose.facing);
        let up = Vec3::new(cf * sl, sf * sl, cl);
        self.hip()
            + up * (self.spec.shoulder_height - HIP_HEIGHT)
            + self.left() * (side_sign(side) * SHOULDER_OFFSET)
    }

    /// Whether a hand can reach `target` from where the body stands: within the scene's
    /// `reach` of the upright shoulder, the same rule the scene validator applies (the lean
    /// that gets the hand there is a matter of looks).
    pub fn can_reach(&self, side: Side, target: Vec3) -> bool {
        self.shoulder_at(side, 0.0).distance(target) <= self.spec.reach
    }

    /// Sets every part's (next) pose from the pose variables. `teleport` places them directly.
    pub fn place(&mut self, bodies: &mut RigidBodySet, teleport: bool) {
        // A human standing still keeps its bodies' last targets.
        if !teleport && self.posed.as_ref() == Some(&self.pose) {
            return;
        }
        self.posed = Some(self.pose.clone());
        let mut set = |h: RigidBodyHandle, p: Pose3| {
            if let Some(rb) = bodies.get_mut(h) {
                if teleport {
                    rb.set_position(p, true)
                } else {
                    rb.set_next_kinematic_position(p)
                }
            }
        };
        let rot_facing = Quat::from_rotation_z(self.pose.facing);
        for (i, side) in [Side::Left, Side::Right].into_iter().enumerate() {
            let base = Vec3::new(self.pose.position.x, self.pose.position.y, 0.0)
                + self.left() * (side_sign(side) * LEG_OFFSET);
            set(
                self.legs[i],
                Pose3::from_parts(
                    base + Vec3::Z * HIP_HEIGHT * 0.5,
                    rot_facing * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
                ),
            );
            let arm = self.arm(side);
            set(self.upper_arms[i], segment_pose(arm.shoulder, arm.elbow));
            set(self.forearms[i], segment_pose(arm.elbow, arm.hand));
            set(self.hands[i], Pose3::from_translation(arm.hand));
        }
        set(
            self.torso,
            Pose3::from_parts(
                self.torso_centre(),
                self.torso_rotation() * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
            ),
        );
        set(
            self.head,
            Pose3::from_parts(self.eyes(), self.head_rotation()),
        );
    }
}

/// Half the length of the torso capsule's axis.
fn torso_half_length(spec: &HumanSpec) -> f32 {
    ((spec.shoulder_height - HIP_HEIGHT) * 0.5 - 0.05).max(0.05)
}

/// Where a human standing at `at` facing `facing` holds out its hand to take an item from a
/// robot whose base is at `robot`: the shoulder nearer the robot, at chest height
/// ([`CHEST_BELOW_SHOULDER`] below the shoulder), [`HANDOVER_FORWARD`] in front of it and
/// turned a little towards the robot. Returns the side and the hand's point.
pub fn handover_hand(spec: &HumanSpec, at: Vec2, facing: f32, robot: Vec3) -> (Side, Vec3) {
    let (s, c) = crate::math::sin_cos_f32(facing);
    let forward = Vec3::new(c, s, 0.0);
    let left = Vec3::new(-s, c, 0.0);
    let shoulder = |side: Side| {
        Vec3::new(at.x, at.y, spec.shoulder_height) + left * (side_sign(side) * SHOULDER_OFFSET)
    };
    let flat = |p: Vec3| Vec3::new(p.x, p.y, 0.0);
    let side = if flat(shoulder(Side::Left)).distance(flat(robot))
        <= flat(shoulder(Side::Right)).distance(flat(robot))
    {
        Side::Left
    } else {
        Side::Right
    };
    let s = shoulder(side);
    let to_robot = (flat(robot) - flat(s)).normalize_or(forward);
    // In front of the body: the robot's direction counts only where it lies ahead.
    let towards = to_robot - forward * to_robot.dot(forward).min(0.0);
    let dir = (forward + towards * 0.5).normalize_or(forward);
    (
        side,
        s + dir * HANDOVER_FORWARD - Vec3::Z * CHEST_BELOW_SHOULDER,
    )
}

/// The point of segment a–b nearest `p`.
fn closest_on_segment(a: Vec3, b: Vec3, p: Vec3) -> Vec3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 <= 1e-12 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// The distance between segments p1–q1 and p2–q2 (Ericson, Real-Time Collision Detection,
/// 5.1.9), from basic operations only.
fn segment_distance(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> f32 {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.length_squared(), d2.length_squared(), d2.dot(r));
    let eps = 1e-9;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s).distance(p2 + d2 * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_of_crossing_and_parallel_segments() {
        let d = segment_distance(
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, -1.0, 0.5),
            Vec3::new(0.0, 1.0, 0.5),
        );
        assert!((d - 0.5).abs() < 1e-6, "{d}");
        let d = segment_distance(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-6, "{d}");
    }
}
