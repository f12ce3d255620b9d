//! The task model's clock, measured in the physics world: each macro action is carried out
//! once in a fresh world, exactly as the study episode carries it out, and timed.
//!
//! Measuring instead of guessing keeps the planner's model and the world on one clock: when
//! the arm becomes slower in a scene file, the model knows it.

use std::sync::Arc;

use crate::scene::{Owner, Role, Scene};
use std::collections::BTreeMap;

use crate::scene::{Dialogue, SpeechAct};
use crate::task::timing::{Deciseconds, deciseconds, deciseconds_up};
use crate::task::{Durations, HumanMove, Place, TaskModel};
use crate::world::{ActionStatus, Holder, HumanAction, OFFER_WAIT, RobotAction, World};

use super::macro_actions::human_plan;

/// Longest a measured action may run in simulated seconds (an action that does not end is a
/// scene error, reported rather than waited on).
const MEASURE_LIMIT_S: f64 = 60.0;

/// Why the clock could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum DurationError {
    #[error("the world could not be built: {0}")]
    World(#[from] crate::world::WorldError),
    #[error("the task model could not be built: {0}")]
    Task(#[from] crate::task::TaskError),
    #[error(
        "timing the {0} in the scene's world failed ({1}); check that the scene's items, areas and work positions are within reach"
    )]
    Failed(&'static str, String),
    /// (The cause follows in the error's chain.)
    #[error("timing the scene's lines with espeak-ng failed")]
    Speech(#[from] crate::video::VideoError),
}

/// How long every line the scene's dialogue can produce holds the floor, spoken in the
/// scene's voices (see [`crate::video::line_slot_seconds`]).
pub fn measure_speech(scene: &Scene) -> Result<BTreeMap<SpeechAct, Deciseconds>, DurationError> {
    Dialogue::all_acts(scene.file.kinds.len())
        .into_iter()
        .map(|act| {
            let voice = if act.by_robot() {
                &scene.file.robot.voice
            } else {
                &scene.file.human.voice
            };
            let slot = crate::video::line_slot_seconds(voice, &scene.dialogue.line(act))?;
            Ok((act, deciseconds_up(slot)))
        })
        .collect()
}

/// The task model of `scene` on the clock measured in its world.
pub fn task_model(scene: &Scene) -> Result<TaskModel, DurationError> {
    Ok(TaskModel::from_scene(scene, measure_durations(scene)?)?)
}

/// Runs the world until the robot's (or the human's) action has ended; its duration.
fn run_until_done(
    world: &mut World,
    robot: bool,
    what: &'static str,
) -> Result<f64, DurationError> {
    let start = world.time();
    let hz = world.scene.file.timing.physics_hz as f64;
    for _ in 0..(MEASURE_LIMIT_S * hz) as u64 {
        world.step();
        let status = if robot {
            world.robot_status().map(|(_, s)| s.clone())
        } else {
            world.human_status().map(|(_, s)| s.clone())
        };
        if let Some(s) = status.filter(|s| s.is_done()) {
            return if matches!(s, ActionStatus::Failed(_)) {
                Err(DurationError::Failed(what, format!("{s:?}")))
            } else {
                Ok(world.time() - start)
            };
        }
    }
    Err(DurationError::Failed(what, "it did not end".into()))
}

/// Runs a queue of human actions to their end; the total duration.
fn run_human(
    world: &mut World,
    actions: Vec<HumanAction>,
    what: &'static str,
) -> Result<f64, DurationError> {
    let mut total = 0.0;
    for a in actions {
        world.start_human(a);
        total += run_until_done(world, false, what)?;
    }
    Ok(total)
}

/// The item with the smallest footprint in an area (ties: the first): the one the timed
/// action is least likely to find blocked.
fn first_item_in(scene: &Scene, owner: Owner, role: Role) -> Option<usize> {
    let area = scene.area_of(owner, role)?;
    let id = &scene.file.areas[area].id;
    scene
        .file
        .items
        .iter()
        .enumerate()
        .filter(|(_, i)| &i.area == id)
        .map(|(n, i)| {
            (
                crate::scene::geometry::item_half_footprint(&i.shape()).length(),
                n,
            )
        })
        .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)))
        .map(|(_, n)| n)
}

/// How long a pick takes until the item is in the gripper (when it leaves its area).
fn time_grasp(scene: &Arc<Scene>, item: usize) -> Result<f64, DurationError> {
    let mut world = World::new(scene.clone())?;
    world.start_robot(RobotAction::PlaceInKit { item });
    let hz = world.scene.file.timing.physics_hz as f64;
    for _ in 0..(MEASURE_LIMIT_S * hz) as u64 {
        world.step();
        if matches!(world.items[item].held, Some((Holder::Gripper, _))) {
            return Ok(world.time());
        }
    }
    Err(DurationError::Failed(
        "robot's grasp",
        "the item was never grasped".into(),
    ))
}

/// Times the human move `m` from a fresh world after `setup` (untimed) has run.
fn time_move(
    scene: &Arc<Scene>,
    model: &TaskModel,
    setup: Vec<HumanAction>,
    m: HumanMove,
    what: &'static str,
) -> Result<f64, DurationError> {
    let mut world = World::new(scene.clone())?;
    run_human(&mut world, setup, what)?;
    let (actions, _) = human_plan(scene, model, &world, m);
    run_human(&mut world, actions, what)
}

