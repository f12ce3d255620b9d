//! When an episode ends: 3 s after nothing can change any more, and never while the robot is
//! still carrying out an action.

mod common;

use virtuesim::episode::{Driver, EpisodeConfig, PlanConfig, run_study_episode, task_model};
use virtuesim::virtue::{Condition, ValuedTask};

/// Regression: the observed state counts an item on its way into a kit as in the kit, so the
/// generous episode of seed 1 was judged settled while the robot still carried its last bolt:
/// it ended at 61 s with the bolt in the gripper and the robot's kit one bolt short.
#[test]
fn an_episode_never_ends_while_the_robot_carries_its_last_item() {
    let scene = common::default_scene();
    let task = std::sync::Arc::new(task_model(&scene).expect("task model"));
    let condition =
        Condition::load(&common::repo_path("assets/conditions/generous.ron")).expect("condition");
    let model = ValuedTask::new(task, condition.virtues());
    let config = EpisodeConfig {
        plan: PlanConfig::default(),
        seed: 1,
        max_seconds: 90.0,
    };
    let run =
        run_study_episode(scene, &model, &Driver::Planner, &config, |_, _| {}).expect("episode");
    let m = &run.metrics;
    assert!(
        m.duration_s < 89.0,
        "the episode settled before its time limit: {m:?}"
    );
    assert_eq!(m.robot_final_unmet, 0, "{m:?}");
    let done = m.robot_complete_s.expect("the robot's kit was completed");
    assert!(
        m.duration_s >= done + 3.0,
        "ended {:.2} s after the robot's kit was completed: {m:?}",
        m.duration_s - done
    );
}
