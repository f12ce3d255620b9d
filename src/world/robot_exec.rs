//! Executing robot macro actions: each action is planned, when it starts, into a queue of
//! primitive steps (timed arm motions, finger moves, grasp and release) run one after another.

use std::collections::VecDeque;

use glam::{Vec2, Vec3};

use crate::scene::geometry::{item_grasp_width, item_grasp_yaw, item_half_height};
use crate::scene::{Owner, Role};

use super::actions::{ActionFailure, ActionStatus, RobotAction};
use super::placement::{free_spot, free_spots};
use super::trajectory::{MotionLimits, Trajectory};
use super::world::{Holder, World};

/// Longest any robot action may take, seconds.
const ROBOT_TIMEOUT: f32 = 40.0;
/// How long an offer waits for the human's hand before the item is put down on the shared
/// table.
pub const OFFER_WAIT: f32 = 12.0;
/// Greatest distance between tool and item centre for a grasp to hold, metres.
const GRASP_TOLERANCE: f32 = 0.03;

#[derive(Clone, Debug)]
enum Step {
    /// A timed arm motion; a guarded one waits to start while its path comes into the
    /// human's clearance zone (see [`World::arm_path_blocked`]).
    Motion {
        trajectory: Trajectory,
        guarded: bool,
    },
    Fingers(f32),
    Grasp(usize),
    Release(usize),
    AwaitHumanHolds {
        item: usize,
        waited: f32,
    },
    Pause(f32),
}

impl Step {
    /// A motion that waits for the human's hand to leave its path.
    fn guarded(trajectory: Trajectory) -> Self {
        Step::Motion {
            trajectory,
            guarded: true,
        }
    }

    /// A motion that goes regardless: those of a hand-over, which end at the human's hand.
    fn free(trajectory: Trajectory) -> Self {
        Step::Motion {
            trajectory,
            guarded: false,
        }
    }
}

/// How far above the hand-over point the arm comes before lowering the item into the
/// human's hand, metres.
const HANDOVER_DROP: f32 = 0.10;

/// A robot action in progress.
#[derive(Clone, Debug)]
pub struct RobotRun {
    pub action: RobotAction,
    pub status: ActionStatus,
    steps: VecDeque<Step>,
    started: bool,
    elapsed: f32,
}

impl RobotRun {
    fn failed(action: RobotAction, failure: ActionFailure) -> Self {
        Self {
            action,
            status: ActionStatus::Failed(failure),
            steps: VecDeque::new(),
            started: false,
            elapsed: 0.0,
        }
    }

    /// Plans `action` against the world as it is now.
    pub fn plan(world: &World, action: RobotAction) -> Self {
        match plan_steps(world, &action) {
            Ok(steps) => Self {
                action,
                status: ActionStatus::Running,
                steps,
                started: false,
                elapsed: 0.0,
            },
            Err(failure) => Self::failed(action, failure),
        }
    }

