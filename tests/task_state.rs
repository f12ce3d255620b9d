//! Facts of the task state the episode relies on: when nothing can change any more.

mod common;

use virtuesim::task::{Loc, TaskModel};

#[test]
fn an_episode_is_settled_only_when_no_needed_item_is_left_to_hand_over() {
    let task = TaskModel::from_scene(&common::default_scene()).expect("task model");
    let spec = &task.spec;
    let start = task.true_initial_state();
    assert!(
        !start.settled(spec),
        "at the start everything can still change"
    );

    // The robot's kit complete, the human lacking hex keys while the robot's spare lies in
    // its parts: a gift is still possible.
    let mut s = start;
    let kind_of = |i: usize| spec.item_kind[i] as usize;
    let mut robot_have = vec![0u8; spec.kinds()];
    let mut human_have = vec![0u8; spec.kinds()];
    for i in 0..spec.items() {
        let k = kind_of(i);
        if robot_have[k] < spec.robot_needs[k] {
            s.loc[i] = Loc::Area(spec.robot_kit);
            robot_have[k] += 1;
        } else if human_have[k] < s.human_needs[k] && spec.kind_names[k] != "hex key" {
            s.loc[i] = Loc::Area(spec.human_kit);
            human_have[k] += 1;
        }
    }
    assert!(s.robot_kit_complete(spec));
    assert!(!s.human_kit_complete(spec));
    assert!(!s.settled(spec), "the spare hex key could still be given");

    // Put the spare hex key out of play: now nothing can change.
    for i in 0..spec.items() {
        if spec.kind_names[kind_of(i)] == "hex key" && s.loc[i] == Loc::Area(spec.robot_resources) {
            s.loc[i] = Loc::Area(u8::MAX);
        }
    }
    assert!(s.settled(spec));
}
