//! Executing the simulated human's macro actions: walking, looking, reaching, grasping and
//! placing, each as a short queue of primitive steps.

use std::collections::VecDeque;

use glam::{Vec2, Vec3};

use crate::scene::geometry::{item_grasp_width, item_half_height};
use crate::scene::{Owner, Role};

use super::actions::{ActionFailure, ActionStatus, GazeTarget, HumanAction};
use super::human::{HandTarget, Side, side_index};
use super::placement::free_spots;
use super::world::{HANDOVER_HAND_BELOW_TOOL, Holder, World};

const HUMAN_TIMEOUT: f32 = 40.0;
/// Distance within which the hand closes on an item, metres.
const HAND_GRASP: f32 = 0.05;

/// How the hand's grip shifts during a move: the grasp joint's offset (item centre minus
/// hand centre, world axes; the hand body never rotates) goes from where it was when the
/// move began to `to`, with the move's profile. After a hand-over the item sits on the palm
/// below the gripper's fingers; it settles into the ordinary grip on the way back.
#[derive(Clone, Copy, Debug)]
struct Settle {
    item: usize,
    from: Option<Vec3>,
    to: Vec3,
}

#[derive(Clone, Debug)]
enum Step {
    Walk {
        to: Vec2,
        facing: f32,
    },
    Look(Vec3),
    /// Move a hand in a straight line with a smooth profile.
    Hand(HandMove),
    /// Close the hand on an item within `tolerance` of it (beyond: the item was dropped).
    Grasp {
        side: Side,
        item: usize,
        tolerance: f32,
    },
    Release {
        item: usize,
    },
    /// Hold the hand out at the hand-over point until the robot presents an item there.
    AwaitOffer {
        side: Side,
        waited: f32,
    },
    /// After taking an item from the gripper, wait for the fingers to open before pulling
    /// it away.
    AwaitGripperOpen {
        item: usize,
        waited: f32,
    },
    Pause(f32),
}

/// A smooth hand move.
#[derive(Clone, Debug)]
struct HandMove {
    side: Side,
    to: HandTarget,
    /// Where the hand was when the move began.
    from: Option<Vec3>,
    t: f32,
    duration: f32,
    /// A reach that holds back (moves back along its path) while the arm is in its clearance
    /// zone or heading into it.
    yields: bool,
    /// Whether it held back at its last tick.
    held_back: bool,
    settle: Option<Settle>,
}

impl Step {
    /// A smooth move of the hand to `to`, starting wherever the hand is when the step begins;
    /// a reach to a world point yields to the arm.
    fn hand(side: Side, to: HandTarget) -> Self {
        Step::Hand(HandMove {
            side,
            to,
            from: None,
            t: 0.0,
            duration: 0.0,
            yields: matches!(to, HandTarget::At(_)),
            held_back: false,
            settle: None,
        })
    }

