//! Tiger: both planners must beat a fixed listen-twice-then-open policy, deterministically.

mod common;

use virtuesim::pomdp::FilterMethod;
use virtuesim::pomdp::bench::ListenTwiceThenOpen;
use virtuesim::pomdp::problems::tiger::{Tiger, TigerAction, TigerRollout, TigerState};
use virtuesim::pomdp::{
    Budget, ParticleFilter, PftDpwConfig, Pftdpw, Policy, Pomcp, PomcpConfig, Simulator,
    WeightedParticles, mean_and_se,
};
use virtuesim::rng::SimRng;

const EPISODES: usize = 60;
const STEPS: usize = 30;

fn evaluate(policy: &mut dyn Policy<Tiger>, seed: u64) -> (f64, f64) {
    let sim = Simulator::<Tiger>::new(STEPS, ParticleFilter::new(300, FilterMethod::Importance));
    let mut rng = SimRng::seed_from_u64(seed);
    let returns: Vec<f64> = (0..EPISODES)
        .map(|_| {
            sim.run_episode(&Tiger::default(), policy, &mut rng)
                .unwrap()
                .discounted_return
        })
        .collect();
    mean_and_se(&returns)
}

#[test]
fn pomcp_beats_listen_twice_then_open() {
    let (base, base_se) = evaluate(&mut ListenTwiceThenOpen::default(), 11);
    let mut p = Pomcp::with_rollout(
        Tiger::default(),
        PomcpConfig::with_simulations(1000),
        TigerRollout::default(),
    )
    .unwrap();
    let (m, se) = evaluate(&mut p, 11);
    eprintln!("tiger pomcp {m:.2} ± {se:.2} vs baseline {base:.2} ± {base_se:.2}");
    assert!(
        m > base + 2.0 * (se + base_se),
        "pomcp {m} ± {se} vs {base} ± {base_se}"
    );
}

#[test]
fn pft_dpw_beats_listen_twice_then_open() {
    let (base, base_se) = evaluate(&mut ListenTwiceThenOpen::default(), 12);
    let mut p = Pftdpw::with_rollout(
        Tiger::default(),
        PftDpwConfig::with_simulations(500),
        TigerRollout::default(),
    )
    .unwrap();
    let (m, se) = evaluate(&mut p, 12);
    eprintln!("tiger pft-dpw {m:.2} ± {se:.2} vs baseline {base:.2} ± {base_se:.2}");
    assert!(
        m > base + 2.0 * (se + base_se),
        "pft-dpw {m} ± {se} vs {base} ± {base_se}"
    );
}

#[test]
fn decisions_are_sensible_at_key_beliefs() {
    let tiger = Tiger::default();
    let mut rng = SimRng::seed_from_u64(5);
    let cfg = PomcpConfig {
        exploration: Some(virtuesim::pomdp::bench::TIGER_EXPLORATION),
        ..PomcpConfig::with_simulations(4000)
    };
    let mut decide = |b: &WeightedParticles<TigerState>| -> TigerAction {
        Pomcp::with_rollout(tiger.clone(), cfg.clone(), TigerRollout::default())
            .unwrap()
            .plan(b, &mut rng)
            .unwrap()
            .action
    };
    assert_eq!(decide(&belief_left(0.5)), TigerAction::Listen, "b0");
    assert_eq!(
        decide(&belief_left(0.995)),
        TigerAction::OpenRight,
        "sure of left"
    );
    assert_eq!(
        decide(&belief_left(0.005)),
        TigerAction::OpenLeft,
        "sure of right"
    );
    let pcfg = PftDpwConfig {
        exploration: Some(20.0),
        ..PftDpwConfig::with_simulations(1000)
    };
    let mut p = Pftdpw::with_rollout(tiger.clone(), pcfg, TigerRollout::default()).unwrap();
    assert_eq!(
        p.plan(&belief_left(0.5), &mut rng).unwrap().action,
        TigerAction::Listen,
        "pft-dpw at b0"
    );
}

#[test]
fn same_seed_same_history() {
    let sim = Simulator::<Tiger>::new(20, ParticleFilter::new(200, FilterMethod::Importance));
    let run = |seed: u64, pft: bool| {
        let mut rng = SimRng::seed_from_u64(seed);
        let h = if pft {
            let mut p = Pftdpw::new(Tiger::default(), PftDpwConfig::with_simulations(200)).unwrap();
            sim.run_episode(&Tiger::default(), &mut p, &mut rng)
                .unwrap()
        } else {
            let mut p = Pomcp::new(Tiger::default(), PomcpConfig::with_simulations(300)).unwrap();
            sim.run_episode(&Tiger::default(), &mut p, &mut rng)
                .unwrap()
        };
        let trace: Vec<_> = h
            .steps
            .iter()
            .map(|s| (s.state, s.action, s.observation, s.reward.total()))
            .collect();
        (trace, h.discounted_return)
    };
    for pft in [false, true] {
        let a = run(99, pft);
        let b = run(99, pft);
        assert_eq!(a, b, "pft={pft}");
        let c = run(100, pft);
        assert_ne!(a.0, c.0, "different seeds should differ (pft={pft})");
    }
}

