//! Interfaces: errors instead of panics, playback, belief rewards, bench smoke test.

use std::sync::Arc;
use virtuesim::pomdp::FilterMethod;
use virtuesim::pomdp::bench::{self, BenchOptions, PlannerKind};
use virtuesim::pomdp::problems::tiger::{Tiger, TigerRollout};
use virtuesim::pomdp::{
    BeliefReward, Budget, ParticleFilter, PftDpwConfig, Pftdpw, PlaybackPolicy, Pomcp, PomcpConfig,
    Pomdp, PomdpError, Reward, Simulator, Step, WeightedParticles,
};
use virtuesim::rng::SimRng;

#[test]
fn playback_replays_a_recorded_history_exactly() {
    let tiger = Tiger::default();
    let sim = Simulator::<Tiger>::new(25, ParticleFilter::new(200, FilterMethod::Importance));
    let mut p = Pomcp::with_rollout(
        tiger.clone(),
        PomcpConfig::with_simulations(300),
        TigerRollout::default(),
    )
    .unwrap();
    let h = sim
        .run_episode(&tiger, &mut p, &mut SimRng::seed_from_u64(4))
        .unwrap();
    let mut play = PlaybackPolicy::new(h.actions());
    let h2 = sim
        .run_episode(&tiger, &mut play, &mut SimRng::seed_from_u64(4))
        .unwrap();
    let t1: Vec<_> = h
        .steps
        .iter()
        .map(|s| (s.state, s.action, s.observation))
        .collect();
    let t2: Vec<_> = h2
        .steps
        .iter()
        .map(|s| (s.state, s.action, s.observation))
        .collect();
    assert_eq!(t1, t2);
    assert_eq!(h.discounted_return, h2.discounted_return);
    // Past the end of the recording: a typed error.
    let mut short = PlaybackPolicy::new(vec![]);
    let err = sim
        .run_episode(&tiger, &mut short, &mut SimRng::seed_from_u64(4))
        .unwrap_err();
    assert_eq!(err, PomdpError::PlaybackExhausted { step: 0 });
}

