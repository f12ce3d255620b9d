//! Executing the simulated human's macro actions: walking, looking, reaching, grasping and
//! placing, each as a short queue of primitive steps.

use std::collections::VecDeque;

use glam::{Vec2, Vec3};

use crate::scene::geometry::item_half_height;
use crate::scene::{Owner, Role};

use super::actions::{ActionFailure, ActionStatus, GazeTarget, HumanAction};
use super::human::Side;
use super::placement::free_spots;
use super::world::{Holder, World};

const HUMAN_TIMEOUT: f32 = 40.0;
/// Distance within which the hand closes on an item, metres.
const HAND_GRASP: f32 = 0.05;

#[derive(Clone, Debug)]
enum Step {
    Walk {
        to: Vec2,
        facing: f32,
    },
    Look(Vec3),
    /// Move a hand in a straight line with a smooth profile.
    Hand {
        side: Side,
        to: Vec3,
        from: Option<Vec3>,
        t: f32,
        duration: f32,
    },
    /// Move the hand to follow the item (for a hand-over, where the item is held out).
    Grasp {
        side: Side,
        item: usize,
    },
    Release {
        item: usize,
    },
    AwaitOffer {
        waited: f32,
    },
    Pause(f32),
}

impl Step {
    /// A smooth hand move to `to`, starting wherever the hand is when the step begins.
    fn hand(side: Side, to: Vec3) -> Self {
        Step::Hand {
            side,
            to,
            from: None,
            t: 0.0,
            duration: 0.0,
        }
    }
}

/// A human action in progress.
#[derive(Clone, Debug)]
pub struct HumanRun {
    pub action: HumanAction,
    pub status: ActionStatus,
    steps: VecDeque<Step>,
    elapsed: f32,
}

impl HumanRun {
    pub fn start(world: &mut World, action: HumanAction) -> Self {
        match plan(world, &action) {
            Ok(steps) => Self {
                action,
                status: ActionStatus::Running,
                steps,
                elapsed: 0.0,
            },
            Err(f) => Self {
                action,
                status: ActionStatus::Failed(f),
                steps: VecDeque::new(),
                elapsed: 0.0,
            },
        }
    }

    pub fn is_walking(&self) -> bool {
        matches!(self.steps.front(), Some(Step::Walk { .. }))
    }

    pub fn tick(&mut self, world: &mut World, dt: f32) {
        if self.status.is_done() {
            return;
        }
        self.elapsed += dt;
        if self.elapsed > HUMAN_TIMEOUT {
            self.status = ActionStatus::Failed(ActionFailure::TimedOut);
            return;
        }
        while let Some(step) = self.steps.front_mut() {
            let done = match step {
                Step::Walk { to, facing } => walk(world, *to, *facing, dt),
                Step::Look(point) => {
                    world.look_at_point(*point);
                    let gaze = world.human.gaze();
                    let want = (*point - world.human.eyes()).normalize_or(gaze);
                    gaze.dot(want) > 0.99
                }
                Step::Hand {
                    side,
                    to,
                    from,
                    t,
                    duration,
                } => {
                    let i = *side as usize;
                    let start = *from.get_or_insert(world.human.pose.hands[i]);
                    if *duration <= 0.0 {
                        *duration = (start.distance(*to) / world.scene.file.human.hand_speed
                            * 1.875)
                            .max(0.2);
                    }
                    *t += dt;
                    let tau = (*t / *duration).clamp(0.0, 1.0);
                    let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
                    let hand = start.lerp(*to, s);
                    let lean = world.human.lean_for(*side, hand);
                    world.human.pose.hands[i] = hand;
                    world.human.pose.lean = lean;
                    tau >= 1.0
                }
                Step::Grasp { side, item } => {
                    let hand = world.human.pose.hands[*side as usize];
                    if hand.distance(world.item_pose(*item).translation)
                        > HAND_GRASP + item_half_height(&world.scene.file.items[*item].shape())
                    {
                        self.status = ActionStatus::Failed(ActionFailure::Dropped);
                        return;
                    }
                    world.attach(*item, Holder::Hand(*side));
                    true
                }
                Step::Release { item } => {
                    world.detach(*item);
                    true
                }
                Step::AwaitOffer { waited } => {
                    *waited += dt;
                    let offered = offered_item(world);
                    if offered.is_some() {
                        // Replace this wait by the reach for the offered item.
                        let item = offered.unwrap_or(0);
                        let side = nearest_side(world, world.item_pose(item).translation);
                        let target = world.item_pose(item).translation;
                        self.steps.pop_front();
                        let back = carry_point(world, side);
                        self.steps.push_front(Step::hand(side, back));
                        self.steps.push_front(Step::Grasp { side, item });
                        self.steps.push_front(Step::hand(side, target));
                        self.steps.push_front(Step::Look(target));
                        continue;
                    }
                    if *waited > 15.0 {
                        self.status = ActionStatus::Failed(ActionFailure::TimedOut);
                        return;
                    }
                    false
                }
                Step::Pause(left) => {
                    *left -= dt;
                    *left <= 0.0
                }
            };
            if !done {
                return;
            }
            self.steps.pop_front();
        }
        self.status = ActionStatus::Succeeded;
    }
}

