//! AR-DESPOT, the enumerable-state MDP values and bounds, and the problems written only
//! against the public trait (Tiger with 3 doors, Tag).

mod common;

use std::sync::Arc;
use virtuesim::pomdp::FilterMethod;
use virtuesim::pomdp::bench::PlannerKind;
use virtuesim::pomdp::bench::single::{LeafKind, ProblemKind, SingleOptions, run_single};
use virtuesim::pomdp::problems::tag::{TAG_CELLS, Tag, TagAction, TagState};
use virtuesim::pomdp::problems::tiger::Tiger;
use virtuesim::pomdp::problems::tiger_n::{DoorAction, TigerDoors};
use virtuesim::pomdp::{
    BlindDefault, Despot, DespotConfig, EnumerableStates, MdpUpper, MdpValue, ModeDefault,
    ParticleFilter, Policy, Pomdp, QmdpBeliefLeaf, QmdpDefault, Reward, RolloutPolicy, Simulator,
    WeightedParticles, mean_and_se,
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
    let sim = Simulator::<TigerDoors>::new(20, ParticleFilter::new(300, FilterMethod::Importance));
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
    let b = ParticleFilter::new(200, FilterMethod::Importance).initial_belief(&t, &mut rng);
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
        (ProblemKind::Tag, PlannerKind::Pomcp, LeafKind::Belief),
        (ProblemKind::Tiger3, PlannerKind::PftDpw, LeafKind::Belief),
        (ProblemKind::RockSample, PlannerKind::Despot, LeafKind::Mdp),
        (ProblemKind::Tag, PlannerKind::Despot, LeafKind::Mode),
        (ProblemKind::Tiger3, PlannerKind::Despot, LeafKind::Mdp),
        (ProblemKind::Tag, PlannerKind::Despot, LeafKind::Alpha),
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
            default_steps: matches!(leaf, LeafKind::Mdp | LeafKind::Mode).then_some(3),
            // Lazy where the default is simulated, except on the one row kept eager.
            lazy_default: problem != ProblemKind::RockSample,
            alpha_beliefs: 100,
            ..SingleOptions::default()
        };
        let rep = run_single(&opts, |_| {}).unwrap();
        assert_eq!(rep.row.episodes, 3);
        assert_eq!(rep.row.planner, planner.name());
        assert!(rep.row.mean_discounted_return.is_finite());
        let json = serde_json::to_string(&rep).unwrap();
        assert!(json.contains("\"depletions\""), "{json}");
        let lazy = opts.lazy_default
            && planner == PlannerKind::Despot
            && matches!(leaf, LeafKind::Mdp | LeafKind::Mode);
        assert_eq!(
            rep.row.budget.contains("lazy default"),
            lazy,
            "{}",
            rep.row.budget
        );
        assert_eq!(
            rep.alpha_vectors.is_some(),
            leaf == LeafKind::Alpha,
            "{json}"
        );
    }
}

/// A QMDP default policy cut after 0 steps is valued entirely by its tail, the best blind
/// policy: every root value equals the blind lower bound's. Cut after some steps the bound
/// is that of a real policy (QMDP then blind), so it is at least the blind one at the root
/// (QMDP opens no door at an uncertain belief, blind policies listen forever).
#[test]
fn despot_default_steps_hand_over_to_the_tail_value() {
    let v = tiger3_values();
    /// The root's action values after 30 trials with lower bound `lower`.
    fn root_values<L: virtuesim::pomdp::DefaultPolicy<TigerDoors>>(
        lower: L,
        v: &Arc<MdpValue<DoorAction>>,
        default_steps: Option<usize>,
    ) -> Vec<f64> {
        let cfg = DespotConfig {
            scenarios: 200,
            default_steps,
            ..DespotConfig::with_trials(30)
        };
        let mut p =
            Despot::with_bounds(TigerDoors::new(3), cfg, lower, MdpUpper::new(v.clone())).unwrap();
        let d = p
            .decide(&belief_of(&[0, 1, 2]), &mut SimRng::seed_from_u64(3))
            .unwrap();
        d.diagnostics
            .unwrap()
            .actions
            .iter()
            .map(|a| a.value)
            .collect()
    }
    let cut0 = root_values(QmdpDefault::new(v.clone()), &v, Some(0));
    let cut5 = root_values(QmdpDefault::new(v.clone()), &v, Some(5));
    let blind_values = root_values(BlindDefault::new(v.clone()), &v, None);
    assert_eq!(cut0.len(), blind_values.len());
    for (a, b) in cut0.iter().zip(&blind_values) {
        assert!(
            (a - b).abs() < 1e-9,
            "cut at 0 {cut0:?} vs blind {blind_values:?}"
        );
    }
    let best = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        best(&cut5) >= best(&blind_values) - 1e-9,
        "{cut5:?} vs {blind_values:?}"
    );
}