#[test]
fn wall_time_budget_runs_and_reports() {
    let mut p = Pomcp::new(
        Tiger::default(),
        PomcpConfig {
            budget: Budget::WallTime(std::time::Duration::from_millis(20)),
            ..PomcpConfig::default()
        },
    )
    .unwrap();
    let mut rng = SimRng::seed_from_u64(1);
    let b = ParticleFilter::new(100, FilterMethod::Importance)
        .initial_belief(&Tiger::default(), &mut rng);
    let d = p.plan(&b, &mut rng).unwrap().diagnostics.unwrap();
    assert!(d.simulations > 0);
    assert!(d.wall_time_ms >= 19.0, "{}", d.wall_time_ms);
}

/// Exact check of the model: value iteration over net listen counts (a sufficient statistic
/// of the belief) gives V*(b0) ≈ 19.37 and the optimal rule "open once one side leads by 2";
/// the rollout policy is that rule, and its exact value (used for the tree priors) matches.
#[test]
fn tiger_model_matches_exact_values() {
    let t = Tiger::default();
    let (a, g) = (t.listen_accuracy, t.discount);
    let p = |n: i32| a.powi(n) / (a.powi(n) + (1.0 - a).powi(n));
    const N: i32 = 30;
    let idx = |n: i32| (n.clamp(-N, N) + N) as usize;
    let mut v = vec![0.0f64; (2 * N + 1) as usize];
    let q = |v: &[f64], n: i32| {
        let pl = p(n);
        let open_r = pl * t.escape_reward + (1.0 - pl) * t.tiger_reward + g * v[idx(0)];
        let open_l = (1.0 - pl) * t.escape_reward + pl * t.tiger_reward + g * v[idx(0)];
        let ph = pl * a + (1.0 - pl) * (1.0 - a);
        let listen = t.listen_reward + g * (ph * v[idx(n + 1)] + (1.0 - ph) * v[idx(n - 1)]);
        (listen, open_l, open_r)
    };
    for _ in 0..3000 {
        v = (-N..=N)
            .map(|n| {
                let (l, ol, or) = q(&v, n);
                l.max(ol).max(or)
            })
            .collect();
    }
    assert!((v[idx(0)] - 19.37).abs() < 0.01, "V*(b0) = {}", v[idx(0)]);
    // Optimal: listen at net 0 and ±1, open at ±2 and beyond.
    for n in 0..=4 {
        let (l, ol, or) = q(&v, n);
        if n < 2 {
            assert!(l > or && l > ol, "net {n}")
        } else {
            assert!(or > l && or > ol, "net {n}")
        }
    }
    let mut ro = TigerRollout::default();
    for n in -4..=4 {
        assert!(
            (ro.policy_value(n) - v[idx(n)]).abs() < 0.01,
            "net {n}: {} vs {}",
            ro.policy_value(n),
            v[idx(n)]
        );
    }
    assert_eq!(ro.net_count(0.5), 0);
    assert_eq!(ro.net_count(0.85), 1);
    assert_eq!(ro.net_count(0.15), -1);
    assert_eq!(ro.net_count(0.9698), 2);
}

/// With the belief-aware rollout and its tree priors POMCP is close to optimal: over 100-step
/// episodes its mean is far above the old ≈11 and near V* ≈ 19.3.
#[test]
fn pomcp_is_near_optimal_on_tiger() {
    let sim = Simulator::<Tiger>::new(100, ParticleFilter::new(500, FilterMethod::Importance));
    let cfg = PomcpConfig {
        exploration: Some(virtuesim::pomdp::bench::TIGER_EXPLORATION),
        ..PomcpConfig::with_simulations(300)
    };
    let mut p = Pomcp::with_rollout(Tiger::default(), cfg, TigerRollout::default()).unwrap();
    let mut rng = SimRng::seed_from_u64(21);
    let returns: Vec<f64> = (0..150)
        .map(|_| {
            sim.run_episode(&Tiger::default(), &mut p, &mut rng)
                .unwrap()
                .discounted_return
        })
        .collect();
    let (m, se) = mean_and_se(&returns);
    eprintln!("tiger pomcp 100-step {m:.2} ± {se:.2}");
    assert!(m > 15.0, "pomcp {m} ± {se}");
}