    /// A hand move to a world point.
    fn reach(side: Side, to: Vec3) -> Self {
        Self::hand(side, HandTarget::At(to))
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

    /// The world point a hand is reaching for, if a reach is under way and not holding back
    /// for the arm: what an arm motion about to start must keep clear of.
    pub fn active_reach(&self) -> Option<(Side, Vec3)> {
        match self.steps.front() {
            Some(Step::Hand(m)) if m.yields && !m.held_back => match m.to {
                HandTarget::At(p) => Some((m.side, p)),
                _ => None,
            },
            _ => None,
        }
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
                Step::Hand(m) => move_hand(world, m, dt),
                Step::Grasp {
                    side,
                    item,
                    tolerance,
                } => {
                    let hand = world.human.hand(*side);
                    if hand.distance(world.item_pose(*item).translation) > *tolerance {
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
                Step::AwaitOffer { side, waited } => {
                    *waited += dt;
                    if let Some(item) = offered_item(world) {
                        // Replace this wait by taking the item and pulling it back.
                        let side = *side;
                        self.steps.pop_front();
                        for step in take_offered(world, side, item).into_iter().rev() {
                            self.steps.push_front(step);
                        }
                        continue;
                    }
                    if *waited > 15.0 {
                        self.status = ActionStatus::Failed(ActionFailure::TimedOut);
                        return;
                    }
                    false
                }
                Step::AwaitGripperOpen { item, waited } => {
                    *waited += dt;
                    let open = item_grasp_width(&world.scene.file.items[*item].shape()) * 0.5
                        + GRIPPER_OPEN_MARGIN;
                    world.arm.finger_opening() >= open || *waited > 1.5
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

/// How much wider than the item the gripper must open before the human pulls an item it
/// took from it away, metres (the robot opens to 18 mm wider).
const GRIPPER_OPEN_MARGIN: f32 = 0.012;

/// One tick of a hand move; true when the hand has arrived. A yielding reach moves back along
/// its path while the arm is in its way and on again once the arm has left.
fn move_hand(world: &mut World, m: &mut HandMove, dt: f32) -> bool {
    let side = m.side;
    let start = *m.from.get_or_insert(world.human.hand(side));
    let to = match m.to {
        HandTarget::Rest => world.human.rest_hand(side),
        HandTarget::Carry => world.human.carry_hand(side),
        HandTarget::At(p) => p,
    };
    if m.duration <= 0.0 {
        m.duration = (start.distance(to) / world.scene.file.human.hand_speed * 1.875).max(0.2);
    }
    m.held_back = m.yields && world.arm_in_reach_zone(side, to);
    m.t = if m.held_back {
        (m.t - dt).max(0.0)
    } else {
        m.t + dt
    };
    let tau = (m.t / m.duration).clamp(0.0, 1.0);
    let s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    let hand = start.lerp(to, s);
    world.human.pose.lean = world.human.lean_for(side, hand);
    world.human.pose.hands[side_index(side)] = if tau >= 1.0 {
        m.to
    } else {
        HandTarget::At(hand)
    };
    if let Some(settle) = &mut m.settle {
        let from = *settle.from.get_or_insert_with(|| {
            world.item_pose(settle.item).translation - world.human.hand(side)
        });
        world.set_grip_offset(settle.item, from.lerp(settle.to, s));
    }
    tau >= 1.0
}

/// Taking the item the robot presents: close the hand on it (it lies just above the palm),
/// wait for the fingers to open, then bring it to the carrying pose while it settles into
/// the ordinary grip.
fn take_offered(world: &World, side: Side, item: usize) -> Vec<Step> {
    let half_h = item_half_height(&world.scene.file.items[item].shape());
    let back = HandMove {
        side,
        to: HandTarget::Carry,
        from: None,
        t: 0.0,
        duration: 0.0,
        yields: false,
        held_back: false,
        settle: Some(Settle {
            item,
            from: None,
            to: grip_offset(half_h),
        }),
    };
    vec![
        Step::Grasp {
            side,
            item,
            tolerance: HANDOVER_HAND_BELOW_TOOL + 0.06,
        },
        Step::AwaitGripperOpen { item, waited: 0.0 },
        Step::Hand(back),
    ]
}

/// Where an item's centre sits relative to the hand in the ordinary grip (the hand closes a
/// quarter of the item's height above its centre).
fn grip_offset(half_height: f32) -> Vec3 {
    -Vec3::Z * (half_height * 0.5)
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
        // Hands walk along: at the sides, or carrying in front.
        for side in [Side::Left, Side::Right] {
            let holding = world.held_by(Holder::Hand(side)).is_some();
            world.human.pose.hands[side_index(side)] = if holding {
                HandTarget::Carry
            } else {
                HandTarget::Rest
            };
        }
        world.human.pose.lean = 0.0;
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
    let hand = world.human.hand(side);
    let offset = hand - world.item_pose(item).translation;
    point += Vec3::Z * (item_half_height(&spec.shape()) + 0.004) + offset;
    steps.push_back(Step::Look(point));
    steps.push_back(Step::reach(side, point + Vec3::Z * 0.12));
    steps.push_back(Step::reach(side, point));
    steps.push_back(Step::Release { item });
    steps.push_back(Step::reach(side, point + Vec3::Z * 0.12));
    steps.push_back(Step::hand(side, HandTarget::Rest));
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
            let half_h = item_half_height(&spec.shape());
            let grip = target - grip_offset(half_h);
            steps.push_back(Step::Look(target));
            steps.push_back(Step::reach(side, grip + Vec3::Z * 0.12));
            steps.push_back(Step::reach(side, grip));
            steps.push_back(Step::Grasp {
                side,
                item: *item,
                tolerance: HAND_GRASP + half_h,
            });
            steps.push_back(Step::reach(side, grip + Vec3::Z * 0.12));
            steps.push_back(Step::hand(side, HandTarget::Carry));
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
            // The hand is held out at the hand-over point (chest height) while the robot
            // brings the item; the robot presents it just above the palm.
            let (side, receive) = world.handover_hand();
            if !world.human.can_reach(side, receive) {
                return Err(ActionFailure::Unreachable);
            }
            steps.push_back(Step::Look(world.handover_point()));
            let mut out = Step::reach(side, receive);
            if let Step::Hand(m) = &mut out {
                m.yields = false;
            }
            steps.push_back(out);
            steps.push_back(Step::AwaitOffer { side, waited: 0.0 });
        }
        HumanAction::Wait { seconds } => steps.push_back(Step::Pause(seconds.max(0.0))),
    }
    Ok(steps)
}
