//! AR-DESPOT, the enumerable-state MDP values and bounds, and the problems written only
//! against the public trait (Tiger with 3 doors, Tag).

use std::sync::Arc;
use virtuesim::pomdp::bench::PlannerKind;
use virtuesim::pomdp::bench::single::{LeafKind, ProblemKind, SingleOptions, run_single};
use virtuesim::pomdp::problems::tag::{TAG_CELLS, Tag, TagAction, TagState};
use virtuesim::pomdp::problems::tiger::Tiger;
use virtuesim::pomdp::problems::tiger_n::{DoorAction, TigerDoors};
use virtuesim::pomdp::{
    BlindDefault, Despot, DespotConfig, EnumerableStates, MdpUpper, MdpValue, ParticleFilter,
    Policy, Pomdp, QmdpDefault, Reward, Simulator, WeightedParticles, mean_and_se,
};
use virtuesim::rng::SimRng;

fn tiger3_values() -> Arc<MdpValue<DoorAction>> {
    let t = TigerDoors::new(3);
    Arc::new(
        MdpValue::solve(&t, 1, 1e-9, 10_000, &mut SimRng::seed_from_u64(1))
            .with_blind(1e-9, 10_000),
    )
}

fn tiger3_despot(
    trials: u64,
) -> Despot<TigerDoors, BlindDefault<DoorAction>, MdpUpper<DoorAction>> {
    let v = tiger3_values();
    let cfg = DespotConfig {
        scenarios: 200,
        ..DespotConfig::with_trials(trials)
    };
    Despot::with_bounds(
        TigerDoors::new(3),
        cfg,
        BlindDefault::new(v.clone()),
        MdpUpper::new(v),
    )
    .unwrap()
}

fn belief_of(doors: &[u8]) -> WeightedParticles<u8> {
    WeightedParticles::uniform(doors.iter().copied().cycle().take(300).collect())
}

#[test]
fn tiger3_mdp_values_are_those_of_an_informed_agent_and_of_listening_forever() {
    let v = tiger3_values();
    for s in 0..3 {
        // Informed: a safe door every step, 10 / (1 − 0.95).
        assert!((v.value_at(s) - 200.0).abs() < 1e-6, "{}", v.value_at(s));
        assert!((v.q_at(s, &DoorAction::Listen).unwrap() - 189.0).abs() < 1e-6);
        // Listening forever: −1 / (1 − 0.95); the tiger's door forever is far worse.
        assert!((v.blind_at(s, &DoorAction::Listen).unwrap() + 20.0).abs() < 1e-6);
        assert!(v.blind_at(s, &DoorAction::Open(s as u8)).unwrap() < -20.0);
    }
}

#[test]
fn sampled_transitions_approach_the_exact_model_on_tag() {
    let exact = MdpValue::solve(&Tag, 1, 1e-9, 10_000, &mut SimRng::seed_from_u64(2));
    /// Tag without its exact model: value iteration must sample `step`.
    #[derive(Clone)]
    struct Sampled;
    impl Pomdp for Sampled {
        type State = TagState;
        type Action = TagAction;
        type Observation = <Tag as Pomdp>::Observation;
        fn initial_state(&self, r: &mut SimRng) -> TagState {
            Tag.initial_state(r)
        }
        fn step(
            &self,
            s: &TagState,
            a: &TagAction,
            r: &mut SimRng,
        ) -> virtuesim::pomdp::Step<TagState, Self::Observation> {
            Tag.step(s, a, r)
        }
        fn legal_actions(&self, s: &TagState, out: &mut Vec<TagAction>) {
            Tag.legal_actions(s, out)
        }
        fn discount(&self) -> f64 {
            0.95
        }
        fn reward_range(&self) -> (f64, f64) {
            (-10.0, 10.0)
        }
    }
    impl EnumerableStates for Sampled {
        fn states(&self) -> Vec<TagState> {
            Tag.states()
        }
        fn state_index(&self, s: &TagState) -> Option<usize> {
            Tag.state_index(s)
        }
    }
    let sampled = MdpValue::solve(&Sampled, 400, 1e-9, 10_000, &mut SimRng::seed_from_u64(3));
    let mut worst: f64 = 0.0;
    for i in 0..Tag.states().len() {
        worst = worst.max((exact.value_at(i) - sampled.value_at(i)).abs());
    }
    assert!(worst < 0.5, "sampled MDP differs from exact by {worst}");
    // Together, tagging is the best an informed robot can do.
    let s = TagState {
        robot: 4,
        opponent: 4,
    };
    let i = Tag.state_index(&s).unwrap();
    assert!((exact.value_at(i) - 10.0).abs() < 1e-9);
}

#[test]
fn tag_map_and_opponent_moves_are_well_formed() {
    let mut seen = std::collections::BTreeSet::new();
    for c in 0..TAG_CELLS {
        let (x, y) = Tag::cell_xy(c);
        assert_eq!(Tag::cell_at(x, y), Some(c));
        seen.insert((x, y));
        for r in 0..TAG_CELLS {
            let total: f64 = Tag::opponent_moves(r, c).iter().map(|m| m.1).sum();
            assert!((total - 1.0).abs() < 1e-12, "{r} {c}: {total}");
        }
    }
    assert_eq!(seen.len(), 29);
    let b = Tag::belief_given_start(
        &TagState {
            robot: 7,
            opponent: 0,
        },
        58,
    );
    assert!(b.particles().iter().all(|s| s.robot == 7));
    assert_eq!(b.probability(|s| s.opponent == 3), Some(2.0 / 58.0));
}

