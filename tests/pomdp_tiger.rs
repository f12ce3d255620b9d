//! Tiger: both planners must beat a fixed listen-twice-then-open policy, deterministically.

use virtuesim::pomdp::bench::ListenTwiceThenOpen;
use virtuesim::pomdp::problems::tiger::{Tiger, TigerAction, TigerRollout, TigerState};
use virtuesim::pomdp::{
    Budget, ParticleFilter, PftDpwConfig, Pftdpw, Policy, Pomcp, PomcpConfig, Simulator, WeightedParticles,
    mean_and_se,
};
use virtuesim::rng::SimRng;

const EPISODES: usize = 60;
const STEPS: usize = 30;

fn evaluate(policy: &mut dyn Policy<Tiger>, seed: u64) -> (f64, f64) {
    let sim = Simulator::<Tiger>::new(STEPS, ParticleFilter::new(300));
    let mut rng = SimRng::seed_from_u64(seed);
    let returns: Vec<f64> = (0..EPISODES)
        .map(|_| sim.run_episode(&Tiger::default(), policy, &mut rng).unwrap().discounted_return)
        .collect();
    mean_and_se(&returns)
}

#[test]
fn pomcp_beats_listen_twice_then_open() {
    let (base, base_se) = evaluate(&mut ListenTwiceThenOpen::default(), 11);
    let mut p = Pomcp::with_rollout(Tiger::default(), PomcpConfig::with_simulations(1000), TigerRollout::default()).unwrap();
    let (m, se) = evaluate(&mut p, 11);
    eprintln!("tiger pomcp {m:.2} ± {se:.2} vs baseline {base:.2} ± {base_se:.2}");
    assert!(m > base + 2.0 * (se + base_se), "pomcp {m} ± {se} vs {base} ± {base_se}");
}

#[test]
fn pft_dpw_beats_listen_twice_then_open() {
    let (base, base_se) = evaluate(&mut ListenTwiceThenOpen::default(), 12);
    let mut p = Pftdpw::with_rollout(Tiger::default(), PftDpwConfig::with_simulations(500), TigerRollout::default()).unwrap();
    let (m, se) = evaluate(&mut p, 12);
    eprintln!("tiger pft-dpw {m:.2} ± {se:.2} vs baseline {base:.2} ± {base_se:.2}");
    assert!(m > base + 2.0 * (se + base_se), "pft-dpw {m} ± {se} vs {base} ± {base_se}");
}

#[test]
fn decisions_are_sensible_at_key_beliefs() {
    let tiger = Tiger::default();
    let at = |p_left: f64| {
        let k = (p_left * 1000.0).round() as usize;
        WeightedParticles::uniform(
            (0..1000).map(|i| if i < k { TigerState::TigerLeft } else { TigerState::TigerRight }).collect(),
        )
    };
    let mut rng = SimRng::seed_from_u64(5);
    let cfg = PomcpConfig { exploration: Some(20.0), ..PomcpConfig::with_simulations(4000) };
    let mut decide = |b: &WeightedParticles<TigerState>| -> TigerAction {
        Pomcp::with_rollout(tiger.clone(), cfg.clone(), TigerRollout::default()).unwrap().plan(b, &mut rng).unwrap().action
    };
    assert_eq!(decide(&at(0.5)), TigerAction::Listen, "b0");
    assert_eq!(decide(&at(0.995)), TigerAction::OpenRight, "sure of left");
    assert_eq!(decide(&at(0.005)), TigerAction::OpenLeft, "sure of right");
    let pcfg = PftDpwConfig { exploration: Some(20.0), ..PftDpwConfig::with_simulations(1000) };
    let mut p = Pftdpw::with_rollout(tiger.clone(), pcfg, TigerRollout::default()).unwrap();
    assert_eq!(p.plan(&at(0.5), &mut rng).unwrap().action, TigerAction::Listen, "pft-dpw at b0");
}

#[test]
fn same_seed_same_history() {
    let sim = Simulator::<Tiger>::new(20, ParticleFilter::new(200));
    let run = |seed: u64, pft: bool| {
        let mut rng = SimRng::seed_from_u64(seed);
        let h = if pft {
            let mut p = Pftdpw::new(Tiger::default(), PftDpwConfig::with_simulations(200)).unwrap();
            sim.run_episode(&Tiger::default(), &mut p, &mut rng).unwrap()
        } else {
            let mut p = Pomcp::new(Tiger::default(), PomcpConfig::with_simulations(300)).unwrap();
            sim.run_episode(&Tiger::default(), &mut p, &mut rng).unwrap()
        };
        let trace: Vec<_> = h.steps.iter().map(|s| (s.state, s.action, s.observation, s.reward.total())).collect();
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
        PomcpConfig { budget: Budget::WallTime(std::time::Duration::from_millis(20)), ..PomcpConfig::default() },
    )
    .unwrap();
    let mut rng = SimRng::seed_from_u64(1);
    let b = ParticleFilter::new(100).initial_belief(&Tiger::default(), &mut rng);
    let d = p.plan(&b, &mut rng).unwrap().diagnostics.unwrap();
    assert!(d.simulations > 0);
    assert!(d.wall_time_ms >= 19.0, "{}", d.wall_time_ms);
}