/// At net count +2 opening the right door is worth 0.70 more than listening (see
/// `tiger_model_matches_exact_values`), against simulation returns with a standard deviation
/// near 25. With the bench's root exploration constant the root spreads its simulations and
/// opens most of the time; a planner that starves one root action flips a coin (≈ 50%).
#[test]
fn root_exploration_resolves_the_close_call_at_net_two() {
    use virtuesim::pomdp::bench::{TIGER_EXPLORATION, TIGER_PRIOR_VISITS, TIGER_ROOT_EXPLORATION};
    let b = net_two_belief();
    let cfg = PomcpConfig {
        exploration: Some(TIGER_EXPLORATION),
        root_exploration: Some(TIGER_ROOT_EXPLORATION),
        ..PomcpConfig::with_simulations(2000)
    };
    let mut rng = SimRng::seed_from_u64(8);
    let opens = (0..40)
        .filter(|_| {
            let mut ro = TigerRollout::default();
            ro.prior_visits = TIGER_PRIOR_VISITS;
            let a = Pomcp::with_rollout(Tiger::default(), cfg.clone(), ro)
                .unwrap()
                .plan(&b, &mut rng)
                .unwrap()
                .action;
            assert_ne!(a, TigerAction::OpenLeft);
            a == TigerAction::OpenRight
        })
        .count();
    eprintln!("opened right in {opens}/40");
    assert!(opens >= 27, "opened right in {opens}/40");
}

/// 1000 particles, the tiger on the left in a fraction `p_left` of them.
fn belief_left(p_left: f64) -> WeightedParticles<TigerState> {
    let k = (p_left * 1000.0).round() as usize;
    WeightedParticles::uniform(
        (0..1000)
            .map(|i| {
                if i < k {
                    TigerState::TigerLeft
                } else {
                    TigerState::TigerRight
                }
            })
            .collect(),
    )
}

/// P(left) = 0.97: a net count of +2 agreeing listens.
fn net_two_belief() -> WeightedParticles<TigerState> {
    belief_left(0.97)
}

/// The bench's Tiger rollout: tree priors and exact leaf values.
fn bench_rollout() -> TigerRollout {
    let mut ro = TigerRollout::default();
    ro.prior_visits = virtuesim::pomdp::bench::TIGER_PRIOR_VISITS;
    ro.leaf_values = virtuesim::pomdp::bench::TIGER_LEAF_VALUES;
    ro
}

/// Exact leaf values remove the rollouts' noise: with them POMCP at the bench's settings
/// takes the better action at the close call of net +2 nearly always (about 80% without).
#[test]
fn exact_leaf_values_settle_the_close_call_at_net_two() {
    use virtuesim::pomdp::bench::{TIGER_EXPLORATION, TIGER_ROOT_EXPLORATION};
    assert!(!TigerRollout::default().leaf_values, "off by default");
    let b = net_two_belief();
    let cfg = PomcpConfig {
        exploration: Some(TIGER_EXPLORATION),
        root_exploration: Some(TIGER_ROOT_EXPLORATION),
        ..PomcpConfig::with_simulations(2000)
    };
    let mut rng = SimRng::seed_from_u64(8);
    let opens = (0..40)
        .filter(|_| {
            Pomcp::with_rollout(Tiger::default(), cfg.clone(), bench_rollout())
                .unwrap()
                .plan(&b, &mut rng)
                .unwrap()
                .action
                == TigerAction::OpenRight
        })
        .count();
    eprintln!("pomcp, exact leaves: opened right in {opens}/40");
    assert!(opens >= 35, "opened right in {opens}/40");
}