/// The item the robot holds out near the hand-over point, if any.
pub fn offered_item(world: &World) -> Option<usize> {
    let handover = world.handover_point();
    world
        .items
        .iter()
        .position(|i| matches!(i.held, Some((Holder::Gripper, _))))
        .filter(|&item| {
            world.item_pose(item).translation.distance(handover) < 0.06
                && world.arm.motion.is_none()
        })
}

fn walk(world: &mut World, to: Vec2, facing: f32, dt: f32) -> bool {
    let spec = &world.scene.file.human;
    let pose = &mut world.human.pose;
    let d = to - pose.position;
    let turn_rate = spec.turn_speed_deg.to_radians() * dt;
    if d.length() > 1e-3 {
        // Turn towards the way, then walk; the head looks where it goes.
        let heading = crate::math::atan2_f32(d.y, d.x);
        let err = super::trajectory::wrap_angle(heading - pose.facing);
        pose.facing += err.clamp(-turn_rate, turn_rate);
        if err.abs() < 0.5 {
            let step = (spec.walk_speed * dt).min(d.length());
            pose.position += d.normalize() * step;
        }
        let rest = [
            world.human.rest_hand(Side::Left),
            world.human.rest_hand(Side::Right),
        ];
        for (i, hand) in rest.into_iter().enumerate() {
            if !world
                .items
                .iter()
                .any(|it| matches!(it.held, Some((Holder::Hand(s), _)) if s as usize == i))
            {
                world.human.pose.hands[i] = hand;
            }
        }
        false
    } else {
        let err = super::trajectory::wrap_angle(facing - pose.facing);
        pose.facing += err.clamp(-turn_rate, turn_rate);
        err.abs() < 1e-3
    }
}

fn nearest_side(world: &World, point: Vec3) -> Side {
    let l = world.human.shoulder(Side::Left).distance(point);
    let r = world.human.shoulder(Side::Right).distance(point);
    if l <= r { Side::Left } else { Side::Right }
}

/// Where a hand holds a carried item: in front of the body at waist height.
fn carry_point(world: &World, side: Side) -> Vec3 {
    let f = world.human.pose.facing;
    let (sin_f, cos_f) = crate::math::sin_cos_f32(f);
    let forward = Vec3::new(cos_f, sin_f, 0.0);
    let left = Vec3::new(-sin_f, cos_f, 0.0);
    let lateral = if side == Side::Left { 0.12 } else { -0.12 };
    let p = world.human.pose.position;
    Vec3::new(p.x, p.y, 1.05) + forward * 0.32 + left * lateral
}

fn held_item(world: &World) -> Option<(usize, Side)> {
    world
        .items
        .iter()
        .enumerate()
        .find_map(|(i, it)| match it.held {
            Some((Holder::Hand(side), _)) => Some((i, side)),
            _ => None,
        })
}

