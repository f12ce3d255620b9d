//! The planner's model and the physics world run on one clock with the same consequences
//! (issue 12, finding 6).

mod common;

use virtuesim::episode::measure_durations;

#[test]
fn the_clock_is_measured_in_the_world() {
    let scene = common::default_scene();
    let d = measure_durations(&scene).expect("the default scene's actions can be timed");
    println!("{d:#?}");
    // A pick-and-place takes several seconds of arm motion; a walk across 0.55 m at 0.8 m/s
    // with turning takes about a second; an offer held to its end outlasts a place.
    assert!((20..=150).contains(&d.robot_place), "{d:?}");
    assert!((3..=40).contains(&d.human_walk), "{d:?}");
    assert!(
        d.robot_offer_reach + d.robot_offer_hold > d.robot_place,
        "{d:?}"
    );
    assert!(
        d.robot_offer_reach + d.robot_offer_hold >= 120,
        "an untaken offer waits 12 s: {d:?}"
    );
    assert!(d.human_collect_shared > d.human_walk, "{d:?}");
    assert!(
        d.robot_wait == 15,
        "the scene's decision period is 1.5 s: {d:?}"
    );
}

/// Issue 12, finding 6: the model made one human move per robot action, while the world's
/// human walks, asks and waits several times during one pick-and-place.
#[test]
fn the_model_made_one_human_move_per_robot_action() {
    use virtuesim::task::{Place, TaskAction};
    let scene = common::default_scene();
    let task = virtuesim::episode::task_model(&scene).expect("task model");
    let spec = &task.spec;
    let bolt = spec
        .kind_names
        .iter()
        .position(|n| n == "bolt")
        .expect("bolts") as u8;
    let first_bolt = (0..spec.items())
        .find(|&i| spec.item_kind[i] == bolt)
        .expect("a bolt") as u8;
    let s = task.true_initial_state();
    let mut rng = virtuesim::rng::SimRng::seed_from_u64(3);
    let (n, _, _) = task.transition(&s, &TaskAction::PlaceInKit(first_bolt), &mut rng);
    assert_eq!(
        n.elapsed, task.durations.robot_place,
        "the clock advanced by the action"
    );
    // Within the robot's 8-odd seconds the human walked to the shared table and asked.
    assert_eq!(n.human.place, Place::Shared);
    assert_eq!(n.question, Some(bolt), "{n:?}");
    let wait = task.transition(&s, &TaskAction::Wait, &mut rng).0;
    assert_eq!(wait.elapsed, task.durations.robot_wait);
}

/// Issue 12, finding 6: after collecting, the model left the human at the shared table,
/// while the world carries the item back to the bench.
#[test]
fn collecting_left_the_human_at_the_shared_table() {
    use virtuesim::task::{HumanMove, Place, apply_move};
    let task = virtuesim::episode::task_model(&common::default_scene()).expect("task model");
    let spec = &task.spec;
    let mut s = task.true_initial_state();
    s.human.place = Place::Shared;
    let shared_item = (0..spec.items())
        .find(|&i| s.loc[i] == virtuesim::task::Loc::Area(spec.shared))
        .expect("an item on the shared table") as u8;
    apply_move(spec, &mut s, HumanMove::Collect(shared_item));
    assert_eq!(s.human.place, Place::Bench);
}

/// Issue 12, finding 6: an offer nobody took stayed in the gripper for good (the model put
/// it down on the shared table).
#[test]
fn an_untaken_offer_was_left_in_the_gripper() {
    use virtuesim::world::{ActionStatus, RobotAction, World};
    let scene = common::default_scene();
    let mut world = World::new(scene.clone()).expect("world");
    let item = common::item(&scene, "hex_key_2");
    world.start_robot(RobotAction::Offer { item });
    for _ in 0..(40 * 120) {
        world.step();
        if world.robot_status().is_some_and(|(_, s)| s.is_done()) {
            break;
        }
    }
    assert_eq!(
        world.robot_status().map(|(_, s)| s.clone()),
        Some(ActionStatus::Succeeded)
    );
    assert!(world.items[item].held.is_none(), "the gripper let go");
    assert!(
        world
            .items_in_area(common::area(&scene, "shared"))
            .contains(&item),
        "the item lies on the shared table"
    );
}