#[test]
fn despot_listens_when_unsure_and_opens_a_safe_door_when_sure() {
    let mut rng = SimRng::seed_from_u64(5);
    let mut p = tiger3_despot(300);
    let d = p.decide(&belief_of(&[0, 1, 2]), &mut rng).unwrap();
    assert_eq!(d.action, DoorAction::Listen);
    let d = p.decide(&belief_of(&[2]), &mut rng).unwrap();
    assert!(
        matches!(d.action, DoorAction::Open(0) | DoorAction::Open(1)),
        "{:?}",
        d.action
    );
    let diag = d.diagnostics.unwrap();
    assert_eq!(diag.planner, "despot");
    assert_eq!(diag.component_names, vec!["listen", "door"]);
    for a in &diag.actions {
        let sum: f64 = a.components.iter().sum();
        assert!((sum - a.value).abs() < 1e-9, "{a:?}");
    }
}

#[test]
fn despot_is_deterministic_given_the_seed_and_its_lower_bound_only_rises_with_trials() {
    let b = belief_of(&[0, 0, 1, 2]);
    let run = |trials| {
        let mut p = tiger3_despot(trials);
        let mut d = p.decide(&b, &mut SimRng::seed_from_u64(9)).unwrap();
        d.diagnostics.as_mut().unwrap().wall_time_ms = 0.0;
        d
    };
    assert_eq!(run(100), run(100));
    let best = |t| {
        run(t)
            .diagnostics
            .unwrap()
            .actions
            .iter()
            .map(|a| a.value)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let (few, many) = (best(5), best(400));
    assert!(many >= few - 1e-9, "{few} -> {many}");
    assert!(
        many > few + 0.1,
        "the search should improve on the default policy: {few} -> {many}"
    );
}

#[test]
fn despot_beats_listening_forever_on_tiger3_episodes() {
    let sim = Simulator::<TigerDoors>::new(20, ParticleFilter::new(300));
    let mut rng = SimRng::seed_from_u64(13);
    let mut p = tiger3_despot(100);
    let returns: Vec<f64> = (0..30)
        .map(|_| {
            sim.run_episode(&TigerDoors::new(3), &mut p, &mut rng)
                .unwrap()
                .discounted_return
        })
        .collect();
    let (m, se) = mean_and_se(&returns);
    // Listening forever earns −(1 − 0.95^20)/0.05 ≈ −12.8 over 20 steps.
    assert!(m > 5.0, "despot {m:.2} ± {se:.2}");
}

#[test]
fn a_root_belief_reward_is_counted_in_its_component() {
    let mut p = tiger3_despot(50).with_belief_reward(Arc::new(
        |_: &WeightedParticles<u8>, a: &DoorAction| {
            let r = if *a == DoorAction::Listen { 500.0 } else { 0.0 };
            Reward::zero(2).with(0, r)
        },
    ));
    let d = p
        .decide(&belief_of(&[1]), &mut SimRng::seed_from_u64(3))
        .unwrap();
    assert_eq!(d.action, DoorAction::Listen);
    let listen = &d.diagnostics.unwrap().actions[0];
    assert!(listen.components[0] >= 500.0 - 1e-9, "{listen:?}");
}

#[test]
fn qmdp_default_policy_and_random_bounds_plan_on_two_door_tiger() {
    let t = Tiger::default();
    let v = Arc::new(MdpValue::solve(
        &t,
        64,
        1e-9,
        10_000,
        &mut SimRng::seed_from_u64(4),
    ));
    let cfg = DespotConfig {
        scenarios: 100,
        max_depth: Some(20),
        ..DespotConfig::with_trials(50)
    };
    let mut q = Despot::with_bounds(
        t.clone(),
        cfg.clone(),
        QmdpDefault::new(v.clone()),
        MdpUpper::new(v),
    )
    .unwrap();
    let mut r = Despot::new(t.clone(), cfg).unwrap();
    let mut rng = SimRng::seed_from_u64(8);
    let b = ParticleFilter::new(200).initial_belief(&t, &mut rng);
    for p in [&mut q as &mut dyn Policy<Tiger>, &mut r] {
        let d = p.decide(&b, &mut rng).unwrap();
        assert_eq!(
            d.action,
            virtuesim::pomdp::problems::tiger::TigerAction::Listen
        );
    }
}

#[test]
fn one_row_bench_runs_every_problem_and_reports_depletions() {
    for (problem, planner, leaf) in [
        (ProblemKind::Tiger3, PlannerKind::Pomcp, LeafKind::Mdp),
        (ProblemKind::Tag, PlannerKind::Despot, LeafKind::Blind),
        (
            ProblemKind::RockSample,
            PlannerKind::Despot,
            LeafKind::Random,
        ),
        (ProblemKind::Tiger, PlannerKind::PftDpw, LeafKind::Random),
    ] {
        let opts = SingleOptions {
            problem,
            planner,
            leaf,
            sims: Some(20),
            episodes: 3,
            max_steps: 8,
            scenarios: 30,
            filter_particles: 200,
            ..SingleOptions::default()
        };
        let rep = run_single(&opts, |_| {}).unwrap();
        assert_eq!(rep.row.episodes, 3);
        assert_eq!(rep.row.planner, planner.name());
        assert!(rep.row.mean_discounted_return.is_finite());
        let json = serde_json::to_string(&rep).unwrap();
        assert!(json.contains("\"depletions\""), "{json}");
    }
}
