//! RockSample: both planners must clearly beat walking straight to the exit.

mod common;

use virtuesim::pomdp::FilterMethod;
use virtuesim::pomdp::problems::rock_sample::{
    RockAction, RockRolloutMode, RockSample, RockSampleRollout, RockState,
};
use virtuesim::pomdp::{
    ParticleFilter, PftDpwConfig, Pftdpw, Policy, Pomcp, PomcpConfig, Pomdp, Simulator, mean_and_se,
};
use virtuesim::rng::SimRng;

fn evaluate(
    problem: &RockSample,
    policy: &mut dyn Policy<RockSample>,
    episodes: usize,
    seed: u64,
) -> (f64, f64) {
    let sim = Simulator::<RockSample>::new(60, ParticleFilter::new(300, FilterMethod::Importance));
    let mut rng = SimRng::seed_from_u64(seed);
    let returns: Vec<f64> = (0..episodes)
        .map(|_| {
            sim.run_episode(problem, policy, &mut rng)
                .unwrap()
                .discounted_return
        })
        .collect();
    mean_and_se(&returns)
}

#[test]
fn model_follows_the_standard_definition() {
    let rs = RockSample::rs_7_8();
    let mut rng = SimRng::seed_from_u64(1);
    let s = rs.initial_state(&mut rng);
    assert_eq!((s.x, s.y), (0, 3));
    assert_eq!(rs.rocks.len(), 8);
    assert!((rs.check_accuracy(2, 0, 0) - 1.0).abs() < 1e-12);
    assert!((rs.check_accuracy(0, 0, 0) - 0.5 * (1.0 + 2f64.powf(-2.0 / 20.0))).abs() < 1e-12);
    // Sampling a good rock pays 10 and turns it bad; sampling again costs 10.
    let on_rock = RockState {
        x: 0,
        y: 1,
        good: 0b10,
    };
    let st = rs.step(&on_rock, &RockAction::Sample, &mut rng);
    assert_eq!(st.reward.components(), &[10.0, 0.0]);
    assert_eq!(st.next_state.good, 0);
    assert_eq!(
        rs.step(&st.next_state, &RockAction::Sample, &mut rng)
            .reward
            .total(),
        -10.0
    );
    // Exiting east pays 10 and ends the episode; west at the edge is a no-op.
    let east = RockState {
        x: 6,
        y: 3,
        good: 0,
    };
    let st = rs.step(&east, &RockAction::East, &mut rng);
    assert!(st.terminal && st.reward.total() == 10.0);
    let mut legal = Vec::new();
    rs.legal_actions(
        &RockState {
            x: 0,
            y: 0,
            good: 0,
        },
        &mut legal,
    );
    assert!(!legal.contains(&RockAction::West) && !legal.contains(&RockAction::South));
    assert!(!legal.contains(&RockAction::Sample));
    assert_eq!(
        legal
            .iter()
            .filter(|a| matches!(a, RockAction::Check(_)))
            .count(),
        8
    );
}

#[test]
fn pomcp_beats_exit_immediately_on_rocksample_4_4() {
    let rs = RockSample::rs_4_4();
    let exit = rs.exit_immediately_return();
    let ro = RockSampleRollout::new(rs.clone(), RockRolloutMode::GreedyKnown);
    let mut p = Pomcp::with_rollout(rs.clone(), PomcpConfig::with_simulations(2000), ro).unwrap();
    let (m, se) = evaluate(&rs, &mut p, 40, 3);
    eprintln!("rs(4,4) pomcp {m:.2} ± {se:.2}, exit {exit:.2}");
    assert!(
        m > exit + 3.0 && m - 2.0 * se > exit,
        "pomcp {m} ± {se} vs exit {exit}"
    );
}

#[test]
fn pft_dpw_beats_exit_immediately_on_rocksample_4_4() {
    let rs = RockSample::rs_4_4();
    let exit = rs.exit_immediately_return();
    let ro = RockSampleRollout::new(rs.clone(), RockRolloutMode::GreedyKnown);
    let mut p = Pftdpw::with_rollout(rs.clone(), PftDpwConfig::with_simulations(1000), ro).unwrap();
    let (m, se) = evaluate(&rs, &mut p, 30, 4);
    eprintln!("rs(4,4) pft-dpw {m:.2} ± {se:.2}, exit {exit:.2}");
    assert!(
        m > exit + 3.0 && m - 2.0 * se > exit,
        "pft-dpw {m} ± {se} vs exit {exit}"
    );
}

