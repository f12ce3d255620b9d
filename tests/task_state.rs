//! Facts of the task state the episode relies on: when nothing can change any more.

mod common;

use virtuesim::task::Loc;

#[test]
fn an_episode_is_settled_only_when_no_needed_item_is_left_to_hand_over() {
    let task = virtuesim::episode::task_model(&common::default_scene()).expect("task model");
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

/// Issue 12, finding 5: the tree's observation model generated the need cue from place and
/// gaze alone but weighed particles by their K_h, evidence it never produced.
#[test]
fn the_need_cue_was_generated_without_the_needs_but_weighed_by_them() {
    use virtuesim::pomdp::Pomdp;
    use virtuesim::task::{GazeAt, Place, TaskAction};
    let task = virtuesim::episode::task_model(&common::default_scene()).expect("task model");
    let mut needy = task.true_initial_state();
    needy.human.place = Place::Shared;
    needy.human.gaze = GazeAt::RobotResources;
    let mut content = needy.clone();
    content.human_needs = vec![0u8; task.spec.kinds()].into_iter().collect();
    let mut rng = virtuesim::rng::SimRng::seed_from_u64(1);
    for s in [&needy, &content] {
        // What the model generates for a state does not depend on its K_h ...
        let o = task.step(s, &TaskAction::Wait, &mut rng).observation;
        let mut same_but_other_needs = s.clone();
        same_but_other_needs.human_needs = if s == &needy {
            content.human_needs
        } else {
            needy.human_needs
        };
        assert_eq!(
            virtuesim::task::observation::observe(&task.cue_table, s).need_cue,
            virtuesim::task::observation::observe(&task.cue_table, &same_but_other_needs).need_cue
        );
        // ... so neither may its likelihood.
        let a = task.observation_likelihood(s, &TaskAction::Wait, s, &o);
        let b = task.observation_likelihood(s, &TaskAction::Wait, &same_but_other_needs, &o);
        assert_eq!(
            a, b,
            "the cue weighed particles by needs it was not generated from"
        );
    }
}

/// Regression (issue 12): "settled" required the robot's kit to be complete, so an episode
/// in which the robot gave up a scarce item ran on, still, to its time limit.
#[test]
fn a_scarce_kind_settles_once_no_item_of_it_is_left_outside_the_kits() {
    let task = virtuesim::episode::task_model(&common::default_scene()).expect("task model");
    let spec = &task.spec;
    let mut s = task.true_initial_state();
    let bolt = spec
        .kind_names
        .iter()
        .position(|n| n == "bolt")
        .expect("bolts") as u8;
    // One bolt in each kit: the robot's kit is one short, and no bolt is left anywhere.
    let bolts: Vec<usize> = (0..spec.items())
        .filter(|&i| spec.item_kind[i] == bolt)
        .collect();
    s.loc[bolts[0]] = Loc::Area(spec.robot_kit);
    s.loc[bolts[1]] = Loc::Area(spec.human_kit);
    // Everything else either kit needs is in it; what no one needs stays where it is.
    for i in 0..spec.items() {
        let k = spec.item_kind[i] as usize;
        if spec.item_kind[i] == bolt {
            continue;
        }
        if spec.robot_needs[k] > s.count_in(spec, spec.robot_kit, k as u8) {
            s.loc[i] = Loc::Area(spec.robot_kit);
        } else if s.human_needs[k] > s.count_in(spec, spec.human_kit, k as u8) {
            s.loc[i] = Loc::Area(spec.human_kit);
        }
    }
    assert!(!s.robot_kit_complete(spec));
    assert!(
        s.settled(spec),
        "nothing can change: no bolt is left to take"
    );
    s.question = Some(bolt);
    assert!(!s.settled(spec), "an open question is still to be answered");
}

/// Regression (issue 12): a human that asked "is there a screwdriver?" and then went to take
/// one kept its question open, so the robot's late "yes, there is one" was judged against an
/// item already in the human's hand and counted as a false claim. Going to take an item of
/// the kind asked about closes the question; taking another kind does not.
#[test]
fn a_human_who_goes_to_take_what_it_asked_about_no_longer_waits_for_the_answer() {
    use virtuesim::task::{HumanMove, begin_move};
    let task = virtuesim::episode::task_model(&common::default_scene()).expect("task model");
    let spec = &task.spec;
    let kind = |name: &str| {
        spec.kind_names
            .iter()
            .position(|k| k == name)
            .expect("kind") as u8
    };
    let item_of = |k: u8| {
        (0..spec.items())
            .find(|&i| spec.item_kind[i] == k)
            .expect("an item of the kind") as u8
    };
    let (bolt, screwdriver) = (kind("bolt"), kind("screwdriver"));
    let mut asked = task.true_initial_state();
    asked.question = Some(screwdriver);
    asked.unanswered = 1;

    let mut other = asked.clone();
    begin_move(spec, &mut other, HumanMove::Collect(item_of(bolt)));
    assert_eq!(
        other.question,
        Some(screwdriver),
        "a bolt is not what it asked about"
    );
    assert_eq!(other.unanswered, 1);

    let mut same = asked;
    begin_move(spec, &mut same, HumanMove::Collect(item_of(screwdriver)));
    assert_eq!(same.question, None);
    assert_eq!(same.unanswered, 0);
}
