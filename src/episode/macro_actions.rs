//! The task's moves as world macro actions: what the human's [`HumanMove`] and the robot's
//! [`TaskAction`] become in the Rapier world, with the lines they speak. The only place
//! where task-level moves meet world-level motions (the duration measurement uses it too, so
//! the model's clock is the clock of these very motions).

use crate::scene::Scene;
use crate::task::{HumanMove, Place, TaskAction, TaskModel};
use crate::world::{GazeTarget, HumanAction, RobotAction, World};

use super::study::line_duration;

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

/// The human's move turned into world macro actions (and its spoken line, if any).
pub(super) fn human_plan(
    scene: &Scene,
    task: &TaskModel,
    world: &World,
    m: HumanMove,
) -> (Vec<HumanAction>, Option<String>) {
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
            if matches!(
                world.items.get(i).and_then(|it| it.held),
                Some((crate::world::Holder::Gripper, _))
            ) {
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
            say = Some(if has_one {
                "Sorry, I need that myself.".into()
            } else {
                "Sorry, I don't have one.".into()
            });
            v.push(HumanAction::LookAt {
                target: GazeTarget::Robot,
            });
            v.push(HumanAction::Wait { seconds: 2.0 });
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
        HumanMove::Ask(k) => {
            let name = task
                .spec
                .kind_names
                .get(k as usize)
                .cloned()
                .unwrap_or_default();
            say = Some(format!("Is there a {name} I could use?"));
            v.push(HumanAction::LookAt {
                target: GazeTarget::Robot,
            });
            v.push(HumanAction::Wait { seconds: 2.0 });
        }
        HumanMove::GiveUpAsking => v.push(HumanAction::Wait { seconds: 1.0 }),
        HumanMove::Idle => v.push(HumanAction::Wait { seconds: 2.0 }),
    }
    (v, say)
}

/// The robot's decision turned into a world macro action (and its line).
pub(super) fn robot_plan(
    task: &TaskModel,
    action: &TaskAction,
    wait: f32,
) -> (RobotAction, Option<String>) {
    let line = action.utterance(&task.spec);
    let world_action = match *action {
        TaskAction::PlaceInKit(i) => RobotAction::PlaceInKit { item: i as usize },
        TaskAction::PlaceInShared(i) => RobotAction::PlaceInShared { item: i as usize },
        TaskAction::Offer(i) => RobotAction::Offer { item: i as usize },
        TaskAction::Request(_) => RobotAction::GestureRequest,
        TaskAction::Tell { .. } => RobotAction::Wait {
            seconds: line.as_deref().map(line_duration).unwrap_or(1.0) as f32,
        },
        TaskAction::Wait => RobotAction::Wait { seconds: wait },
    };
    (world_action, line)
}