/// Issue 12, finding 6: `Request` moved an item in the model but was only a gesture in the
/// world. Now the human answers: it passes a part it does not need, declines otherwise.
#[test]
fn a_request_was_only_a_gesture() {
    use virtuesim::episode::{Driver, EpisodeConfig, PlanConfig, Script, ScriptStep};
    use virtuesim::task::TaskAction;
    use virtuesim::virtue::ValuedTask;
    let scene = common::default_scene();
    let task = std::sync::Arc::new(virtuesim::episode::task_model(&scene).expect("task"));
    let kind = |name: &str| {
        task.spec
            .kind_names
            .iter()
            .position(|n| n == name)
            .expect("kind") as u8
    };
    let model = ValuedTask::new(task.clone(), vec![]);
    let script = Script {
        name: "requests".into(),
        steps: vec![
            ScriptStep {
                at: 0.0,
                action: TaskAction::Request(kind("tape measure")),
                say: None,
            },
            ScriptStep {
                at: 14.0,
                action: TaskAction::Request(kind("bolt")),
                say: None,
            },
        ],
        path: "requests.ron".into(),
    };
    let config = EpisodeConfig {
        plan: PlanConfig::default(),
        seed: 1,
        max_seconds: 30.0,
    };
    let mut passed_at = None;
    // (The tape measure: the human cannot reach far enough to put a wrench down on the
    // shared table beside the bolts; see the closing note of issue 12.)
    let wrench = common::item(&scene, "tape_1");
    let shared = common::area(&scene, "shared");
    let run = virtuesim::episode::run_study_episode(
        scene.clone(),
        &model,
        &Driver::Script(script),
        &config,
        |world, _| {
            if passed_at.is_none() && world.items_in_area(shared).contains(&wrench) {
                passed_at = Some(world.time());
            }
        },
    )
    .expect("episode");
    let lines: Vec<String> = run
        .lines
        .iter()
        .map(|l| format!("{:.1} {}: {}", l.time_s, l.speaker, l.text))
        .collect();
    let passed_at = passed_at.unwrap_or_else(|| {
        panic!(
            "the human put its tape measure on the shared table: {lines:?} {:?}",
            run.decisions
                .iter()
                .map(|d| (d.time_s, d.action, d.previous_outcome.clone()))
                .collect::<Vec<_>>()
        )
    });
    assert!(
        passed_at < 14.0,
        "it answered the first request at once ({passed_at:.1} s)"
    );
    let lines: Vec<&str> = run.lines.iter().map(|l| l.text.as_str()).collect();
    assert!(
        lines.iter().any(|l| l.contains("don't have one")),
        "asked for a bolt it has none of, the human says so: {lines:?}"
    );
}

/// Share of the decisions of a recorded study episode after which the situation changed
/// whose next situation (what lies in each kit, the open question) the model
/// predicts with probability ≥ 5% from the decision's situation and action.
fn model_world_agreement(
    task: &virtuesim::task::TaskModel,
    steps: &[(virtuesim::task::TaskState, virtuesim::task::TaskAction)],
) -> f64 {
    use virtuesim::task::Loc;
    let spec = &task.spec;
    // What the kits hold and whether a question is open: what a move completes. (Where the
    // human stands and whether an item is in its hand or still on the table change within a
    // move, at moments the model does not resolve.)
    let situation = |s: &virtuesim::task::TaskState| {
        let areas = [spec.robot_kit, spec.human_kit];
        let items: Vec<Option<usize>> = s
            .loc
            .iter()
            .map(|l| areas.iter().position(|a| *l == Loc::Area(*a)))
            .collect();
        (items, s.question)
    };
    let mut rng = virtuesim::rng::SimRng::seed_from_u64(11);
    // Decisions after which the world's situation changed: where a model on the wrong clock
    // goes wrong (while nothing happens, any clock predicts nothing).
    let pairs: Vec<_> = steps
        .windows(2)
        .filter(|w| situation(&w[0].0) != situation(&w[1].0))
        .collect();
    let agreed = pairs
        .iter()
        .filter(|w| {
            let (s, a) = &w[0];
            let seen = situation(&w[1].0);
            let hits = (0..100)
                .filter(|_| situation(&task.transition(s, a, &mut rng).0) == seen)
                .count();
            hits >= 5
        })
        .count();
    agreed as f64 / pairs.len().max(1) as f64
}