    /// Advances the current step; moves to the next when it is done.
    pub fn tick(&mut self, world: &mut World, dt: f32) {
        if self.status.is_done() {
            return;
        }
        self.elapsed += dt;
        if self.elapsed > ROBOT_TIMEOUT {
            self.status = ActionStatus::Failed(ActionFailure::TimedOut);
            world.arm.motion = None;
            return;
        }
        loop {
            let Some(step) = self.steps.front_mut() else {
                self.status = ActionStatus::Succeeded;
                return;
            };
            let first_tick = !self.started;
            self.started = true;
            let mut put_down = None;
            let done = match step {
                Step::Motion {
                    trajectory,
                    guarded,
                } => {
                    if first_tick && *guarded && world.arm_path_blocked(trajectory) {
                        // The human's hand is where the arm would go: wait for it.
                        self.started = false;
                        return;
                    }
                    if first_tick {
                        world.arm.motion = Some((std::mem::take(trajectory), 0.0));
                        false
                    } else {
                        world.arm.motion.is_none()
                    }
                }
                Step::Fingers(target) => {
                    world.arm.finger_target = *target;
                    world.arm.is_idle()
                }
                Step::Grasp(item) => {
                    let item = *item;
                    let tool = world.arm.tool_pose().translation;
                    let centre = world.item_pose(item).translation;
                    if tool.distance(centre)
                        > GRASP_TOLERANCE + item_half_height(&world.scene.file.items[item].shape())
                    {
                        self.status = ActionStatus::Failed(ActionFailure::Dropped);
                        return;
                    }
                    world.attach(item, Holder::Gripper);
                    true
                }
                Step::Release(item) => {
                    world.detach(*item);
                    true
                }
                Step::AwaitHumanHolds { item, waited } => {
                    *waited += dt;
                    let held_by_human =
                        matches!(world.items[*item].held, Some((Holder::Hand(_), _)));
                    if held_by_human {
                        true
                    } else if *waited > OFFER_WAIT {
                        put_down = Some(*item);
                        false
                    } else {
                        false
                    }
                }
                Step::Pause(left) => {
                    *left -= dt;
                    *left <= 0.0
                }
            };
            if let Some(item) = put_down {
                // Nobody took the offer: put the item down on the shared table, where the
                // human can still take it (the task model's consequence of an untaken offer).
                match plan_steps(world, &RobotAction::PlaceInShared { item }) {
                    Ok(steps) => {
                        self.steps = steps;
                        self.started = false;
                        continue;
                    }
                    Err(failure) => {
                        self.status = ActionStatus::Failed(failure);
                        return;
                    }
                }
            }
            if !done {
                return;
            }
            // A grasp must still hold once the arm has moved: check after each motion.
            if let Some(Step::Motion { .. }) = self.steps.front() {
                if let Some(item) = world
                    .items
                    .iter()
                    .position(|i| matches!(i.held, Some((Holder::Gripper, _))))
                {
                    let tool = world.arm.tool_pose().translation;
                    if tool.distance(world.item_pose(item).translation) > 0.08 {
                        world.detach(item);
                        self.status = ActionStatus::Failed(ActionFailure::Dropped);
                        return;
                    }
                }
            }
            self.steps.pop_front();
            self.started = false;
        }
    }
}

fn limits(world: &World) -> MotionLimits {
    let r = &world.scene.file.robot;
    MotionLimits {
        joint_speed: r.joint_speed,
        joint_accel: r.joint_accel,
        tool_speed: r.tool_speed,
    }
}

/// Height of the surface below a point (the top of the table under it, else the floor).
fn surface_below(world: &World, p: Vec3) -> f32 {
    world
        .scene
        .file
        .tables
        .iter()
        .filter(|t| {
            let local = crate::scene::geometry::table_frame(t).inverse_transform_point(p);
            local.x.abs() <= t.size.0 * 0.5 && local.y.abs() <= t.size.1 * 0.5
        })
        .map(|t| t.size.2)
        .fold(0.0f32, f32::max)
}

/// Where an item can go in an area: a free spot computed from where items physically are.
/// How much of its reach the human must have to spare at a spot the robot puts an item
/// down for it.
pub const HUMAN_REACH_MARGIN_M: f32 = 0.03;

pub fn place_point(world: &World, area: usize, item: usize) -> Option<(Vec3, f32)> {
    let zone = world.zones.get(area)?;
    let footprint = world.item_footprint(area, item);
    let occupied = world.occupied_footprints(area, item);
    // Prefer the middle of the area: spots right next to the base are too close for a
    // top-down grasp (the elbow cannot fold that far).
    let to_world = |spot: Vec2| zone.frame.transform_point(Vec3::new(spot.x, spot.y, 0.0));
    let shared = world
        .scene
        .file
        .areas
        .get(area)
        .is_some_and(|a| a.owner == Owner::Shared);
    if !shared {
        let spot = free_spot(zone.half_size, footprint, &occupied, Vec2::ZERO)?;
        return Some((to_world(spot), 0.0));
    }
    // Regression: the robot put a screwdriver down for the human at the shared area's edge
    // nearest itself, beyond the human's reach; the human, told it was there, failed to take
    // it at every step for the rest of the video. A shared area is shared only where both
    // reach (the rule the scene validator applies to its starting items).
    // Regression (issue 15): a hex key put down at the limit of the human's reach (0.90 m
    // of 0.90) could not be taken from where the human actually stood; it stood before it
    // for 26 s. The human must reach the spot with 3 cm to spare (the item lies lower than the
    // probe, and the human stands where its walk ended).
    let human = &world.scene.file.human;
    free_spots(zone.half_size, footprint, &occupied, Vec2::ZERO)
        .map(to_world)
        .find(|p| {
            let probe = *p + Vec3::Z * 0.03;
            crate::scene::human_can_reach_within(human, probe, HUMAN_REACH_MARGIN_M)
                && world.arm.model.can_reach_top_down(probe)
        })
        .map(|p| (p, 0.0))
}

