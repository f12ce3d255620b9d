//! The physical world of one episode: Rapier bodies for the floor, tables, items, the arm and
//! the human, stepped at the scene's fixed rate.

use std::sync::Arc;

use glam::{Quat, Vec2, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d::prelude::*;

use crate::scene::Scene;
use crate::scene::geometry::{
    TABLE_TOP_THICKNESS, area_frame, item_shape, item_start_pose, linear_rgba, table_frame,
};

use super::actions::{ActionStatus, HumanAction, RobotAction};
use super::arm::ArmBodies;
use super::groups;
use super::human::{HumanBodies, Side};
use super::human_exec::HumanRun;
use super::placement::AreaZone;
use super::robot_exec::RobotRun;

/// How far below the gripper's tool point the human's hand waits at a hand-over, metres:
/// the fingertips end 15 mm below the tool point, the hand's ball is 45 mm in radius, and
/// 10 mm are spare.
pub const HANDOVER_HAND_BELOW_TOOL: f32 = 0.07;

/// Who holds an item.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Holder {
    Gripper,
    Hand(Side),
}

/// One item's body.
#[derive(Clone, Debug)]
pub struct ItemBody {
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    /// The grasp joint while someone holds it.
    pub held: Option<(Holder, ImpulseJointHandle)>,
}

/// A collider to draw, in a fixed order, with its colour.
#[derive(Clone, Copy, Debug)]
pub struct Visual {
    pub collider: ColliderHandle,
    /// Linear RGBA; for a mesh, a tint multiplying the mesh's own colours.
    pub colour: [f32; 4],
    pub casts_shadow: bool,
    /// Index into the scene's mesh library: drawn instead of the collider's shape, centred on
    /// the collider (a mesh's box collider has the mesh's bounding box).
    pub mesh: Option<usize>,
}

/// Why a world could not be built.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error("cannot build the robot: {0}")]
    Robot(String),
}

/// Wall time spent stepping, split into Rapier's own step and the whole world step.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepProfile {
    pub steps: u64,
    pub total: std::time::Duration,
    pub rapier: std::time::Duration,
}

/// The simulated world.
pub struct World {
    pub scene: Arc<Scene>,
    pub physics: PhysicsWorld,
    pub items: Vec<ItemBody>,
    pub zones: Vec<AreaZone>,
    pub arm: ArmBodies,
    pub human: HumanBodies,
    pub visuals: Vec<Visual>,
    /// Steps taken since the start.
    pub steps: u64,
    pub(super) robot_run: Option<RobotRun>,
    pub(super) human_run: Option<HumanRun>,
    /// Where the human's head is turning to.
    pub(super) gaze_point: Option<Vec3>,
}

