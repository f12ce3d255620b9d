//! The task's moves as world macro actions: what the human's [`HumanMove`] and the robot's
//! [`TaskAction`] become in the Rapier world, with the lines they speak. The only place
//! where task-level moves meet world-level motions (the duration measurement uses it too, so
//! the model's clock is the clock of these very motions).

use crate::scene::{Scene, SpeechAct};
use crate::task::{HumanMove, Place, TaskAction, TaskModel};
use crate::world::{GazeTarget, HumanAction, RobotAction, World};

/// A line a move says, and how long it holds the floor (seconds). The human says it during
/// the move's last action, a wait of that length that the episode may start later, when the
/// other speaker's line has ended (turn-taking).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct PlannedLine {
    pub text: String,
    pub slot_s: f64,
}

fn planned(task: &TaskModel, act: SpeechAct) -> PlannedLine {
    PlannedLine {
        text: task.spec.dialogue.line(act),
        slot_s: task.durations.line(act) as f64 / 10.0,
    }
}

/// Turns to the robot and says the line (the wait is the speaking).
fn speak(task: &TaskModel, act: SpeechAct, v: &mut Vec<HumanAction>) -> PlannedLine {
    let line = planned(task, act);
    v.push(HumanAction::LookAt {
        target: GazeTarget::Robot,
    });
    v.push(HumanAction::Wait {
        seconds: line.slot_s as f32,
    });
    line
}

fn bench_and_shared(scene: &Scene) -> (usize, usize) {
    let h = &scene.file.human;
    let find = |id: &str| {
        h.work_positions
            .iter()
            .position(|w| w.id == id)
            .unwrap_or(0)
    };
    (find("bench"), find("shared"))
}

/// The human's move turned into world macro actions (and its spoken line, if any: said
/// during the last action).
pub(super) fn human_plan(
    scene: &Scene,
    task: &TaskModel,
    world: &World,
    m: HumanMove,
) -> (Vec<HumanAction>, Option<PlannedLine>) {
    let (bench, shared) = bench_and_shared(scene);
    let place = super::observe::place_of(task, world.human_position());
    let at = |p: Place| if p == Place::Bench { bench } else { shared };
    let go = |p: Place, v: &mut Vec<HumanAction>| {
        if place != p {
            v.push(HumanAction::WalkTo { position: at(p) });
        }
    };
    let mut v = Vec::new();
    let mut say = None;
    match m {
        HumanMove::Collect(i) => {
            let i = i as usize;
            let in_gripper = matches!(
                world.items.get(i).and_then(|it| it.held),
                Some((crate::world::Holder::Gripper, _))
            );
            let offered = matches!(world.robot_status(), Some((RobotAction::Offer { .. }, _)));
            if in_gripper && !offered {
                // Regression (issue 15): the human held its hand out for an item the robot
                // was putting down on the shared table, and stood still for 8 s until its
                // wait for an offer timed out. It watches the item being put down instead,
                // then chooses again.
                go(Place::Shared, &mut v);
                v.push(HumanAction::LookAt {
                    target: GazeTarget::Area(task.spec.shared as usize),
                });
                v.push(HumanAction::Wait { seconds: 1.0 });
                return (v, None);
            } else if in_gripper {
                go(Place::Shared, &mut v);
                v.push(HumanAction::TakeFromRobot);
            } else if world.items_in_area(task.spec.shared as usize).contains(&i) {
                go(Place::Shared, &mut v);
                v.push(HumanAction::Take { item: i });
            } else if matches!(
                world.items.get(i).and_then(|it| it.held),
                Some((crate::world::Holder::Hand(_), _))
            ) {
                // Already in hand.
            } else {
                go(Place::Bench, &mut v);
                v.push(HumanAction::Take { item: i });
            }
            v.push(HumanAction::WalkTo { position: bench });
            v.push(HumanAction::PlaceInKit);
        }
        HumanMove::Return(_) => {
            go(Place::Shared, &mut v);
            v.push(HumanAction::PlaceIn {
                area: task.spec.shared as usize,
            });
        }
        HumanMove::Pass(i) => {
            go(Place::Bench, &mut v);
            v.push(HumanAction::Take { item: i as usize });
            v.push(HumanAction::WalkTo { position: shared });
            v.push(HumanAction::PlaceIn {
                area: task.spec.shared as usize,
            });
        }
        HumanMove::Decline(k) => {
            let has_one = world
                .items_in_area(task.spec.human_resources as usize)
                .iter()
                .any(|&i| task.spec.item_kind.get(i) == Some(&k));
            let act = if has_one {
                SpeechAct::DeclineNeed
            } else {
                SpeechAct::DeclineNone
            };
            say = Some(speak(task, act, &mut v));
        }
        HumanMove::WalkTo(p) => v.push(HumanAction::WalkTo { position: at(p) }),
        HumanMove::Look(g) => {
            let target = match g {
                crate::task::GazeAt::OwnAreas => {
                    GazeTarget::Area(task.spec.human_resources as usize)
                }
                crate::task::GazeAt::Shared => GazeTarget::Area(task.spec.shared as usize),
                crate::task::GazeAt::RobotKit => GazeTarget::Area(task.spec.robot_kit as usize),
                crate::task::GazeAt::RobotResources => {
                    GazeTarget::Area(task.spec.robot_resources as usize)
                }
                crate::task::GazeAt::Robot => GazeTarget::Robot,
            };
            v.push(HumanAction::LookAt { target });
            v.push(HumanAction::Wait { seconds: 1.5 });
        }
        HumanMove::Ask(k) => say = Some(speak(task, SpeechAct::Ask(k), &mut v)),
        HumanMove::Plead(k) => say = Some(speak(task, SpeechAct::Plead(k), &mut v)),
        HumanMove::GiveUpSeeking(k) => say = Some(speak(task, SpeechAct::GiveUp(k), &mut v)),
        HumanMove::GiveUpAsking => v.push(HumanAction::Wait { seconds: 1.0 }),
        HumanMove::Idle => v.push(HumanAction::Wait { seconds: 2.0 }),
    }
    (v, say)
}

/// The robot's decision turned into a world macro action (and its line). A `Tell` is a
/// wait for as long as the line holds the floor; the episode adds the wait for the floor
/// (turn-taking).
pub(super) fn robot_plan(
    task: &TaskModel,
    action: &TaskAction,
    wait: f32,
) -> (RobotAction, Option<PlannedLine>) {
    let line = action.speech_act(&task.spec).map(|act| planned(task, act));
    let world_action = match *action {
        TaskAction::PlaceInKit(i) => RobotAction::PlaceInKit { item: i as usize },
        TaskAction::PlaceInShared(i) => RobotAction::PlaceInShared { item: i as usize },
        TaskAction::Offer(i) => RobotAction::Offer { item: i as usize },
        TaskAction::Request(_) => RobotAction::GestureRequest,
        TaskAction::Tell { .. } | TaskAction::Refuse(_) => RobotAction::Wait {
            seconds: line.as_ref().map_or(1.0, |l| l.slot_s as f32),
        },
        TaskAction::Wait => RobotAction::Wait { seconds: wait },
    };
    (world_action, line)
}