fn plan_steps(world: &World, action: &RobotAction) -> Result<VecDeque<Step>, ActionFailure> {
    let arm = &world.arm.model;
    let lim = limits(world);
    let approach = world.scene.file.robot.approach_height;
    let mut steps = VecDeque::new();
    let q_now = world.arm.q.clone();
    let yaw_now = arm.tool_yaw(&q_now);
    let unreachable = |_| ActionFailure::Unreachable;

    let pick_place = |item: usize,
                      steps: &mut VecDeque<Step>,
                      destination: Option<usize>|
     -> Result<(), ActionFailure> {
        let spec = world
            .scene
            .file
            .items
            .get(item)
            .ok_or_else(|| ActionFailure::Invalid(format!("no item {item}")))?;
        let held_by = world.items[item].held.map(|h| h.0);
        if matches!(held_by, Some(Holder::Hand(_))) {
            return Err(ActionFailure::Invalid("the human holds that item".into()));
        }
        let half_h = item_half_height(&spec.shape());
        let grasp_half_width = item_grasp_width(&spec.shape()) * 0.5;
        let mut q = q_now.clone();
        let mut yaw = yaw_now;
        let mut tool = arm.tool_pose(&q).translation;
        if held_by.is_none() {
            let pose = world.item_pose(item);
            let p = pose.translation;
            let surface = surface_below(world, p);
            let grasp_yaw = world.item_yaw(item) + item_grasp_yaw(&spec.shape());
            // Choose the grasp yaw (or its half-turn twin) nearer the current wrist roll.
            let seed = arm.seed_towards(p);
            let above = Vec3::new(p.x, p.y, surface + approach + 2.0 * half_h);
            let q_above = arm
                .solve_top_down(above, grasp_yaw, &seed)
                .ok_or(ActionFailure::Unreachable)?;
            let grasp_yaw = arm.tool_yaw(&q_above);
            let grasp_z = p.z.max(surface + 0.018);
            steps.push_back(Step::Fingers(grasp_half_width + 0.018));
            let mut t = Trajectory::default();
            let lift = Vec3::new(
                tool.x,
                tool.y,
                tool.z.max(surface_below(world, tool) + approach),
            );
            q = t
                .push_line(arm, &q, yaw, lift, yaw, &lim)
                .map_err(unreachable)?;
            q = t.push_joint_move(arm, &q, &q_above, &lim);
            steps.push_back(Step::guarded(t));
            let mut down = Trajectory::default();
            q = down
                .push_line(
                    arm,
                    &q,
                    grasp_yaw,
                    Vec3::new(p.x, p.y, grasp_z),
                    grasp_yaw,
                    &lim,
                )
                .map_err(unreachable)?;
            steps.push_back(Step::guarded(down));
            steps.push_back(Step::Fingers((grasp_half_width - 0.002).max(0.0)));
            steps.push_back(Step::Grasp(item));
            yaw = grasp_yaw;
            tool = Vec3::new(p.x, p.y, grasp_z);
        }
        // Lift.
        let mut up = Trajectory::default();
        let lifted = Vec3::new(
            tool.x,
            tool.y,
            surface_below(world, tool) + approach + 2.0 * half_h,
        );
        q = up
            .push_line(arm, &q, yaw, lifted, yaw, &lim)
            .map_err(unreachable)?;
        steps.push_back(Step::guarded(up));
        let Some(area) = destination else {
            // An offer: carry it above the hand-over point, lower it straight down into the
            // human's held-out hand (at chest height, below the hand-over point) and wait
            // for the hand to take it; then open and go back up and home.
            let mut t = Trajectory::default();
            let handover = world.handover_point();
            let above_hand = handover + Vec3::Z * HANDOVER_DROP;
            let q_above = arm
                .solve_top_down(above_hand, yaw, &q)
                .ok_or(ActionFailure::Unreachable)?;
            let yaw_above = arm.tool_yaw(&q_above);
            q = t.push_joint_move(arm, &q, &q_above, &lim);
            let q_hand = t
                .push_line(arm, &q, yaw_above, handover, yaw_above, &lim)
                .map_err(unreachable)?;
            steps.push_back(Step::free(t));
            steps.push_back(Step::AwaitHumanHolds { item, waited: 0.0 });
            steps.push_back(Step::Fingers(grasp_half_width + 0.018));
            let mut back = Trajectory::default();
            let q_up = back
                .push_line(arm, &q_hand, yaw_above, above_hand, yaw_above, &lim)
                .map_err(unreachable)?;
            back.push_joint_move(arm, &q_up, &arm.home, &lim);
            steps.push_back(Step::free(back));
            return Ok(());
        };
        let (spot, _) = place_point(world, area, item).ok_or(ActionFailure::Blocked)?;
        let surface = spot.z;
        let above = Vec3::new(spot.x, spot.y, surface + approach + 2.0 * half_h);
        let q_above = arm
            .solve_top_down(above, yaw, &q)
            .ok_or(ActionFailure::Unreachable)?;
        let yaw_above = arm.tool_yaw(&q_above);
        let mut t = Trajectory::default();
        q = t.push_joint_move(arm, &q, &q_above, &lim);
        steps.push_back(Step::guarded(t));
        let mut down = Trajectory::default();
        let place_z = (surface + half_h + 0.004).max(surface + 0.018);
        q = down
            .push_line(
                arm,
                &q,
                yaw_above,
                Vec3::new(spot.x, spot.y, place_z),
                yaw_above,
                &lim,
            )
            .map_err(unreachable)?;
        steps.push_back(Step::guarded(down));
        steps.push_back(Step::Release(item));
        steps.push_back(Step::Fingers(grasp_half_width + 0.018));
        let mut retreat = Trajectory::default();
        q = retreat
            .push_line(arm, &q, yaw_above, above, yaw_above, &lim)
            .map_err(unreachable)?;
        retreat.push_joint_move(arm, &q, &arm.home, &lim);
        steps.push_back(Step::guarded(retreat));
        Ok(())
    };

    match *action {
        RobotAction::PlaceInKit { item } => {
            let area = world
                .scene
                .area_of(Owner::Robot, Role::Kit)
                .ok_or(ActionFailure::Invalid("no robot kit area".into()))?;
            pick_place(item, &mut steps, Some(area))?;
        }
        RobotAction::PlaceInShared { item } => {
            let area = world
                .scene
                .area_of(Owner::Shared, Role::Resource)
                .ok_or(ActionFailure::Invalid("no shared area".into()))?;
            pick_place(item, &mut steps, Some(area))?;
        }
        RobotAction::Offer { item } => pick_place(item, &mut steps, None)?,
        RobotAction::GestureRequest => {
            // Reach towards the human's side and beckon twice.
            let target = world.gesture_point() + Vec3::new(0.0, 0.0, 0.05);
            let seed = arm.seed_towards(target);
            let q_point = arm
                .solve_top_down(target, 0.0, &seed)
                .ok_or(ActionFailure::Unreachable)?;
            let mut t = Trajectory::default();
            let mut q = t.push_joint_move(arm, &q_now, &q_point, &lim);
            for _ in 0..2 {
                let mut nod = q.clone();
                if let Some(&wrist) = arm.arm_variables.get(3) {
                    nod[wrist] -= 0.45;
                }
                q = t.push_joint_move(arm, &q, &nod, &lim);
                q = t.push_joint_move(arm, &q, &q_point, &lim);
            }
            t.push_joint_move(arm, &q, &arm.home, &lim);
            steps.push_back(Step::guarded(t));
        }
        RobotAction::Wait { seconds } => steps.push_back(Step::Pause(seconds.max(0.0))),
        RobotAction::Home => {
            let mut t = Trajectory::default();
            let tool = world.arm.tool_pose().translation;
            let lift = Vec3::new(
                tool.x,
                tool.y,
                tool.z.max(surface_below(world, tool) + approach),
            );
            let q = t
                .push_line(arm, &q_now, yaw_now, lift, yaw_now, &lim)
                .map_err(unreachable)?;
            t.push_joint_move(arm, &q, &arm.home, &lim);
            steps.push_back(Step::guarded(t));
        }
    }
    Ok(steps)
}