impl World {
    /// Builds the world of a validated scene, in a fixed insertion order (floor, tables, items,
    /// arm, human) so that body handles and therefore the simulation are reproducible.
    pub fn new(scene: Arc<Scene>) -> Result<World, WorldError> {
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vec3::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = scene.dt();
        let mut visuals = Vec::new();
        let f = &scene.file;

        let ground = physics.bodies.insert(RigidBodyBuilder::fixed().build());
        let floor = ColliderBuilder::cuboid(f.floor.size.0 * 0.5, f.floor.size.1 * 0.5, 0.05)
            .translation(Vec3::new(0.0, 0.0, -0.05))
            .collision_groups(groups::static_geometry())
            .build();
        let floor = physics
            .colliders
            .insert_with_parent(floor, ground, &mut physics.bodies);
        visuals.push(Visual {
            collider: floor,
            colour: linear_rgba(f.floor.colour),
            casts_shadow: false,
            mesh: None,
        });

        for table in &f.tables {
            let body = physics
                .bodies
                .insert(RigidBodyBuilder::fixed().pose(table_frame(table)).build());
            let (lx, ly, h) = table.size;
            let top = ColliderBuilder::cuboid(lx * 0.5, ly * 0.5, TABLE_TOP_THICKNESS * 0.5)
                .translation(Vec3::new(0.0, 0.0, h - TABLE_TOP_THICKNESS * 0.5))
                .friction(0.8)
                .collision_groups(groups::static_geometry())
                .build();
            let colour = linear_rgba(table.colour);
            visuals.push(Visual {
                collider: physics
                    .colliders
                    .insert_with_parent(top, body, &mut physics.bodies),
                colour,
                casts_shadow: true,
                mesh: None,
            });
            let leg_h = (h - TABLE_TOP_THICKNESS) * 0.5;
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)] {
                let leg = ColliderBuilder::cuboid(0.025, 0.025, leg_h)
                    .translation(Vec3::new(
                        sx * (lx * 0.5 - 0.05),
                        sy * (ly * 0.5 - 0.05),
                        leg_h,
                    ))
                    .collision_groups(groups::static_geometry())
                    .build();
                let darker = [colour[0] * 0.6, colour[1] * 0.6, colour[2] * 0.6, 1.0];
                visuals.push(Visual {
                    collider: physics
                        .colliders
                        .insert_with_parent(leg, body, &mut physics.bodies),
                    colour: darker,
                    casts_shadow: true,
                    mesh: None,
                });
            }
        }
        let zones = f
            .areas
            .iter()
            .map(|a| AreaZone {
                frame: area_frame(a, scene.area_table(a)),
                half_size: Vec2::new(a.size.0, a.size.1) * 0.5,
            })
            .collect();

        let mut items = Vec::with_capacity(f.items.len());
        for item in &f.items {
            let area = scene
                .area(&item.area)
                .ok_or_else(|| WorldError::Robot(format!("unknown area {}", item.area)))?;
            let pose = item_start_pose(item, area, scene.area_table(area));
            let (shape, local) = item_shape(&item.shape());
            // Small, light items touched by the arm need CCD so they never tunnel through a table.
            let body = physics.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(pose)
                    .ccd_enabled(true)
                    .angular_damping(0.5)
                    .linear_damping(0.1)
                    .build(),
            );
            let volume = shape.mass_properties(1.0).mass();
            let collider = ColliderBuilder::new(shape)
                .position(local)
                .density(item.mass / volume.max(1e-9))
                .friction(0.9)
                .collision_groups(groups::items())
                .build();
            let collider =
                physics
                    .colliders
                    .insert_with_parent(collider, body, &mut physics.bodies);
            let mesh = scene.item_mesh(items.len());
            let colour = match (item.colour, mesh) {
                (Some(c), _) => c,
                (None, Some(_)) => (1.0, 1.0, 1.0),
                (None, None) => (0.8, 0.8, 0.8),
            };
            visuals.push(Visual {
                collider,
                colour: linear_rgba(colour),
                casts_shadow: true,
                mesh,
            });
            items.push(ItemBody {
                body,
                collider,
                held: None,
            });
        }

        let (arm, arm_visuals) =
            ArmBodies::insert(&scene, &mut physics.bodies, &mut physics.colliders)
                .map_err(WorldError::Robot)?;
        visuals.extend(arm_visuals.into_iter().map(|(collider, colour)| Visual {
            collider,
            colour,
            casts_shadow: true,
            mesh: None,
        }));
        let start = f
            .human
            .work_positions
            .iter()
            .find(|w| w.id == f.human.start)
            .unwrap_or(&f.human.work_positions[0]);
        let (human, human_visuals) = HumanBodies::insert(
            &f.human,
            Vec2::new(start.at.0, start.at.1),
            start.facing_deg.to_radians(),
            &mut physics.bodies,
            &mut physics.colliders,
        );
        visuals.extend(human_visuals.into_iter().map(|(collider, colour)| Visual {
            collider,
            colour,
            casts_shadow: true,
            mesh: None,
        }));

        let mut world = World {
            scene,
            physics,
            items,
            zones,
            arm,
            human,
            visuals,
            steps: 0,
            robot_run: None,
            human_run: None,
            gaze_point: None,
        };
        world.arm.update(0.0, 0.0, &mut world.physics.bodies);
        // Colliders follow their bodies only during a step; bodies placed after their colliders
        // were attached (the human) must push their poses now, or a still frame of t = 0 would
        // draw them at the origin.
        world
            .physics
            .bodies
            .propagate_modified_body_positions_to_colliders(&mut world.physics.colliders);
        Ok(world)
    }

    /// Seconds per step.
    pub fn dt(&self) -> f32 {
        self.physics.integration_parameters.dt
    }

    /// Simulated time since the start, seconds (exact multiple of the step).
    pub fn time(&self) -> f64 {
        self.steps as f64 / self.scene.file.timing.physics_hz as f64
    }

    /// Starts a robot macro action, replacing any running one.
    ///
    /// Hazard: a replaced action is abandoned where it is (an item it held stays held).
    pub fn start_robot(&mut self, action: RobotAction) {
        self.robot_run = Some(RobotRun::plan(self, action));
    }

    /// Starts a human macro action, replacing any running one.
    pub fn start_human(&mut self, action: HumanAction) {
        self.human_run = Some(HumanRun::start(self, action));
    }

    /// The robot's current macro action and its status (`None` when idle).
    pub fn robot_status(&self) -> Option<(&RobotAction, &ActionStatus)> {
        self.robot_run.as_ref().map(|r| (&r.action, &r.status))
    }

    pub fn human_status(&self) -> Option<(&HumanAction, &ActionStatus)> {
        self.human_run.as_ref().map(|r| (&r.action, &r.status))
    }

    /// One fixed physics step: advance both agents' actions, pose the kinematic bodies,
    /// step Rapier.
    pub fn step(&mut self) {
        self.step_inner(None);
    }

    /// [`World::step`], adding the wall time of the whole step and of Rapier's own step to
    /// `profile` (the benchmark's way to measure what this layer costs over bare Rapier).
    pub fn step_profiled(&mut self, profile: &mut StepProfile) {
        let start = std::time::Instant::now();
        self.step_inner(Some(profile));
        profile.total += start.elapsed();
        profile.steps += 1;
    }

    fn step_inner(&mut self, profile: Option<&mut StepProfile>) {
        let dt = self.dt();
        if let Some(mut run) = self.robot_run.take() {
            run.tick(self, dt);
            self.robot_run = Some(run);
        }
        if let Some(mut run) = self.human_run.take() {
            run.tick(self, dt);
            self.human_run = Some(run);
        }
        let finger_speed = self.scene.file.robot.finger_speed;
        self.arm.update(dt, finger_speed, &mut self.physics.bodies);
        self.update_gaze(dt);
        self.human.place(&mut self.physics.bodies, false);
        match profile {
            Some(p) => {
                let start = std::time::Instant::now();
                self.physics.step();
                p.rapier += start.elapsed();
            }
            None => self.physics.step(),
        }
        self.steps += 1;
    }

    /// Steps until both agents' actions are done or `max_seconds` pass; returns the steps taken.
    pub fn run_until_idle(&mut self, max_seconds: f32) -> u64 {
        let limit = (max_seconds / self.dt()).ceil() as u64;
        let mut n = 0;
        while n < limit {
            let robot_busy = self.robot_run.as_ref().is_some_and(|r| !r.status.is_done());
            let human_busy = self.human_run.as_ref().is_some_and(|r| !r.status.is_done());
            if !robot_busy && !human_busy {
                break;
            }
            self.step();
            n += 1;
        }
        n
    }

    /// World pose of an item's body.
    pub fn item_pose(&self, item: usize) -> Pose3 {
        self.items
            .get(item)
            .and_then(|i| self.physics.bodies.get(i.body))
            .map(|b| *b.position())
            .unwrap_or(Pose3::IDENTITY)
    }

    /// Yaw of an item about +Z.
    pub fn item_yaw(&self, item: usize) -> f32 {
        let x = self.item_pose(item).rotation * Vec3::X;
        crate::math::atan2_f32(x.y, x.x)
    }

    /// Attaches an item to a holder with a fixed joint at their current relative pose.
    pub(super) fn attach(&mut self, item: usize, holder: Holder) {
        let holder_body = match holder {
            Holder::Gripper => self.arm.hand_body,
            Holder::Hand(side) => self.human.hands[side as usize],
        };
        let Some(item_body) = self.items.get(item).map(|i| i.body) else {
            return;
        };
        let (Some(h), Some(b)) = (
            self.physics.bodies.get(holder_body),
            self.physics.bodies.get(item_body),
        ) else {
            return;
        };
        // Use the holder's *next* pose: kinematic bodies move there during this step.
        let frame = h.next_position().inverse() * *b.position();
        let joint = FixedJointBuilder::new()
            .local_frame1(frame)
            .local_frame2(Pose3::IDENTITY)
            .contacts_enabled(false);
        let handle = self
            .physics
            .impulse_joints
            .insert(holder_body, item_body, joint, true);
        if let Some(old) = self.items[item].held.replace((holder, handle)) {
            self.physics.impulse_joints.remove(old.1, true);
        }
    }

    /// Releases an item from whoever holds it.
    pub(super) fn detach(&mut self, item: usize) {
        if let Some((_, joint)) = self.items.get_mut(item).and_then(|i| i.held.take()) {
            self.physics.impulse_joints.remove(joint, true);
        }
    }

    /// Where the human holds out its hand at a hand-over, and with which hand: at chest
    /// height in front of it, towards the robot, as it stands at the work position nearest
    /// the shared area (where it goes to take an item from the robot).
    pub fn handover_hand(&self) -> (Side, Vec3) {
        let f = &self.scene.file;
        let shared = self
            .scene
            .area_of(crate::scene::Owner::Shared, crate::scene::Role::Resource)
            .and_then(|a| self.zones.get(a))
            .map_or(Vec3::ZERO, |z| z.frame.translation);
        let flat = Vec2::new(shared.x, shared.y);
        let spot = f
            .human
            .work_positions
            .iter()
            .map(|w| (Vec2::new(w.at.0, w.at.1), w.facing_deg.to_radians()))
            .min_by(|a, b| a.0.distance(flat).total_cmp(&b.0.distance(flat)))
            .unwrap_or((self.human.pose.position, self.human.pose.facing));
        super::human::handover_hand(&f.human, spot.0, spot.1, self.arm.model.base.translation)
    }

    /// The hand-over point: where the robot holds an item out (its tool point), just above
    /// the human's held-out hand ([`World::handover_hand`]), so that the exchange happens at
    /// chest height where the human's hand is.
    pub fn handover_point(&self) -> Vec3 {
        self.handover_hand().1 + Vec3::Z * HANDOVER_HAND_BELOW_TOOL
    }

    /// Where the robot points when it gestures a request: above the shared area, towards
    /// the human's side.
    pub fn gesture_point(&self) -> Vec3 {
        let shared = self
            .scene
            .area_of(crate::scene::Owner::Shared, crate::scene::Role::Resource)
            .unwrap_or(0);
        let zone = self.zones[shared];
        zone.frame.translation + Vec3::new(0.0, 0.0, 0.28) + Vec3::Y * (zone.half_size.y * 0.6)
    }

    /// Moves a held item within its holder's grasp: the grasp joint's offset (item centre
    /// minus holder frame, in the holder's axes) becomes `offset`; the joint pulls the item
    /// there over the next steps. For the human's hand (which never rotates) the axes are
    /// the world's.
    pub(super) fn set_grip_offset(&mut self, item: usize, offset: Vec3) {
        let Some((_, joint)) = self.items.get(item).and_then(|i| i.held) else {
            return;
        };
        if let Some(j) = self.physics.impulse_joints.get_mut(joint, true) {
            let rotation = j.data.local_frame1.rotation;
            j.data.set_local_frame1(Pose3::from_parts(offset, rotation));
        }
    }

    /// The human's reach under way that an arm motion must keep clear of (none while the
    /// reach holds back for the arm).
    pub fn human_active_reach(&self) -> Option<(Side, Vec3)> {
        self.human_run
            .as_ref()
            .filter(|r| !r.status.is_done())
            .and_then(|r| r.active_reach())
    }

    fn update_gaze(&mut self, dt: f32) {
        let Some(target) = self.gaze_point else {
            return;
        };
        let eyes = self.human.eyes();
        let d = target - eyes;
        let flat = Vec2::new(d.x, d.y);
        let spec = &self.scene.file.human;
        let desired_world_yaw = crate::math::atan2_f32(flat.y, flat.x);
        let desired_pitch = crate::math::atan2_f32(-d.z, flat.length().max(1e-4));
        let max_head = spec.head.max_yaw_deg.to_radians();
        let rate = spec.head.turn_speed_deg.to_radians() * dt;
        let body_rate = spec.turn_speed_deg.to_radians() * dt;
        let mut rel = super::trajectory::wrap_angle(desired_world_yaw - self.human.pose.facing);
        // Beyond the head's range, the body turns (only while standing still and not reaching).
        let walking = self.human_run.as_ref().is_some_and(|r| r.is_walking());
        if rel.abs() > max_head && !walking {
            let turn = (rel - rel.signum() * max_head).clamp(-body_rate, body_rate);
            self.human.pose.facing += turn;
            rel -= turn;
        }
        let rel = rel.clamp(-max_head, max_head);
        let pose = &mut self.human.pose;
        pose.head_yaw += (rel - pose.head_yaw).clamp(-rate, rate);
        pose.head_pitch += (desired_pitch.clamp(-0.6, 1.1) - pose.head_pitch).clamp(-rate, rate);
    }

    /// Points the human's gaze at a world point (the head turns there over the next steps).
    pub fn look_at_point(&mut self, point: Vec3) {
        self.gaze_point = Some(point);
    }

    /// Rotation helper: a quaternion turning +X to face `yaw`.
    pub fn yaw_rotation(yaw: f32) -> Quat {
        Quat::from_rotation_z(yaw)
    }
}