fn place_steps(
    world: &World,
    area: usize,
    steps: &mut VecDeque<Step>,
) -> Result<(), ActionFailure> {
    let (item, side) =
        held_item(world).ok_or(ActionFailure::Invalid("the human holds nothing".into()))?;
    let zone = world
        .zones
        .get(area)
        .copied()
        .ok_or(ActionFailure::Invalid(format!("no area {area}")))?;
    let spec = &world.scene.file.items[item];
    let footprint = world.item_footprint(area, item);
    let occupied = world.occupied_footprints(area, item);
    let shoulder = zone
        .frame
        .inverse_transform_point(world.human.shoulder(side));
    // The free spot nearest the shoulder that the hand reaches: a long item (a wrench) put
    // down in the middle of the shared area, or beside the items already there, can lie
    // beyond the human's reach from its work position.
    let prefer = Vec2::new(shoulder.x, shoulder.y).clamp(-zone.half_size, zone.half_size);
    let mut point = free_spots(zone.half_size, footprint, &occupied, prefer)
        .map(|spot| zone.frame.transform_point(Vec3::new(spot.x, spot.y, 0.0)))
        .find(|p| world.human.can_reach(side, *p))
        .ok_or(ActionFailure::Unreachable)?;
    // The hand holds the item where it grasped it; put the item's centre just above the spot.
    let hand = world.human.pose.hands[side as usize];
    let offset = hand - world.item_pose(item).translation;
    point += Vec3::Z * (item_half_height(&spec.shape()) + 0.004) + offset;
    steps.push_back(Step::Look(point));
    steps.push_back(Step::hand(side, point + Vec3::Z * 0.12));
    steps.push_back(Step::hand(side, point));
    steps.push_back(Step::Release { item });
    steps.push_back(Step::hand(side, world.human.rest_hand(side)));
    Ok(())
}

fn plan(world: &mut World, action: &HumanAction) -> Result<VecDeque<Step>, ActionFailure> {
    let mut steps = VecDeque::new();
    match action {
        HumanAction::WalkTo { position } => {
            let w = world.scene.file.human.work_positions.get(*position).ok_or(
                ActionFailure::Invalid(format!("no work position {position}")),
            )?;
            let to = Vec2::new(w.at.0, w.at.1);
            steps.push_back(Step::Walk {
                to,
                facing: w.facing_deg.to_radians(),
            });
        }
        HumanAction::LookAt { target } => {
            let point = match target {
                GazeTarget::Item(i) => world.item_pose(*i).translation,
                GazeTarget::Area(a) => world
                    .zones
                    .get(*a)
                    .map(|z| z.frame.translation)
                    .ok_or(ActionFailure::Invalid(format!("no area {a}")))?,
                GazeTarget::Robot => world.arm.tool_pose().translation,
                GazeTarget::Point(p) => Vec3::from(*p),
            };
            steps.push_back(Step::Look(point));
        }
        HumanAction::Take { item } => {
            let spec = world
                .scene
                .file
                .items
                .get(*item)
                .ok_or(ActionFailure::Invalid(format!("no item {item}")))?;
            if world.items[*item].held.is_some() {
                return Err(ActionFailure::Invalid(format!(
                    "item {} is already held",
                    spec.id
                )));
            }
            if held_item(world).is_some() {
                return Err(ActionFailure::Invalid(
                    "the human already holds an item".into(),
                ));
            }
            let target = world.item_pose(*item).translation;
            let side = nearest_side(world, target);
            if !world.human.can_reach(side, target) {
                return Err(ActionFailure::Unreachable);
            }
            let grip = target + Vec3::Z * (item_half_height(&spec.shape()) * 0.5);
            steps.push_back(Step::Look(target));
            steps.push_back(Step::hand(side, grip + Vec3::Z * 0.12));
            steps.push_back(Step::hand(side, grip));
            steps.push_back(Step::Grasp { side, item: *item });
            steps.push_back(Step::hand(side, grip + Vec3::Z * 0.12));
            steps.push_back(Step::hand(side, carry_point(world, side)));
        }
        HumanAction::PlaceInKit => {
            let area = world
                .scene
                .area_of(Owner::Human, Role::Kit)
                .ok_or(ActionFailure::Invalid("no human kit area".into()))?;
            place_steps(world, area, &mut steps)?;
        }
        HumanAction::PlaceIn { area } => place_steps(world, *area, &mut steps)?,
        HumanAction::TakeFromRobot => {
            if held_item(world).is_some() {
                return Err(ActionFailure::Invalid(
                    "the human already holds an item".into(),
                ));
            }
            steps.push_back(Step::Look(world.handover_point()));
            steps.push_back(Step::AwaitOffer { waited: 0.0 });
        }
        HumanAction::Wait { seconds } => steps.push_back(Step::Pause(seconds.max(0.0))),
    }
    Ok(steps)
}
