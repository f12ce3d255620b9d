//! Particle beliefs and the particle filter.

use std::sync::Arc;
use virtuesim::pomdp::problems::tiger::{
    Tiger, TigerAction, TigerObservation, TigerState, prob_tiger_left,
};
use virtuesim::pomdp::{
    FilterMethod, ParticleFilter, Pomdp, PomdpError, RandomPolicy, Reinvigoration, Reward,
    Simulator, Step, UpdateMethod, WeightedParticles,
};
use virtuesim::rng::SimRng;

fn b0(n: usize, rng: &mut SimRng) -> WeightedParticles<TigerState> {
    ParticleFilter::new(n, FilterMethod::Importance).initial_belief(&Tiger::default(), rng)
}

#[test]
fn importance_weighting_moves_mass_towards_the_heard_side() {
    let mut rng = SimRng::seed_from_u64(1);
    let tiger = Tiger::default();
    let pf = ParticleFilter {
        resample_below_ess_fraction: 0.0,
        ..ParticleFilter::new(4000, FilterMethod::Importance)
    };
    let b = b0(4000, &mut rng);
    let (b1, rep) = pf
        .update(
            &tiger,
            &b,
            &TigerAction::Listen,
            &TigerObservation::HearLeft,
            &mut rng,
        )
        .unwrap();
    assert_eq!(rep.method, UpdateMethod::Importance);
    assert!(!rep.reinvigorated && !rep.resampled);
    let p = prob_tiger_left(&b1);
    assert!((p - 0.85).abs() < 0.03, "P(left | hear left) = {p}");
    // Weighting, not resampling: ESS drops below the particle count.
    assert!(
        rep.ess < 4000.0 * 0.99 && rep.ess > 2000.0,
        "ess {}",
        rep.ess
    );
    let (b2, _) = pf
        .update(
            &tiger,
            &b1,
            &TigerAction::Listen,
            &TigerObservation::HearLeft,
            &mut rng,
        )
        .unwrap();
    let p2 = prob_tiger_left(&b2);
    let exact = 0.85f64.powi(2) / (0.85f64.powi(2) + 0.15f64.powi(2));
    assert!((p2 - exact).abs() < 0.03, "two listens: {p2} vs {exact}");
    // Opening resets the tiger uniformly.
    let (b3, _) = pf
        .update(
            &tiger,
            &b2,
            &TigerAction::OpenRight,
            &TigerObservation::HearLeft,
            &mut rng,
        )
        .unwrap();
    assert!((prob_tiger_left(&b3) - 0.5).abs() < 0.05);
}

/// Tiger without an observation likelihood: the filter must fall back to rejection.
struct NoLikelihoodTiger(Tiger);

impl Pomdp for NoLikelihoodTiger {
    type State = TigerState;
    type Action = TigerAction;
    type Observation = TigerObservation;
    fn initial_state(&self, rng: &mut SimRng) -> TigerState {
        self.0.initial_state(rng)
    }
    fn step(
        &self,
        s: &TigerState,
        a: &TigerAction,
        rng: &mut SimRng,
    ) -> Step<TigerState, TigerObservation> {
        self.0.step(s, a, rng)
    }
    fn legal_actions(&self, s: &TigerState, out: &mut Vec<TigerAction>) {
        self.0.legal_actions(s, out)
    }
    fn discount(&self) -> f64 {
        0.95
    }
    fn reward_range(&self) -> (f64, f64) {
        self.0.reward_range()
    }
}

#[test]
fn rejection_filter_matches_bayes() {
    let mut rng = SimRng::seed_from_u64(2);
    let p = NoLikelihoodTiger(Tiger::default());
    let pf = ParticleFilter::new(4000, FilterMethod::Rejection);
    let b = pf.initial_belief(&p, &mut rng);
    let (b1, rep) = pf
        .update(
            &p,
            &b,
            &TigerAction::Listen,
            &TigerObservation::HearRight,
            &mut rng,
        )
        .unwrap();
    assert_eq!(rep.method, UpdateMethod::Rejection);
    assert_eq!(b1.len(), 4000);
    assert!(rep.accepted > 0 && rep.proposals >= rep.accepted);
    let pl = prob_tiger_left(&b1);
    assert!((pl - 0.15).abs() < 0.03, "P(left | hear right) = {pl}");
}

