//! The simulated human: a kinematic articulated figure (legs, torso, head with a nose and eyes,
//! two-segment arms, hands) posed every step from a few variables: where it stands, which way
//! it faces, where its head looks and where its hands are.

use glam::{Quat, Vec2, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d::prelude::*;

use crate::scene::{HumanSpec, SHOULDER_OFFSET};

use super::groups;

const UPPER_ARM: f32 = 0.30;
const FOREARM: f32 = 0.30;
const HIP_HEIGHT: f32 = 0.92;
const MAX_LEAN: f32 = 0.9; // radians

/// Which hand.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
pub enum Side {
    Left,
    Right,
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
    /// World positions of the hands.
    pub hands: [Vec3; 2],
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
                SharedShape::capsule_y(HIP_HEIGHT * 0.5 - 0.07, 0.075),
                Pose3::IDENTITY,
                trousers,
            )]
        };
        let legs = [
            body(leg(), bodies, colliders),
            body(leg(), bodies, colliders),
        ];
        let torso_len = spec.shoulder_height - HIP_HEIGHT;
        let torso = body(
            vec![(
                SharedShape::capsule_y((torso_len * 0.5 - 0.05).max(0.05), 0.17),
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
            body(arm(0.05, UPPER_ARM), bodies, colliders),
            body(arm(0.05, UPPER_ARM), bodies, colliders),
        ];
        let forearm = || {
            vec![(
                SharedShape::capsule_y(FOREARM * 0.5, 0.042),
                Pose3::IDENTITY,
                skin,
            )]
        };
        let forearms = [
            body(forearm(), bodies, colliders),
            body(forearm(), bodies, colliders),
        ];
        let hand = || vec![(SharedShape::ball(0.045), Pose3::IDENTITY, skin)];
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
                hands: [Vec3::ZERO; 2],
            },
            legs,
            torso,
            head,
            upper_arms,
            forearms,
            hands,
            posed: None,
        };
        human.pose.hands = [human.rest_hand(Side::Left), human.rest_hand(Side::Right)];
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

    /// Shoulder position of a side under the current lean.
    pub fn shoulder(&self, side: Side) -> Vec3 {
        let lateral = if side == Side::Left {
            SHOULDER_OFFSET
        } else {
            -SHOULDER_OFFSET
        };
        self.hip()
            + self.up_axis() * (self.spec.shoulder_height - HIP_HEIGHT)
            + self.left() * lateral
    }

    /// Where a hand hangs when not reaching.
    pub fn rest_hand(&self, side: Side) -> Vec3 {
        let lateral = if side == Side::Left { 0.22 } else { -0.22 };
        self.hip() + self.forward() * 0.12 + self.left() * lateral + Vec3::Z * 0.02
    }

    /// Eye position (head origin).
    pub fn eyes(&self) -> Vec3 {
        self.hip() + self.up_axis() * (self.spec.head.eye_height - HIP_HEIGHT)
    }

    /// Unit gaze direction G_h: the head's forward axis.
    pub fn gaze(&self) -> Vec3 {
        self.head_rotation() * Vec3::X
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
        let lateral = if side == Side::Left {
            SHOULDER_OFFSET
        } else {
            -SHOULDER_OFFSET
        };
        // Rz(facing)·Ry(lean)·Z, written out.
        let (sl, cl) = crate::math::sin_cos_f32(lean);
        let (sf, cf) = crate::math::sin_cos_f32(self.pose.facing);
        let up = Vec3::new(cf * sl, sf * sl, cl);
        self.hip() + up * (self.spec.shoulder_height - HIP_HEIGHT) + self.left() * lateral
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
            let lateral = if side == Side::Left { 0.1 } else { -0.1 };
            let base =
                Vec3::new(self.pose.position.x, self.pose.position.y, 0.0) + self.left() * lateral;
            set(
                self.legs[i],
                Pose3::from_parts(
                    base + Vec3::Z * HIP_HEIGHT * 0.5,
                    rot_facing * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
                ),
            );
            let shoulder = self.shoulder(side);
            let hand = self.pose.hands[i];
            let elbow =
                elbow_position(shoulder, hand, -Vec3::Z * 0.6 + self.left() * lateral * 3.0);
            set(self.upper_arms[i], segment_pose(shoulder, elbow));
            set(self.forearms[i], segment_pose(elbow, hand));
            set(self.hands[i], Pose3::from_translation(hand));
        }
        let torso_len = self.spec.shoulder_height - HIP_HEIGHT;
        let centre = self.hip() + self.up_axis() * (torso_len * 0.5 + 0.02);
        set(
            self.torso,
            Pose3::from_parts(
                centre,
                self.torso_rotation() * Quat::from_rotation_x(std::f32::consts::FRAC_PI_2),
            ),
        );
        set(
            self.head,
            Pose3::from_parts(self.eyes(), self.head_rotation()),
        );
    }
}

/// Elbow of a two-segment arm from shoulder to hand, bending towards `pole`.
fn elbow_position(shoulder: Vec3, hand: Vec3, pole: Vec3) -> Vec3 {
    let d = hand - shoulder;
    let len = d.length().clamp(1e-4, UPPER_ARM + FOREARM - 1e-4);
    let dir = d.normalize_or(Vec3::NEG_Z);
    // Distance along the shoulder–hand line to the elbow's projection, and the elbow's offset.
    let a = (UPPER_ARM * UPPER_ARM - FOREARM * FOREARM + len * len) / (2.0 * len);
    let h = (UPPER_ARM * UPPER_ARM - a * a).max(0.0).sqrt();
    let bend =
        (pole - dir * pole.dot(dir)).normalize_or(Vec3::NEG_Z.cross(dir).normalize_or(Vec3::X));
    shoulder + dir * a + bend * h
}