#[test]
fn reward_components_sum_to_values() {
    let rs = RockSample::rs_7_8();
    let mut rng = SimRng::seed_from_u64(8);
    let b = ParticleFilter::new(200, FilterMethod::Importance).initial_belief(&rs, &mut rng);
    let ro = RockSampleRollout::new(rs.clone(), RockRolloutMode::Observed);
    let d1 = Pomcp::with_rollout(rs.clone(), PomcpConfig::with_simulations(2000), ro.clone())
        .unwrap()
        .plan(&b, &mut rng)
        .unwrap()
        .diagnostics
        .unwrap();
    let d2 = Pftdpw::with_rollout(rs.clone(), PftDpwConfig::with_simulations(500), ro)
        .unwrap()
        .plan(&b, &mut rng)
        .unwrap()
        .diagnostics
        .unwrap();
    for d in [d1, d2] {
        assert_eq!(d.component_names, vec!["sample", "exit"]);
        let mut any_exit = false;
        for a in &d.actions {
            assert_eq!(a.components.len(), 2);
            let sum: f64 = a.components.iter().sum();
            assert!(
                (sum - a.value).abs() < 1e-6 * (1.0 + a.value.abs()),
                "{} {:?}",
                d.planner,
                a
            );
            any_exit |= a.components[1] > 0.0;
        }
        assert!(
            any_exit,
            "the exit term should show up in some action's value"
        );
        assert!(d.component_values("exit").is_some() && d.component_values("nope").is_none());
        assert!(d.tree_nodes > 1 && d.max_depth >= 1 && d.simulations > 0);
        let json = serde_json::to_string(&d).unwrap();
        assert!(json.contains("\"Check(0)\""), "{json}");
    }
    // Episode returns split by component too.
    let sim = Simulator::<RockSample>::new(30, ParticleFilter::new(100, FilterMethod::Importance));
    let mut p = Pomcp::new(rs.clone(), PomcpConfig::with_simulations(300)).unwrap();
    let h = sim.run_episode(&rs, &mut p, &mut rng).unwrap();
    let sum: f64 = h.discounted_components.iter().sum();
    assert!((sum - h.discounted_return).abs() < 1e-9);
}

/// The `Observed` rollout keeps an exact per-rock belief: seeded from the root belief,
/// updated by Bayes' rule with the distance-dependent check accuracy, zeroed on sampling.
#[test]
fn observed_rollout_tracks_rock_beliefs() {
    use virtuesim::pomdp::problems::rock_sample::RockObservation;
    use virtuesim::pomdp::{RolloutPolicy, WeightedParticles};
    let rs = RockSample::rs_7_8();
    let mut ro = RockSampleRollout::new(rs.clone(), RockRolloutMode::Observed);
    // Root belief: rock 0 good in 3 of 4 particles, rock 1 never.
    let s = |good| RockState { x: 0, y: 3, good };
    ro.begin_search(&WeightedParticles::uniform(vec![
        s(0b01),
        s(0b01),
        s(0b01),
        s(0b00),
    ]));
    assert!(ro.follows_tree());
    ro.start(&s(0));
    assert!((ro.rock_beliefs()[0] - 0.75).abs() < 1e-12 && ro.rock_beliefs()[1] == 0.0);
    // Check rock 0 from (0, 3) and see Good.
    let acc = rs.check_accuracy(0, 3, 0);
    ro.observe(&RockAction::Check(0), &RockObservation::Good);
    let want = 0.75 * acc / (0.75 * acc + 0.25 * (1.0 - acc));
    assert!((ro.rock_beliefs()[0] - want).abs() < 1e-12);
    // Walk to rock 1 at (0, 1) and sample it: its belief drops to 0.
    ro.observe(&RockAction::South, &RockObservation::Nothing);
    ro.observe(&RockAction::South, &RockObservation::Nothing);
    let mut rng = SimRng::seed_from_u64(1);
    // Rock 1 is believed bad, so the policy does not sample it.
    let at_rock1 = RockState {
        x: 0,
        y: 1,
        good: 0,
    };
    assert_ne!(
        ro.rollout_action(&at_rock1, &[], &mut rng),
        RockAction::Sample
    );
    ro.observe(&RockAction::Sample, &RockObservation::Nothing);
    assert_eq!(ro.rock_beliefs()[1], 0.0);
}

/// The bench's exact-belief score: a good check of rock 1 from two squares away, two moves
/// and a sample are worth `γ³ · 10 · (2·P(good) − 1)` with `P(good)` the check's accuracy.
#[test]
fn belief_expected_return_follows_bayes_on_checks_and_samples() {
    use virtuesim::pomdp::History;
    use virtuesim::pomdp::bench::score_rock_sample;
    use virtuesim::pomdp::problems::rock_sample::RockObservation;
    let rock = RockSample::rs_7_8();
    let at = |x, y| RockState { x, y, good: 0 };
    let step = common::recorded_step;
    use RockObservation::{Good, Nothing};
    let h = History {
        steps: vec![
            step(at(0, 3), RockAction::Check(1), Good),
            step(at(0, 3), RockAction::South, Nothing),
            step(at(0, 2), RockAction::South, Nothing),
            step(at(0, 1), RockAction::Sample, Nothing),
            // Sampled once, the rock is known to be bad.
            step(at(0, 1), RockAction::Sample, Nothing),
        ],
        final_state: at(0, 1),
        terminated: false,
        discounted_return: 0.0,
        undiscounted_return: 0.0,
        discounted_components: vec![0.0, 0.0],
    };
    let p = rock.check_accuracy(0, 3, 1);
    assert!((p - 0.5 * (1.0 + 2f64.powf(-0.1))).abs() < 1e-12);
    let want = 0.95f64.powi(3) * 10.0 * (2.0 * p - 1.0) - 0.95f64.powi(4) * 10.0;
    let got = score_rock_sample(&rock, &h).belief_expected_return;
    assert!((got - want).abs() < 1e-9, "{got} vs {want}");
}