/// The method is the user's choice: `Importance` on a problem without likelihoods is an
/// error that says what to do, not a silent switch to rejection; `Detect` still switches.
#[test]
fn importance_without_likelihoods_is_an_error_and_detect_falls_back_to_rejection() {
    let mut rng = SimRng::seed_from_u64(2);
    let p = NoLikelihoodTiger(Tiger::default());
    let listen = (TigerAction::Listen, TigerObservation::HearRight);
    let pf = ParticleFilter::new(500, FilterMethod::Importance);
    let b = pf.initial_belief(&p, &mut rng);
    match pf.update(&p, &b, &listen.0, &listen.1, &mut rng) {
        Err(PomdpError::InvalidConfig(m)) => assert!(m.contains("Rejection"), "{m}"),
        other => panic!("expected an InvalidConfig error, got {other:?}"),
    }
    let detect = ParticleFilter::new(500, FilterMethod::Detect);
    let (_, rep) = detect
        .update(&p, &b, &listen.0, &listen.1, &mut rng)
        .unwrap();
    assert_eq!(rep.method, UpdateMethod::Rejection);
    // Rejection chosen on a problem that has likelihoods is honoured too.
    let tiger = Tiger::default();
    let rej = ParticleFilter::new(500, FilterMethod::Rejection);
    let bt = rej.initial_belief(&tiger, &mut rng);
    let (_, rep) = rej
        .update(&tiger, &bt, &listen.0, &listen.1, &mut rng)
        .unwrap();
    assert_eq!(rep.method, UpdateMethod::Rejection);
    let (_, rep) = detect
        .update(&tiger, &bt, &listen.0, &listen.1, &mut rng)
        .unwrap();
    assert_eq!(rep.method, UpdateMethod::Importance);
}

/// A hidden coin whose observation reveals it exactly; the "flip" action is a no-op for the
/// real world but the model claims it flips, so the belief gets depleted.
struct Revealing;