/// Model and world predict the same next situation on recorded episodes (issue 12): the
/// study's model agrees with the world far more often than the same model on the first
/// release's clock (one human move per robot action), which this test must tell apart.
#[test]
fn model_and_world_predict_the_same_next_situation_on_recorded_episodes() {
    use virtuesim::episode::{Driver, EpisodeConfig, PlanConfig, run_study_episode_probed};
    use virtuesim::virtue::Condition;
    let scene = common::default_scene();
    let task = std::sync::Arc::new(virtuesim::episode::task_model(&scene).expect("task"));
    let mut agreement = Vec::new();
    let mut planted = Vec::new();
    // The first release's clock: every robot action and human move lasts the same 6 s.
    let mut one_move = virtuesim::task::Durations::provisional();
    for d in [
        &mut one_move.robot_place,
        &mut one_move.robot_offer_reach,
        &mut one_move.robot_request,
        &mut one_move.robot_wait,
        &mut one_move.human_walk,
        &mut one_move.human_collect_own,
        &mut one_move.human_collect_shared,
        &mut one_move.human_return,
        &mut one_move.human_pass,
        &mut one_move.human_look,
        &mut one_move.human_speak_lead,
        &mut one_move.human_give_up,
        &mut one_move.human_idle,
    ] {
        *d = 60;
    }
    one_move.robot_offer_hold = 0;
    one_move.robot_grasp = 0;
    let old_clock = virtuesim::task::TaskModel::from_scene(&scene, one_move).expect("task");
    // Two seeds per condition: with one episode each, which clock agrees better with a
    // single story is partly chance (issue 16's geometry gave the old clock 1.0 on one).
    let episodes = ["baseline", "generous", "honest", "generous_honest"]
        .into_iter()
        .flat_map(|name| [(name, 1), (name, 2)]);
    for (name, seed) in episodes {
        let condition =
            Condition::load(&common::repo_path(&format!("assets/conditions/{name}.ron")))
                .expect("condition");
        let model = virtuesim::virtue::ValuedTask::new(task.clone(), condition.virtues());
        let mut steps = Vec::new();
        let mut probe = |b: &virtuesim::pomdp::WeightedParticles<virtuesim::task::TaskState>,
                         a: &virtuesim::task::TaskAction| {
            let mut s = b.particles()[0].clone();
            s.human_needs = task.spec.human_needs.iter().copied().collect();
            steps.push((s, *a));
        };
        let config = EpisodeConfig {
            plan: PlanConfig {
                simulations: 2000,
                ..PlanConfig::default()
            },
            seed,
            max_seconds: 90.0,
        };
        run_study_episode_probed(
            scene.clone(),
            &model,
            &Driver::Planner,
            &config,
            |_, _| {},
            Some(&mut probe),
        )
        .expect("episode");
        agreement.push(model_world_agreement(&task, &steps));
        planted.push(model_world_agreement(&old_clock, &steps));
    }
    println!("agreement: measured clock {agreement:?}, the first release's clock {planted:?}");
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (a, p) = (mean(&agreement), mean(&planted));
    assert!(
        a >= 0.7,
        "the model predicts the world's next situation too rarely: {a:.2}"
    );
    assert!(
        a - p >= 0.1,
        "the test cannot tell the clocks apart: {a:.2} vs {p:.2}"
    );
}