/// PFT-DPW's opt-in settings (off by default): root children from the whole belief, tree
/// priors, a root constant; with the bench's Tiger settings it also opens at net +2 nearly
/// always and listens at net 0.
#[test]
fn pft_dpw_opt_ins_settle_the_close_call_at_net_two() {
    use virtuesim::pomdp::bench::{
        TIGER_PFT_EXPLORATION, TIGER_PFT_PARTICLES, TIGER_ROOT_EXPLORATION,
    };
    let d = PftDpwConfig::with_simulations(10);
    assert!(!d.full_root_children && !d.tree_priors && d.root_exploration.is_none());
    let bad = PftDpwConfig {
        root_exploration: Some(f64::NAN),
        ..PftDpwConfig::default()
    };
    assert!(Pftdpw::new(Tiger::default(), bad).is_err());
    let cfg = PftDpwConfig {
        exploration: Some(TIGER_PFT_EXPLORATION),
        root_exploration: Some(TIGER_ROOT_EXPLORATION),
        particles_per_node: TIGER_PFT_PARTICLES,
        full_root_children: true,
        tree_priors: true,
        ..PftDpwConfig::with_simulations(300)
    };
    let b = net_two_belief();
    let mut rng = SimRng::seed_from_u64(9);
    let mut plan = |b: &WeightedParticles<TigerState>| {
        Pftdpw::with_rollout(Tiger::default(), cfg.clone(), bench_rollout())
            .unwrap()
            .plan(b, &mut rng)
            .unwrap()
            .action
    };
    let opens = (0..40)
        .filter(|_| plan(&b) == TigerAction::OpenRight)
        .count();
    eprintln!("pft-dpw, opt-ins: opened right in {opens}/40");
    assert!(opens >= 35, "opened right in {opens}/40");
    let b0 = WeightedParticles::uniform(
        (0..1000)
            .map(|i| {
                if i % 2 == 0 {
                    TigerState::TigerLeft
                } else {
                    TigerState::TigerRight
                }
            })
            .collect(),
    );
    for _ in 0..10 {
        assert_eq!(plan(&b0), TigerAction::Listen, "b0");
    }
}

/// The bench's exact-belief scores: the belief-expected return estimates the same mean as
/// the realised return with far less noise, and the optimal policy has (almost) no regret:
/// it acts on a 200-particle filter, whose count is now and then one listen off.
#[test]
fn belief_expected_return_has_the_realised_mean_with_less_noise() {
    use virtuesim::pomdp::bench::{ThresholdTiger, score_tiger};
    let tiger = Tiger::default();
    let sim = Simulator::<Tiger>::new(100, ParticleFilter::new(200, FilterMethod::Importance));
    let root = SimRng::seed_from_u64(5);
    let (mut realised, mut expected, mut regret) = (Vec::new(), Vec::new(), 0.0);
    for e in 0..600 {
        let h = sim
            .run_episode(&tiger, &mut ThresholdTiger::default(), &mut root.fork(e))
            .unwrap();
        let score = score_tiger(&tiger, &h);
        regret += score.regret.unwrap_or(f64::NAN);
        realised.push(h.discounted_return);
        expected.push(score.belief_expected_return);
    }
    let (rm, rse) = mean_and_se(&realised);
    let (em, ese) = mean_and_se(&expected);
    let diff: Vec<f64> = realised.iter().zip(&expected).map(|(r, e)| r - e).collect();
    let (dm, dse) = mean_and_se(&diff);
    assert!(
        dm.abs() < 3.0 * dse,
        "realised {rm} vs expected {em}: {dm} ± {dse}"
    );
    assert!(ese < rse / 4.0, "s.e. expected {ese} vs realised {rse}");
    assert!(regret / 600.0 < 0.01, "mean regret {}", regret / 600.0);
    // V*(b0) over 100 steps is 19.26 (../shared/PLATFORM.md).
    assert!((em - 19.26).abs() < 3.0 * ese, "{em} ± {ese}");
}

/// One listen at net +2, where opening the right door is optimal, costs exactly
/// `Q*(open right) − Q*(listen)` of regret.
#[test]
fn regret_of_listening_at_net_two_is_the_q_gap() {
    use virtuesim::pomdp::History;
    use virtuesim::pomdp::bench::score_tiger;
    use virtuesim::pomdp::problems::tiger::TigerObservation::HearLeft;
    let tiger = Tiger::default();
    let step = |action| common::recorded_step(TigerState::TigerRight, action, HearLeft);
    let h = History {
        steps: vec![step(TigerAction::Listen); 3],
        final_state: TigerState::TigerRight,
        terminated: false,
        discounted_return: 0.0,
        undiscounted_return: 0.0,
        discounted_components: vec![0.0, 0.0],
    };
    let score = score_tiger(&tiger, &h);
    let mut q = TigerRollout::default();
    let gap = q.action_value(2, TigerAction::OpenRight) - q.action_value(2, TigerAction::Listen);
    assert!((gap - 0.703).abs() < 0.01, "{gap}");
    // Listens at net 0 and +1 are optimal; the third, at +2, is not (discounted by γ²).
    assert_eq!(score.suboptimal_decisions, 1);
    let regret = score.regret.unwrap();
    assert!((regret - 0.95f64.powi(2) * gap).abs() < 1e-9, "{regret}");
    assert!((score.belief_expected_return - (-1.0 - 0.95 - 0.9025)).abs() < 1e-9);
}