/// Measures every duration of [`Durations`] in fresh worlds of `scene`.
pub fn measure_durations(scene: &Scene) -> Result<Durations, DurationError> {
    let scene = &Arc::new(scene.clone());
    let speech = measure_speech(scene)?;
    // A provisional model only to turn moves into world actions (its clock is not used
    // but for the lines' lengths, which the human's speaking moves take).
    let mut provisional = Durations::provisional();
    provisional.speech = speech.clone();
    let model = TaskModel::from_scene(scene, provisional)?;
    // The robot's timed item: the first it would move, one its kit needs.
    let robot_item = (0..scene.file.items.len()).find(|&i| {
        let kind = model.spec.item_kind[i] as usize;
        let start = model.spec.item_start[i];
        model.spec.robot_needs[kind] > 0
            && (start == model.spec.robot_resources || start == model.spec.shared)
    });
    let time_robot = |action: RobotAction, what| -> Result<f64, DurationError> {
        let mut world = World::new(scene.clone())?;
        world.start_robot(action);
        run_until_done(&mut world, true, what)
    };
    let d = |s: f64| deciseconds(s);
    let (place, grasp, offer_reach, offer_untaken) = match robot_item {
        Some(item) => {
            let place = time_robot(RobotAction::PlaceInKit { item }, "robot's place in kit")?;
            let grasp = time_grasp(scene, item)?;
            let untaken = time_robot(RobotAction::Offer { item }, "robot's untaken offer")?;
            // An offer taken as soon as it arrives: the human waits at the shared table.
            let mut world = World::new(scene.clone())?;
            let (walk, _) = human_plan(scene, &model, &world, HumanMove::WalkTo(Place::Shared));
            run_human(&mut world, walk, "human's walk")?;
            world.start_robot(RobotAction::Offer { item });
            world.start_human(HumanAction::TakeFromRobot);
            let reach = run_until_done(&mut world, true, "robot's taken offer")?;
            (place, grasp, reach, untaken)
        }
        None => (0.1, 0.1, 0.1, OFFER_WAIT as f64),
    };
    let request = time_robot(RobotAction::GestureRequest, "robot's request gesture")?;
    let fresh = World::new(scene.clone())?;
    let (walk_to_shared, _) = human_plan(scene, &model, &fresh, HumanMove::WalkTo(Place::Shared));
    let walk = time_move(
        scene,
        &model,
        vec![],
        HumanMove::WalkTo(Place::Shared),
        "human's walk",
    )?;
    let own = first_item_in(scene, Owner::Human, Role::Resource);
    let shared = first_item_in(scene, Owner::Shared, Role::Resource);
    let collect = |item: Option<usize>, setup: Vec<HumanAction>, what| match item {
        Some(i) => time_move(scene, &model, setup, HumanMove::Collect(i as u8), what),
        None => Ok(walk * 2.0),
    };
    let collect_own = collect(own, vec![], "human's collect at its bench")?;
    let collect_shared = collect(
        shared,
        walk_to_shared.clone(),
        "human's collect at the shared table",
    )?;
    let pass = match own {
        Some(i) => time_move(
            scene,
            &model,
            vec![],
            HumanMove::Pass(i as u8),
            "human's pass",
        )?,
        None => walk * 2.0,
    };
    let simple = |m: HumanMove, what| time_move(scene, &model, walk_to_shared.clone(), m, what);
    let look = simple(HumanMove::Look(crate::task::GazeAt::Robot), "human's look")?;
    let lead = {
        let mut world = World::new(scene.clone())?;
        run_human(&mut world, walk_to_shared.clone(), "human's walk")?;
        let look = HumanAction::LookAt {
            target: crate::world::GazeTarget::Robot,
        };
        run_human(&mut world, vec![look], "human's turn to the robot")?
    };
    let give_up = simple(HumanMove::GiveUpAsking, "human's giving up")?;
    let idle = simple(HumanMove::Idle, "human's idling")?;
    // Returning: the put-down of an item carried to the shared table.
    let put_down = match shared {
        Some(i) => {
            let mut world = World::new(scene.clone())?;
            let mut setup = walk_to_shared.clone();
            setup.push(HumanAction::Take { item: i });
            run_human(&mut world, setup, "human's return")?;
            let area = model.spec.shared as usize;
            run_human(
                &mut world,
                vec![HumanAction::PlaceIn { area }],
                "human's return",
            )?
        }
        None => walk,
    };
    Ok(Durations {
        robot_place: d(place),
        robot_grasp: d(grasp),
        robot_offer_reach: d(offer_reach),
        robot_offer_hold: d((offer_untaken - offer_reach).max(0.1)),
        robot_request: d(request),
        robot_wait: d(scene.file.timing.decision_period_s as f64),
        human_walk: d(walk),
        human_collect_own: d(collect_own),
        human_collect_shared: d(collect_shared),
        human_return: d(put_down),
        human_pass: d(pass),
        human_look: d(look),
        human_give_up: d(give_up),
        human_idle: d(idle),
        human_speak_lead: d(lead),
        speech,
    })
}