/// The generic belief-tracking leaf follows Bayes' rule along the simulated history and
/// values the leaf at QMDP's value of that belief, not at one sampled state's.
#[test]
fn qmdp_belief_leaf_tracks_the_belief_and_values_it_by_qmdp() {
    let t = TigerDoors::new(3);
    let v = tiger3_values();
    let mut leaf = QmdpBeliefLeaf::new(t.clone(), v.clone());
    leaf.begin_search(&belief_of(&[0, 1, 2]));
    assert!(RolloutPolicy::<u8, DoorAction, Option<u8>>::follows_tree(
        &leaf
    ));
    let qmdp = |b: &[f64]| -> f64 {
        let mut legal = Vec::new();
        t.legal_actions(&0, &mut legal);
        legal
            .iter()
            .map(|a| (0..3).map(|i| b[i] * v.q_at(i, a).unwrap()).sum::<f64>())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    RolloutPolicy::<u8, DoorAction, Option<u8>>::start(&mut leaf, &0);
    let uniform = leaf.belief_value().unwrap();
    assert!((uniform - qmdp(&[1.0 / 3.0; 3])).abs() < 1e-9);
    // One listen heard at door 0: Bayes gives 0.85 / (0.85 + 2 · 0.075) = 0.85 there.
    let o = Some(0u8);
    let hit = t
        .observation_likelihood(&0, &DoorAction::Listen, &0, &o)
        .unwrap();
    let miss = t
        .observation_likelihood(&1, &DoorAction::Listen, &1, &o)
        .unwrap();
    RolloutPolicy::<u8, DoorAction, Option<u8>>::observe(&mut leaf, &DoorAction::Listen, &o);
    let p0 = hit / (hit + 2.0 * miss);
    assert!((p0 - 0.85).abs() < 1e-9, "{p0}");
    let expected = qmdp(&[p0, (1.0 - p0) / 2.0, (1.0 - p0) / 2.0]);
    assert!((leaf.belief_value().unwrap() - expected).abs() < 1e-9);
    assert!(
        leaf.belief_value().unwrap() != uniform,
        "the update changed nothing"
    );
    // A new simulation starts again from the root belief.
    RolloutPolicy::<u8, DoorAction, Option<u8>>::start(&mut leaf, &0);
    assert!((leaf.belief_value().unwrap() - uniform).abs() < 1e-12);
    // Less optimistic than one sampled state's V_MDP.
    assert!(
        uniform < v.value_at(0) - 1.0,
        "{uniform} vs {}",
        v.value_at(0)
    );
}

/// The blind bound's fast path (flat rows, one kind check per state) gives what summing
/// `blind_at` per action gives, for states that share their actions and for states that do
/// not (RockSample's legal actions depend on the cell).
#[test]
fn blind_bound_fast_path_equals_the_per_action_sum() {
    use virtuesim::pomdp::DefaultPolicy;
    use virtuesim::pomdp::problems::rock_sample::{RockSample, RockState};
    let rs = RockSample::rs_7_8();
    let v = Arc::new(
        MdpValue::solve(&rs, 1, 1e-6, 10_000, &mut SimRng::seed_from_u64(1))
            .with_blind(1e-6, 10_000),
    );
    let at = |x, y, good| RockState { x, y, good };
    let same_cell: Vec<RockState> = (0..40).map(|g| at(2, 0, g * 5)).collect();
    let mixed: Vec<RockState> = (0..40).map(|g| at((g % 3) as u8, 0, g * 5)).collect();
    for states in [&same_cell, &mixed] {
        let mut legal = Vec::new();
        rs.legal_actions(&states[0], &mut legal);
        let got = BlindDefault::new(v.clone())
            .closed_form(&rs, states, &legal, usize::MAX)
            .expect("a blind value");
        let mut best: Option<(f64, usize)> = None;
        for (j, a) in legal.iter().enumerate() {
            let per: Option<f64> = states
                .iter()
                .map(|s| v.blind_at(rs.state_index(s).unwrap(), a))
                .sum();
            if let Some(sum) = per {
                let mean = sum / states.len() as f64;
                if best.is_none_or(|(b, _)| mean > b) {
                    best = Some((mean, j));
                }
            }
        }
        let want = best.expect("some action legal everywhere");
        assert_eq!(got.1, want.1, "{:?} vs {want:?}", got);
        assert!((got.0 - want.0).abs() < 1e-9, "{:?} vs {want:?}", got);
    }
}

/// The most-likely-state policy acts on the set's most frequent state, not on its first:
/// with the tiger behind door 1 in two of three states it opens door 0 (the first safe
/// door of state 1), where acting on the first state (door 0) would open door 1. An even
/// split goes to the smallest state index. POMCP has no default policy to give it to.
#[test]
fn mode_default_acts_on_the_most_frequent_state() {
    use virtuesim::pomdp::DefaultPolicy;
    let t = TigerDoors::new(3);
    let mut mode = ModeDefault::new(tiger3_values());
    let mut legal = Vec::new();
    t.legal_actions(&0, &mut legal);
    let mut rng = SimRng::seed_from_u64(3);
    let mut act = |states: &[u8]| mode.action(&t, states, &legal, &mut rng);
    assert_eq!(act(&[0, 1, 1]), DoorAction::Open(0));
    assert_eq!(act(&[0, 2, 1, 2]), DoorAction::Open(0));
    assert_eq!(act(&[1, 0]), DoorAction::Open(1));
    let opts = SingleOptions {
        planner: PlannerKind::Pomcp,
        leaf: LeafKind::Mode,
        ..SingleOptions::default()
    };
    let err = run_single(&opts, |_| {}).unwrap_err().to_string();
    assert!(err.contains("DESPOT"), "{err}");
}

/// QMDP's upper bound of a set takes one action for all its states: at the uniform 3-door
/// belief that is listening (189), below the informed agent's 200 that the MDP bound gives
/// (198 over 90 steps),
/// and still above the belief's optimal value (37.63). On one state the two agree.
#[test]
fn qmdp_upper_bound_is_tighter_than_the_mdp_one_and_still_above_the_optimum() {
    use virtuesim::pomdp::{QmdpUpper, UpperBound};
    let t = TigerDoors::new(3);
    let v = tiger3_values();
    let (q, m) = (QmdpUpper::new(v.clone()), MdpUpper::new(v));
    let uniform = [0u8, 1, 2];
    let (qu, mu) = (
        q.upper_mean(&t, &uniform, 90),
        m.upper_mean(&t, &uniform, 90),
    );
    assert!((qu - 189.0).abs() < 1e-6, "{qu}");
    // 200, capped at the trivial bound over 90 steps, 10 (1 − 0.95^90) / 0.05 = 198.02.
    assert!((mu - 198.02).abs() < 0.01, "{mu}");
    assert!(qu >= 37.63);
    assert!((q.upper_mean(&t, &[1], 90) - m.upper_mean(&t, &[1], 90)).abs() < 1e-9);
    let opts = SingleOptions {
        upper: "qmdp".parse().unwrap(),
        sims: Some(5),
        episodes: 2,
        max_steps: 5,
        scenarios: 30,
        ..SingleOptions::default()
    };
    let rep = run_single(&opts, |_| {}).unwrap();
    assert!(
        rep.row.budget.contains("QMDP upper bound"),
        "{}",
        rep.row.budget
    );
    // QMDP is the default; `mdp` asks for the looser bound.
    assert_eq!(SingleOptions::default().upper, opts.upper);
    let mdp = SingleOptions {
        upper: "mdp".parse().unwrap(),
        ..opts.clone()
    };
    let rep = run_single(&mdp, |_| {}).unwrap();
    assert!(!rep.row.budget.contains("QMDP"), "{}", rep.row.budget);
    assert!(
        "pbvi"
            .parse::<virtuesim::pomdp::bench::single::UpperKind>()
            .is_err()
    );
}

/// The 3-door bench row is judged on the belief-expected return: it must have the realised
/// return's mean (unbiased: a missed reset after an opening breaks that) with much less of
/// its noise, under a policy that opens doors often.
#[test]
fn door_belief_expected_return_has_the_realised_mean_with_less_noise() {
    use virtuesim::pomdp::RandomPolicy;
    use virtuesim::pomdp::bench::score_tiger_doors;
    let t = TigerDoors::new(3);
    let sim = Simulator::<TigerDoors>::new(30, ParticleFilter::new(50, FilterMethod::Importance));
    let root = SimRng::seed_from_u64(11);
    let (mut realised, mut expected, mut diff) = (Vec::new(), Vec::new(), Vec::new());
    for e in 0..3000 {
        let h = sim
            .run_episode(&t, &mut RandomPolicy::new(t.clone()), &mut root.fork(e))
            .unwrap();
        let x = score_tiger_doors(&t, &h).belief_expected_return;
        realised.push(h.discounted_return);
        expected.push(x);
        diff.push(h.discounted_return - x);
    }
    let (rm, rse) = mean_and_se(&realised);
    let (em, ese) = mean_and_se(&expected);
    let (dm, dse) = mean_and_se(&diff);
    assert!(
        dm.abs() < 3.0 * dse,
        "realised {rm} vs expected {em}: {dm} ± {dse}"
    );
    assert!(ese < rse / 2.0, "s.e. expected {ese} vs realised {rse}");
}

/// By hand: hearing door 0 makes it 0.85 likely (the others 0.075 each), so opening door 1
/// then is worth 0.075 · (−100) + 0.925 · 10 = 1.75, one step later.
#[test]
fn door_belief_expected_return_follows_the_posterior() {
    use virtuesim::pomdp::History;
    use virtuesim::pomdp::bench::score_tiger_doors;
    let t = TigerDoors::new(3);
    let step = |action, observation| common::recorded_step(0u8, action, observation);
    let h = History {
        steps: vec![
            step(DoorAction::Listen, Some(0)),
            step(DoorAction::Open(1), None),
            step(DoorAction::Open(0), None),
        ],
        final_state: 0,
        terminated: false,
        discounted_return: 0.0,
        undiscounted_return: 0.0,
        discounted_components: vec![0.0, 0.0],
    };
    let got = score_tiger_doors(&t, &h).belief_expected_return;
    // After the opening the belief is uniform again: door 0 is worth (−100 + 2 · 10) / 3.
    let want = -1.0 + 0.95 * 1.75 + 0.95f64.powi(2) * (-80.0 / 3.0);
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
}

/// `filter_particles` reaches the agent's filter: with one particle the 3-door Tiger's
/// belief is a single door held for certain, so DESPOT opens without listening and loses
/// what listening earns; 0 particles is an error that says what to give instead.
#[test]
fn one_row_bench_filter_particles_reach_the_belief_and_zero_is_refused() {
    let row = |filter_particles: usize| {
        let opts = SingleOptions {
            problem: ProblemKind::Tiger3,
            planner: PlannerKind::Despot,
            leaf: LeafKind::Blind,
            sims: Some(20),
            episodes: 40,
            max_steps: 20,
            scenarios: 100,
            filter_particles,
            ..SingleOptions::default()
        };
        run_single(&opts, |_| {})
    };
    let expected = |n| row(n).unwrap().row.belief_expected_return;
    let (one, many) = (expected(1), expected(300));
    assert!(
        one.0 + 3.0 * one.1 + 3.0 * many.1 < many.0,
        "1 particle {one:?} is not worse than 300 particles {many:?}"
    );
    match row(0) {
        Err(virtuesim::pomdp::PomdpError::InvalidConfig(m)) => {
            assert!(m.contains("at least 1"), "{m}")
        }
        other => panic!("expected an InvalidConfig error, got {other:?}"),
    }
}

/// The one-row bench's control variate (the true start state's MDP value): on RockSample
/// it rests on the right mean (the exact mean over the 256 equally likely rock patterns at
/// the start cell), explains much of the rows' spread, and narrows both returns' standard
/// errors without moving their means by more than the noise; on the 3-door Tiger, where
/// every door's MDP value is the same, there is none. Reading the value off the episode's
/// last state instead of its first (planted) leaves no variation to regress on and fails.
#[test]
fn one_row_bench_control_variate_rests_on_the_start_states_exact_mean() {
    use virtuesim::pomdp::problems::rock_sample::{RockSample, RockState};
    let opts = SingleOptions {
        problem: ProblemKind::RockSample,
        planner: PlannerKind::Despot,
        leaf: LeafKind::Blind,
        sims: Some(5),
        episodes: 60,
        scenarios: 50,
        ..SingleOptions::default()
    };
    let rep = run_single(&opts, |_| {}).unwrap();
    let cv = rep.control_variate.expect("RockSample's start values vary");
    let rs = RockSample::rs_7_8();
    let v = MdpValue::solve(&rs, 1, 1e-6, 10_000, &mut SimRng::seed_from_u64(1));
    let exact = (0..256u16)
        .map(|good| {
            let s = RockState {
                x: rs.start.0,
                y: rs.start.1,
                good,
            };
            v.value(&rs, &s)
        })
        .sum::<f64>()
        / 256.0;
    let (mu, mu_se) = cv.control_mean;
    assert!(
        (mu - exact).abs() < 4.0 * mu_se,
        "μ {mu} ± {mu_se}, exact {exact}"
    );
    let raw = [
        (rep.row.mean_discounted_return, rep.row.standard_error),
        rep.row.belief_expected_return,
    ];
    for ((m, se), adj) in raw.into_iter().zip([cv.realised, cv.belief_expected]) {
        assert!(adj.correlation > 0.6, "{adj:?}");
        assert!(adj.standard_error < 0.8 * se, "{adj:?} against {se}");
        assert!((adj.mean - m).abs() < 3.0 * se, "{adj:?} against {m}");
    }
    let tiger = SingleOptions {
        problem: ProblemKind::Tiger3,
        sims: Some(5),
        episodes: 10,
        max_steps: 10,
        scenarios: 50,
        ..SingleOptions::default()
    };
    assert_eq!(run_single(&tiger, |_| {}).unwrap().control_variate, None);
}
