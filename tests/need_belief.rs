//! The robot's belief over the human's needs in the physics world, updated per human move:
//! a question and a search raise the belief in that need; a move that shows no need for a
//! kind leaves it low; hypotheses are never lost to one odd move.

mod common;

use virtuesim::rng::SimRng;
use virtuesim::task::{
    GazeAt, HumanMove, Loc, NeedBelief, Place, TaskModel, TaskState, apply_move,
};

fn task() -> TaskModel {
    virtuesim::episode::task_model(&common::default_scene()).expect("task model")
}

fn kind(task: &TaskModel, name: &str) -> usize {
    task.spec
        .kind_names
        .iter()
        .position(|n| n == name)
        .expect("kind in the default scene")
}

#[test]
fn the_prior_is_enumerated_and_matches_the_scene_probability() {
    let task = task();
    let b = NeedBelief::from_prior(&task, 4096, &mut SimRng::seed_from_u64(1));
    let expected: usize = task.spec.need_max.iter().map(|&m| m as usize + 1).product();
    assert_eq!(b.len(), expected, "every K_h the prior allows");
    let p = task.spec.human_model.prior_need_probability as f64;
    let start = task.true_initial_state();
    for (k, pk) in b.p_missing(&task.spec, &start).iter().enumerate() {
        if task.spec.need_max[k] > 0 {
            assert!((pk - p).abs() < 1e-9, "kind {k}: {pk} vs prior {p}");
        }
    }
}

#[test]
fn asking_for_a_kind_at_the_shared_table_makes_the_need_likely() {
    let task = task();
    let spec = &task.spec;
    let mut rng = SimRng::seed_from_u64(2);
    let mut b = NeedBelief::from_prior(&task, 4096, &mut rng);
    // (The default scene's human asks only about what lies in the shared area: the bolts.)
    let bolt = kind(&task, "bolt");
    // The human stands at the shared table, its own parts collected as far as it needs them.
    let mut before: TaskState = task.true_initial_state();
    before.human.place = Place::Shared;
    before.human.gaze = GazeAt::Shared;
    let mut after = before.clone();
    apply_move(spec, &mut after, HumanMove::Ask(bolt as u8));
    let p_before = b.p_missing(spec, &before)[bolt];
    b.observe_move(spec, &before, &after, 19, &mut rng);
    let p_after = b.p_missing(spec, &after)[bolt];
    assert!(p_before < 0.6, "prior {p_before}");
    assert!(
        p_after > 0.8 && p_after > p_before + 0.3,
        "after asking: {p_after}"
    );
}

#[test]
fn walking_back_to_the_bench_with_nothing_lowers_the_unreachable_need() {
    let task = task();
    let spec = &task.spec;
    let mut rng = SimRng::seed_from_u64(3);
    let mut b = NeedBelief::from_prior(&task, 4096, &mut rng);
    let screwdriver = kind(&task, "screwdriver");
    // Every part the human can reach is already in its kit or gone: a human that still needs
    // something unreachable would stay and look or ask; one that walks back needs nothing.
    let mut before = task.true_initial_state();
    for (i, l) in before.loc.iter_mut().enumerate() {
        if *l == Loc::Area(spec.shared) || *l == Loc::Area(spec.human_resources) {
            let _ = i;
            *l = Loc::Area(spec.human_kit);
        }
    }
    before.human.place = Place::Shared;
    let mut after = before.clone();
    apply_move(spec, &mut after, HumanMove::WalkTo(Place::Bench));
    let p0 = b.p_missing(spec, &before)[screwdriver];
    b.observe_move(spec, &before, &after, 3, &mut rng);
    let p1 = b.p_missing(spec, &after)[screwdriver];
    assert!(p1 < 0.5 * p0, "screwdriver need {p0} -> {p1}");
    assert!(p1 > 0.0, "the hypothesis is weakened, not lost");
}

#[test]
fn the_update_is_deterministic_for_a_seed() {
    let task = task();
    let spec = &task.spec;
    let run = |seed| {
        let mut rng = SimRng::seed_from_u64(seed);
        let mut b = NeedBelief::from_prior(&task, 4096, &mut rng);
        let before = task.true_initial_state();
        let mut after = before.clone();
        apply_move(spec, &mut after, HumanMove::Look(GazeAt::RobotResources));
        b.observe_move(spec, &before, &after, 12, &mut rng);
        b
    };
    assert_eq!(run(7), run(7));
}