struct NoActions;
impl Pomdp for NoActions {
    type State = u8;
    type Action = u8;
    type Observation = u8;
    fn initial_state(&self, _r: &mut SimRng) -> u8 {
        0
    }
    fn step(&self, s: &u8, _a: &u8, _r: &mut SimRng) -> Step<u8, u8> {
        Step {
            next_state: *s,
            observation: 0,
            reward: Reward::scalar(0.0),
            terminal: false,
        }
    }
    fn legal_actions(&self, _s: &u8, _out: &mut Vec<u8>) {}
    fn discount(&self) -> f64 {
        0.9
    }
    fn reward_range(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
}

#[test]
fn bad_inputs_give_typed_errors() {
    let mut rng = SimRng::seed_from_u64(1);
    assert!(matches!(
        Pomcp::new(Tiger::default(), PomcpConfig::with_simulations(0)),
        Err(PomdpError::InvalidConfig(_))
    ));
    assert!(matches!(
        Pftdpw::new(
            Tiger::default(),
            PftDpwConfig {
                particles_per_node: 0,
                ..Default::default()
            }
        ),
        Err(PomdpError::InvalidConfig(_))
    ));
    let empty = WeightedParticles::default();
    let mut p = Pomcp::new(Tiger::default(), PomcpConfig::default()).unwrap();
    assert_eq!(
        p.plan(&empty, &mut rng).unwrap_err(),
        PomdpError::EmptyBelief
    );
    let mut q = Pftdpw::new(Tiger::default(), PftDpwConfig::default()).unwrap();
    assert_eq!(
        q.plan(&empty, &mut rng).unwrap_err(),
        PomdpError::EmptyBelief
    );
    let b = WeightedParticles::uniform(vec![0u8; 3]);
    let mut p = Pomcp::new(NoActions, PomcpConfig::default()).unwrap();
    assert_eq!(
        p.plan(&b, &mut rng).unwrap_err(),
        PomdpError::NoLegalActions
    );
    let mut q = Pftdpw::new(NoActions, PftDpwConfig::default()).unwrap();
    assert_eq!(
        q.plan(&b, &mut rng).unwrap_err(),
        PomdpError::NoLegalActions
    );
    assert!(Reward::try_from_components(&[0.0; 9]).is_err());
    assert_eq!(Reward::from_components(&[1.0, 2.0]).total(), 3.0);
}

/// A hidden bit that only `Look` (noisy, 0.8) reveals; `Wait` does nothing. No state reward:
/// the only reward is on the belief.
struct Hidden;
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum HAct {
    Look,
    Wait,
}
impl Pomdp for Hidden {
    type State = bool;
    type Action = HAct;
    type Observation = Option<bool>;
    fn initial_state(&self, r: &mut SimRng) -> bool {
        r.chance(0.5)
    }
    fn step(&self, s: &bool, a: &HAct, r: &mut SimRng) -> Step<bool, Option<bool>> {
        let o = match a {
            HAct::Look => Some(if r.chance(0.8) { *s } else { !*s }),
            HAct::Wait => None,
        };
        Step {
            next_state: *s,
            observation: o,
            reward: Reward::zero(2),
            terminal: false,
        }
    }
    fn legal_actions(&self, _s: &bool, out: &mut Vec<HAct>) {
        out.extend([HAct::Wait, HAct::Look]);
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn reward_range(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
    fn reward_component_names(&self) -> &[&'static str] {
        &["state", "certainty"]
    }
    fn observation_likelihood(
        &self,
        _s: &bool,
        a: &HAct,
        n: &bool,
        o: &Option<bool>,
    ) -> Option<f64> {
        Some(match (a, o) {
            (HAct::Look, Some(x)) => {
                if x == n {
                    0.8
                } else {
                    0.2
                }
            }
            (HAct::Wait, None) => 1.0,
            _ => 0.0,
        })
    }
}

/// `sign · (−H(b))`: reward certainty (sign 1) or confusion (sign −1), in component 1.
struct Certainty(f64);
impl BeliefReward<bool, HAct> for Certainty {
    fn belief_reward(&self, b: &WeightedParticles<bool>, _a: &HAct) -> Reward {
        let p = b.probability(|s| *s).unwrap_or(0.5).clamp(1e-9, 1.0 - 1e-9);
        let h = -(p * p.ln() + (1.0 - p) * (1.0 - p).ln());
        Reward::zero(2).with(1, -self.0 * h)
    }
    fn reward_range(&self) -> Option<(f64, f64)> {
        Some((-std::f64::consts::LN_2, 0.0))
    }
}

#[test]
fn belief_reward_makes_pft_dpw_gather_or_avoid_information() {
    let mut rng = SimRng::seed_from_u64(6);
    let b = ParticleFilter::new(200, FilterMethod::Importance).initial_belief(&Hidden, &mut rng);
    let plan = |sign: f64, rng: &mut SimRng| {
        let cfg = PftDpwConfig {
            max_depth: Some(6),
            ..PftDpwConfig::with_simulations(1500)
        };
        let mut p = Pftdpw::new(Hidden, cfg)
            .unwrap()
            .with_belief_reward(Arc::new(Certainty(sign)));
        p.plan(&b, rng).unwrap()
    };
    let seek = plan(1.0, &mut rng);
    assert_eq!(seek.action, HAct::Look, "{:?}", seek.diagnostics);
    let d = seek.diagnostics.unwrap();
    for a in &d.actions {
        assert_eq!(a.components[0], 0.0, "no state reward");
        assert!(a.components[1] < 0.0);
    }
    let avoid = plan(-1.0, &mut rng);
    assert_eq!(avoid.action, HAct::Wait, "{:?}", avoid.diagnostics);
    // POMCP accepts the same term (approximated on node particle bags) and runs.
    let mut p = Pomcp::new(
        Hidden,
        PomcpConfig {
            max_depth: Some(6),
            ..PomcpConfig::with_simulations(1500)
        },
    )
    .unwrap()
    .with_belief_reward(Arc::new(Certainty(1.0)));
    let d = p.plan(&b, &mut rng).unwrap().diagnostics.unwrap();
    assert!(d.actions.iter().all(|a| a.value.is_finite()));
    // The simulator counts the belief reward in the realised return.
    let sim = Simulator::<Hidden>::new(5, ParticleFilter::new(100, FilterMethod::Importance))
        .with_belief_reward(Arc::new(Certainty(1.0)));
    let h = sim.run_episode(&Hidden, &mut p, &mut rng).unwrap();
    assert!(h.discounted_components[1] < 0.0 && h.discounted_components[0] == 0.0);
}

#[test]
fn bench_smoke_run_prints_and_serialises() {
    let opts = BenchOptions {
        episodes_tiger: 2,
        episodes_rock: 1,
        tiger_steps: 10,
        sims: Some(50),
        filter_particles: 100,
        planners: vec![PlannerKind::Pomcp, PlannerKind::PftDpw],
        ..BenchOptions::default()
    };
    let mut lines = 0;
    let report = bench::run(&opts, |_| lines += 1).unwrap();
    assert!(lines > 0);
    // Tiger: optimal, listen-twice, 2 planners; RockSample: exit, 2 planners; then the two
    // throughput rows.
    assert_eq!(report.rows.len(), 9);
    assert!(
        report.rows[7..]
            .iter()
            .all(|r| r.simulations_per_second > 0.0 && r.budget.contains("random rollouts"))
    );
    // The optimal policy has no regret against itself; Tiger rows carry a regret.
    assert_eq!(report.rows[0].regret, Some((0.0, 0.0)));
    assert!(report.rows[1].regret.is_some_and(|(m, _)| m >= 0.0));
    assert!(report.rows[4].regret.is_none());
    // Same options, same table (episodes run in parallel on per-episode streams).
    let again = bench::run(&opts, |_| {}).unwrap();
    let returns = |r: &bench::BenchReport| -> Vec<f64> {
        r.rows.iter().map(|x| x.mean_discounted_return).collect()
    };
    assert_eq!(returns(&report), returns(&again));
    assert!(report.rows[0].paired_difference.is_none());
    assert!(report.rows[1].paired_difference.is_some());
    let table = report.to_string();
    assert!(
        table.contains("| pomcp | tiger |") && table.contains("rocksample(7,8)"),
        "{table}"
    );
    let json = serde_json::to_string(&report).unwrap();
    assert!(json.contains("simulations_per_second"));
    let _ = Budget::Simulations(1);
}

/// One step, then the end: the reward is loud noise (sd 10, drawn in the step) plus 0 for
/// `false` and 1 for `true`. Only a comparison on common random numbers can tell the arms
/// apart with a few hundred simulations.
struct NoisyArms;
impl Pomdp for NoisyArms {
    type State = u8;
    type Action = bool;
    type Observation = u8;
    fn initial_state(&self, _r: &mut SimRng) -> u8 {
        0
    }
    fn step(&self, s: &u8, a: &bool, r: &mut SimRng) -> Step<u8, u8> {
        let luck = 10.0 * r.normal();
        Step {
            next_state: *s,
            observation: 0,
            reward: Reward::scalar(luck + if *a { 1.0 } else { 0.0 }),
            terminal: true,
        }
    }
    fn legal_actions(&self, _s: &u8, out: &mut Vec<bool>) {
        out.extend([false, true]);
    }
    fn discount(&self) -> f64 {
        0.95
    }
    fn reward_range(&self) -> (f64, f64) {
        (-30.0, 31.0)
    }
}

#[test]
fn root_arms_are_compared_on_common_random_numbers_so_a_small_edge_beats_loud_noise() {
    let cfg = PftDpwConfig {
        independent_trees: 4,
        root_allocation: virtuesim::pomdp::RootAllocation::SequentialHalving,
        ..PftDpwConfig::with_simulations(400)
    };
    let mut p = Pftdpw::new(NoisyArms, cfg).unwrap();
    let b = WeightedParticles::new(vec![0u8], vec![1.0]).unwrap();
    let d = p
        .plan(&b, &mut SimRng::seed_from_u64(3))
        .unwrap()
        .diagnostics
        .unwrap();
    let (no, yes) = (&d.actions[0], &d.actions[1]);
    assert_eq!(d.chosen, 1, "{d:?}");
    // Each tree saw the same luck on both arms: the difference is the edge alone, and its
    // paired error is nil, although each arm's own error is large.
    assert!((yes.value - no.value - 1.0).abs() < 1e-9, "{d:?}");
    let paired = yes.difference_std_error(no).unwrap();
    assert!(paired < 1e-9, "paired error {paired}");
    let each = yes.std_error.unwrap().hypot(no.std_error.unwrap());
    assert!(each > 0.2, "unpaired error {each}: the noise is loud");
}

/// A clock that never stops: every step costs 1 in the state reward (component 0), and the
/// belief reward ([`Toll`]) costs 1 too (component 1). Both terms cover the same horizon
/// exactly when the planner counts the belief reward wherever it counts the state reward.
struct Clock;
impl Pomdp for Clock {
    type State = u8;
    type Action = bool;
    type Observation = u8;
    fn initial_state(&self, _r: &mut SimRng) -> u8 {
        0
    }
    fn step(&self, s: &u8, _a: &bool, r: &mut SimRng) -> Step<u8, u8> {
        Step {
            next_state: *s,
            observation: r.below(3) as u8,
            reward: Reward::zero(2).with(0, -1.0),
            terminal: false,
        }
    }
    fn legal_actions(&self, _s: &u8, out: &mut Vec<bool>) {
        out.extend([false, true]);
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn reward_range(&self) -> (f64, f64) {
        (-2.0, 0.0)
    }
    fn reward_component_names(&self) -> &[&'static str] {
        &["state", "belief"]
    }
}

struct Toll;
impl BeliefReward<u8, bool> for Toll {
    fn belief_reward(&self, _b: &WeightedParticles<u8>, _a: &bool) -> Reward {
        Reward::zero(2).with(1, -1.0)
    }
    fn reward_range(&self) -> Option<(f64, f64)> {
        Some((-1.0, 0.0))
    }
}

/// Finding 3 of issue 12: a belief reward counted only inside the tree covered a horizon that
/// depended on the tree's depth (so on the search budget), while the state reward reached the
/// whole horizon through rollouts; a virtue weight then meant less with a smaller budget.
/// Counted in rollouts too, the two equal terms stay equal at any budget. (With
/// `belief_reward_in_rollouts: false` this test fails: the belief term is a fraction of the
/// state term that grows with the budget.)
#[test]
fn a_belief_reward_covers_the_same_horizon_as_the_state_reward_at_any_budget() {
    let b = WeightedParticles::new(vec![0u8], vec![1.0]).unwrap();
    for sims in [200u64, 400, 3200] {
        let cfg = PftDpwConfig {
            belief_reward_in_rollouts: true,
            ..PftDpwConfig::with_simulations(sims)
        };
        let mut p = Pftdpw::new(Clock, cfg)
            .unwrap()
            .with_belief_reward(Arc::new(Toll));
        let d = p
            .plan(&b, &mut SimRng::seed_from_u64(sims))
            .unwrap()
            .diagnostics
            .unwrap();
        for a in &d.actions {
            let (state, belief) = (a.components[0], a.components[1]);
            assert!(state < -5.0, "{sims} simulations: a long horizon ({a:?})");
            assert!(
                (belief - state).abs() < 1e-6 * state.abs(),
                "{sims} simulations: the belief term {belief} covers the horizon of the state term {state}"
            );
        }
    }
}