impl Pomdp for Revealing {
    type State = bool;
    type Action = u8;
    type Observation = bool;
    fn initial_state(&self, rng: &mut SimRng) -> bool {
        rng.chance(0.5)
    }
    fn step(&self, s: &bool, _a: &u8, _rng: &mut SimRng) -> Step<bool, bool> {
        Step {
            next_state: *s,
            observation: *s,
            reward: Reward::scalar(0.0),
            terminal: false,
        }
    }
    fn legal_actions(&self, _s: &bool, out: &mut Vec<u8>) {
        out.push(0);
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn reward_range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn observation_likelihood(&self, _s: &bool, _a: &u8, n: &bool, o: &bool) -> Option<f64> {
        Some(if n == o { 1.0 } else { 0.0 })
    }
}

#[test]
fn depletion_reinvigorates_from_the_prior_and_reports_it() {
    let mut rng = SimRng::seed_from_u64(3);
    let pf = ParticleFilter::new(200, FilterMethod::Importance);
    // A belief certain the coin is `true`, then the observation says `false`.
    let b = WeightedParticles::uniform(vec![true; 200]);
    let (b1, rep) = pf.update(&Revealing, &b, &0, &false, &mut rng).unwrap();
    assert!(rep.reinvigorated, "{rep:?}");
    assert!(!rep.observation_ignored);
    assert_eq!(b1.len(), 200);
    assert_eq!(b1.probability(|s| !*s), Some(1.0));
    // A perturbation model is tried before the prior.
    let flip = |s: &bool, _r: &mut SimRng| !*s;
    let (b2, rep2) = pf
        .update_with(
            &Revealing,
            &b,
            &0,
            &false,
            &Reinvigoration::Perturb(Arc::new(flip)),
            &mut rng,
        )
        .unwrap();
    assert!(rep2.reinvigorated);
    assert_eq!(b2.probability(|s| !*s), Some(1.0));
    // An ordinary update is not reported as reinvigorated.
    let (_, rep3) = pf.update(&Revealing, &b, &0, &true, &mut rng).unwrap();
    assert!(!rep3.reinvigorated);
}

#[test]
fn empty_and_zero_weight_beliefs_are_errors_not_panics() {
    let mut rng = SimRng::seed_from_u64(4);
    let pf = ParticleFilter::new(10, FilterMethod::Importance);
    let empty: WeightedParticles<bool> = WeightedParticles::default();
    assert_eq!(
        pf.update(&Revealing, &empty, &0, &true, &mut rng)
            .unwrap_err(),
        PomdpError::EmptyBelief
    );
    let zero = WeightedParticles::new(vec![true, false], vec![0.0, f64::NAN]).unwrap();
    assert_eq!(
        pf.update(&Revealing, &zero, &0, &true, &mut rng)
            .unwrap_err(),
        PomdpError::EmptyBelief
    );
    assert!(zero.resample(5, &mut rng).is_err());
    assert_eq!(zero.expectation(|_| 1.0), None);
    assert_eq!(zero.ess(), 0.0);
    assert!(zero.sample(&mut rng).is_none());
    assert!(WeightedParticles::new(vec![true], vec![]).is_err());
    let pf0 = ParticleFilter::new(0, FilterMethod::Importance);
    let one = WeightedParticles::uniform(vec![true]);
    assert!(matches!(
        pf0.update(&Revealing, &one, &0, &true, &mut rng),
        Err(PomdpError::InvalidConfig(_))
    ));
}

#[test]
fn systematic_resampling_keeps_proportions_and_ess_is_right() {
    let mut rng = SimRng::seed_from_u64(5);
    let b = WeightedParticles::new(vec![0u8, 1, 2], vec![1.0, 0.0, 3.0]).unwrap();
    let r = b.resample(1000, &mut rng).unwrap();
    let twos = r.particles().iter().filter(|s| **s == 2).count();
    assert!((740..=760).contains(&twos), "{twos}");
    assert!(r.particles().iter().all(|s| *s != 1));
    assert!((r.ess() - 1000.0).abs() < 1e-6);
    assert!((b.ess() - 16.0 / 10.0).abs() < 1e-12);
    assert!((b.expectation(|s| *s as f64).unwrap() - 1.5).abs() < 1e-12);
    let mut n = b.clone();
    assert!(n.normalise());
    assert!((n.total_weight() - 1.0).abs() < 1e-12);
}

/// `index_at` maps evenly spread points to indices in proportion to weight (what POMCP's
/// stratified root draws rely on), and clamps points outside `[0, 1)`.
#[test]
fn cumulative_sampler_index_at_is_a_stratified_inverse_cdf() {
    let s = virtuesim::pomdp::CumulativeSampler::new(&[1.0, 0.0, 3.0]).unwrap();
    let mut counts = [0usize; 3];
    for k in 0..400 {
        counts[s.index_at((k as f64 + 0.5) / 400.0)] += 1;
    }
    assert_eq!(counts, [100, 0, 300]);
    assert_eq!(s.index_at(-1.0), 0);
    assert_eq!(s.index_at(2.0), 2);
}

/// A coin that never changes and is seen exactly; the start is always `false`. The second
/// field marks where a particle came from (0: the prior; a perturbation sets 7).
struct MarkedCoin;

impl Pomdp for MarkedCoin {
    type State = (bool, u8);
    type Action = u8;
    type Observation = bool;
    fn initial_state(&self, _rng: &mut SimRng) -> (bool, u8) {
        (false, 0)
    }
    fn step(&self, s: &(bool, u8), _a: &u8, _rng: &mut SimRng) -> Step<(bool, u8), bool> {
        Step {
            next_state: *s,
            observation: s.0,
            reward: Reward::scalar(0.0),
            terminal: false,
        }
    }
    fn legal_actions(&self, _s: &(bool, u8), out: &mut Vec<u8>) {
        out.push(0);
    }
    fn discount(&self) -> f64 {
        0.9
    }
    fn reward_range(&self) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn observation_likelihood(
        &self,
        _: &(bool, u8),
        _: &u8,
        n: &(bool, u8),
        o: &bool,
    ) -> Option<f64> {
        Some(if n.0 == *o { 1.0 } else { 0.0 })
    }
}

/// The Simulator passes its recovery strategy to the filter (it used to hard-code the prior):
/// an agent that starts certain of the wrong side is depleted by the first observation and
/// recovers through the perturbation when one is given, through the prior otherwise.
#[test]
fn simulator_recovers_from_depletion_with_the_strategy_it_is_given() {
    let wrong_start: virtuesim::pomdp::simulate::InitialBelief<(bool, u8)> =
        Arc::new(|s, n, _| WeightedParticles::uniform(vec![(!s.0, 1); n]));
    let marker: virtuesim::pomdp::simulate::BeliefFeatures<(bool, u8)> =
        Arc::new(|b| vec![b.expectation(|s| s.1 as f64).unwrap_or(-1.0)]);
    let run = |sim: Simulator<MarkedCoin>| {
        let mut policy = RandomPolicy::new(MarkedCoin);
        let mut sim = sim.with_initial_belief(wrong_start.clone());
        sim.belief_features = Some(marker.clone());
        sim.run_episode(&MarkedCoin, &mut policy, &mut SimRng::seed_from_u64(9))
            .unwrap()
    };
    let filter = ParticleFilter::new(50, FilterMethod::Importance);
    let prior = run(Simulator::new(3, filter.clone()));
    let flip: virtuesim::pomdp::Perturbation<(bool, u8)> = Arc::new(|s, _| (!s.0, 7));
    let perturbed =
        run(Simulator::new(3, filter).with_reinvigoration(Reinvigoration::Perturb(flip)));
    for (h, marked) in [(&prior, 0.0), (&perturbed, 7.0)] {
        assert_eq!(h.steps[0].belief.features, vec![1.0], "the wrong start");
        assert!(h.steps[1].belief.reinvigorated, "the first update depletes");
        let got = h.steps[1].belief.features[0];
        assert!(
            (got - marked).abs() < 1e-9,
            "marker {got}, expected {marked}"
        );
        assert!(!h.steps[2].belief.reinvigorated);
    }
}
