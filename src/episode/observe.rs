//! From the physics world to the task model's observation: what the robot sees.

use glam::{Vec2, Vec3};

use crate::scene::{Owner, Role};
use crate::task::{GazeAt, Loc, Place, TaskModel, TaskObservation, TaskState};
use crate::world::{Holder, RobotAction, World};

/// Where each item is, by area or holder (an item in no area counts for nobody). An item in
/// the gripper counts where the robot is taking it, as in the task model (an action's effect
/// comes with the grasp): into its kit or onto the shared table, or held out (an offer).
///
/// Regression (issue 12): every item in the gripper was observed as offered, so the human
/// went to take a hex key the robot was carrying to its own kit, and waited at the hand-over
/// point for an offer that never came.
pub fn item_locations(world: &World) -> Vec<Loc> {
    let carried_to = |i: usize| match world.robot_status().map(|(a, _)| a) {
        Some(RobotAction::PlaceInKit { item }) if *item == i => world
            .scene
            .area_of(Owner::Robot, Role::Kit)
            .map(|a| Loc::Area(a as u8)),
        Some(RobotAction::PlaceInShared { item }) if *item == i => world
            .scene
            .area_of(Owner::Shared, Role::Resource)
            .map(|a| Loc::Area(a as u8)),
        _ => None,
    };
    let mut loc = vec![Loc::Area(u8::MAX); world.items.len()];
    for (a, _) in world.zones.iter().enumerate() {
        for i in world.items_in_area(a) {
            loc[i] = Loc::Area(a as u8);
        }
    }
    for (i, item) in world.items.iter().enumerate() {
        match item.held.map(|h| h.0) {
            Some(Holder::Gripper) => loc[i] = carried_to(i).unwrap_or(Loc::Offered),
            Some(Holder::Hand(_)) => loc[i] = Loc::HumanHand,
            None => {}
        }
    }
    loc
}

/// L_h classified: the nearer work position.
pub fn place_of(model: &TaskModel, position: Vec2) -> Place {
    let g = &model.geometry;
    if position.distance(g.shared_position) < position.distance(g.bench) {
        Place::Shared
    } else {
        Place::Bench
    }
}

/// G_h classified: what the gaze ray points at most closely.
pub fn gaze_class(model: &TaskModel, eyes: Vec3, gaze: Vec3) -> GazeAt {
    let g = &model.geometry;
    let own = g.own_areas.iter().copied().fold(Vec3::ZERO, |a, b| a + b)
        / g.own_areas.len().max(1) as f32;
    let candidates = [
        (GazeAt::Shared, g.need_areas.first().copied()),
        (GazeAt::RobotKit, g.need_areas.get(1).copied()),
        (GazeAt::RobotResources, g.need_areas.get(2).copied()),
        (GazeAt::OwnAreas, Some(own)),
        (GazeAt::Robot, Some(g.robot)),
    ];
    candidates
        .iter()
        .filter_map(|(c, p)| {
            p.map(|p| {
                (
                    *c,
                    (p - eyes)
                        .normalize_or(Vec3::X)
                        .angle_between(gaze.normalize_or(Vec3::X)),
                )
            })
        })
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _)| c)
        .unwrap_or(GazeAt::OwnAreas)
}

/// The observation of the world now, with the question and the robot's blocked items from
/// the episode's state.
pub fn observe_world(
    model: &TaskModel,
    world: &World,
    question: Option<u8>,
    plea: bool,
    blocked: u32,
) -> TaskObservation {
    let eyes = world.human.eyes();
    let gaze = world.human_gaze();
    let (distance, angle) = model.geometry.cues(world.human_position(), eyes, gaze);
    let p = crate::task::p_need(&model.spec.human_model, distance, angle);
    TaskObservation {
        loc: item_locations(world).into_iter().collect(),
        place: place_of(model, world.human_position()),
        gaze: gaze_class(model, eyes, gaze),
        question,
        plea,
        need_cue: crate::task::observation::quantise(p),
        blocked,
    }
}

/// The observation now and the task state it shows: items, place and gaze as the world has
/// them, the human's mind (needs, conversation) from `mind`.
pub fn observe_state(
    model: &TaskModel,
    world: &World,
    mind: &TaskState,
) -> (TaskObservation, TaskState) {
    let o = observe_world(model, world, mind.question, mind.human.plea, mind.blocked);
    let mut s = mind.clone();
    model.project_observed(&mut s, &o);
    (o, s)
}

/// The task state as the world has it (items, place, gaze) with the human's mind from `mind`.
pub fn world_state(model: &TaskModel, world: &World, mind: &TaskState) -> TaskState {
    observe_state(model, world, mind).1
}
