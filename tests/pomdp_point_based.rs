//! The point-based lower bound (Perseus α-vectors): each vector is the value of a plan that
//! runs on the problem itself, near the optimum on the 3-door Tiger, far above the blind
//! bound on Tag, and what lets DESPOT play well with almost no search.

use virtuesim::pomdp::bench::PlannerKind;
use virtuesim::pomdp::bench::single::{LeafKind, ProblemKind, SingleOptions, run_single};
use virtuesim::pomdp::problems::rock_sample::{RockSample, RockState};
use virtuesim::pomdp::problems::tag::Tag;
use virtuesim::pomdp::problems::tiger_n::{DoorAction, TigerDoors};
use virtuesim::pomdp::{
    AlphaVectors, EnumerableObservations, EnumerableStates, MdpValue, PerseusConfig, Pomdp,
    PomdpError, Step, Transition, WeightedParticles, mean_and_se,
};
use virtuesim::rng::SimRng;

fn solve<P: EnumerableObservations>(
    problem: &P,
    start: &WeightedParticles<P::State>,
    beliefs: usize,
    seed: u64,
) -> Result<AlphaVectors<P::Action>, PomdpError> {
    let config = PerseusConfig {
        beliefs,
        ..PerseusConfig::default()
    };
    solve_with(problem, start, &config, seed)
}

fn solve_with<P: EnumerableObservations>(
    problem: &P,
    start: &WeightedParticles<P::State>,
    config: &PerseusConfig,
    seed: u64,
) -> Result<AlphaVectors<P::Action>, PomdpError> {
    let mut rng = SimRng::seed_from_u64(seed);
    let mdp = MdpValue::solve(problem, 1, 1e-9, 100_000, &mut rng).with_blind(1e-9, 100_000);
    AlphaVectors::solve(problem, &mdp, start, config, &mut rng)
}

/// Every state index with weight `1/n`.
fn uniform_points(n: usize) -> Vec<(u32, f64)> {
    (0..n as u32).map(|i| (i, 1.0 / n as f64)).collect()
}

/// Runs the plan of the best vector at `points` on the problem's own `step` from start
/// states drawn by `draw`: mean and standard error of the discounted return over `n`
/// episodes of at most `steps` steps.
fn run_plan<P: EnumerableObservations>(
    problem: &P,
    set: &AlphaVectors<P::Action>,
    points: &[(u32, f64)],
    draw: impl Fn(&mut SimRng) -> P::State,
    (n, steps): (usize, usize),
    rng: &mut SimRng,
) -> (f64, f64) {
    let observations = problem.observations();
    let start = set.best_plan(points).expect("vectors");
    let returns: Vec<f64> = (0..n)
        .map(|_| {
            let (mut s, mut node) = (draw(rng), start);
            let (mut ret, mut discount) = (0.0, 1.0);
            for _ in 0..steps {
                let a = set.plan_action(node).expect("plan node").clone();
                let st = problem.step(&s, &a, rng);
                ret += discount * st.reward.total();
                discount *= problem.discount();
                if st.terminal {
                    break;
                }
                let o = observations.iter().position(|o| *o == st.observation);
                node = set
                    .plan_next(node, o.expect("listed") as u32)
                    .expect("node");
                s = st.next_state;
            }
            ret
        })
        .collect();
    mean_and_se(&returns)
}

/// On the 3-door Tiger the bound at the uniform belief reaches the optimum (37.63 over 100
/// steps; the infinite-horizon optimum is at most 0.95^100 · 200 = 1.18 above, since no step
/// pays more than 10) and the plan behind it, run on the problem, earns it. A backup that
/// dropped the discount or mis-weighted an observation breaks one of the two.
#[test]
fn tiger3_bound_is_near_the_optimum_and_earned_by_its_plan() {
    let t = TigerDoors::new(3);
    let set = solve(&t, &WeightedParticles::uniform(vec![0u8, 1, 2]), 500, 1).unwrap();
    let points = uniform_points(3);
    let bound = set.best_weighted(&points).0;
    assert!((37.5..=37.63 + 1.18).contains(&bound), "bound {bound}");
    assert!(
        (bound - set.start_value).abs() < 1e-12,
        "{}",
        set.start_value
    );
    let mut rng = SimRng::seed_from_u64(7);
    let (mean, se) = run_plan(
        &t,
        &set,
        &points,
        |r| r.below(3) as u8,
        (6000, 250),
        &mut rng,
    );
    assert!(
        (mean - bound).abs() < 4.0 * se + 0.01,
        "plan {mean} ± {se}, bound {bound}"
    );
    // The plan listens first: opening at the uniform belief loses on average.
    let first = set.best_plan(&points).unwrap();
    assert_eq!(set.plan_action(first), Some(&DoorAction::Listen));
}

/// On Tag the bound at the uniform start is far above the best blind policy (about −19.5:
/// one move forever never tags) and its plan earns it on the problem.
#[test]
fn tag_bound_is_earned_by_its_plan_and_far_above_the_blind_bound() {
    let start = WeightedParticles::uniform(Tag.states());
    let set = solve(&Tag, &start, 300, 2).unwrap();
    let points = uniform_points(Tag.states().len());
    let bound = set.best_weighted(&points).0;
    assert!(bound > -12.0, "bound {bound}");
    let mut rng = SimRng::seed_from_u64(8);
    let (mean, se) = run_plan(
        &Tag,
        &set,
        &points,
        |r| Tag.initial_state(r),
        (3000, 250),
        &mut rng,
    );
    assert!(
        (mean - bound).abs() < 4.0 * se + 0.01,
        "plan {mean} ± {se}, bound {bound}"
    );
    assert!(set.rounds > 1 && set.backups > 0 && set.beliefs == 300);
}

#[test]
fn same_seed_gives_the_same_vectors() {
    let start = WeightedParticles::uniform(vec![0u8, 1, 2]);
    let t = TigerDoors::new(3);
    let (a, b) = (
        solve(&t, &start, 200, 3).unwrap(),
        solve(&t, &start, 200, 3).unwrap(),
    );
    assert_eq!(
        (a.len(), a.rounds, a.backups),
        (b.len(), b.rounds, b.backups)
    );
    assert_eq!(a.start_value.to_bits(), b.start_value.to_bits());
}

fn despot_row(
    problem: ProblemKind,
    leaf: LeafKind,
    episodes: usize,
) -> virtuesim::pomdp::bench::single::SingleReport {
    let opts = SingleOptions {
        problem,
        planner: PlannerKind::Despot,
        leaf,
        sims: Some(1),
        episodes,
        scenarios: 200,
        filter_particles: 300,
        alpha_beliefs: 300,
        ..SingleOptions::default()
    };
    run_single(&opts, |_| {}).unwrap()
}

/// With the bound as DESPOT's lower bound, one trial per decision plays Tag at the bound's
/// level (the search plan is in the vectors), where the blind bound leaves one trial far
/// behind: −6.05 ± 0.59 against −11.66 ± 0.84 when this test was written (100 episodes).
#[test]
fn despot_with_the_point_based_bound_plays_tag_well_with_one_trial() {
    let alpha = despot_row(ProblemKind::Tag, LeafKind::Alpha, 100);
    let blind = despot_row(ProblemKind::Tag, LeafKind::Blind, 100);
    let (a, b) = (
        alpha.row.belief_expected_return,
        blind.row.belief_expected_return,
    );
    assert!(a.0 - 3.0 * a.1 > b.0 + 3.0 * b.1, "alpha {a:?} blind {b:?}");
    let summary = alpha.alpha_vectors.expect("summary");
    assert!(summary.beliefs == 300 && summary.vectors > 3, "{summary:?}");
    // The return is the bound's, within noise: the bound is a policy's value, not a guess.
    assert!(
        (a.0 - summary.start_value).abs() < 3.0 * a.1 + 0.3,
        "alpha {a:?} bound {}",
        summary.start_value
    );
    assert!(blind.alpha_vectors.is_none());
}

/// On the 3-door Tiger one trial with the point-based bound meets the bar, 95% of
/// the optimum 37.63 (not below it by more than two standard errors).
#[test]
fn despot_with_the_point_based_bound_meets_the_tiger3_bar_with_one_trial() {
    let alpha = despot_row(ProblemKind::Tiger3, LeafKind::Alpha, 300);
    let a = alpha.row.belief_expected_return;
    assert!(a.0 + 2.0 * a.1 > 0.95 * 37.63, "alpha {a:?}");
    let summary = alpha.alpha_vectors.expect("summary");
    assert!(summary.start_value > 37.0, "{summary:?}");
}

/// The 3-door Tiger with its door observations left out of the list: the model cannot
/// explain a listen, and the error says what to fix.
#[derive(Clone)]
struct Unlisted(TigerDoors);

impl Pomdp for Unlisted {
    type State = u8;
    type Action = DoorAction;
    type Observation = Option<u8>;
    fn initial_state(&self, rng: &mut SimRng) -> u8 {
        self.0.initial_state(rng)
    }
    fn step(&self, s: &u8, a: &DoorAction, rng: &mut SimRng) -> Step<u8, Option<u8>> {
        self.0.step(s, a, rng)
    }
    fn legal_actions(&self, s: &u8, out: &mut Vec<DoorAction>) {
        self.0.legal_actions(s, out)
    }
    fn discount(&self) -> f64 {
        self.0.discount()
    }
    fn reward_range(&self) -> (f64, f64) {
        self.0.reward_range()
    }
    fn observation_likelihood(
        &self,
        s: &u8,
        a: &DoorAction,
        n: &u8,
        o: &Option<u8>,
    ) -> Option<f64> {
        self.0.observation_likelihood(s, a, n, o)
    }
}

impl EnumerableStates for Unlisted {
    fn states(&self) -> Vec<u8> {
        self.0.states()
    }
    fn state_index(&self, s: &u8) -> Option<usize> {
        self.0.state_index(s)
    }
    fn transitions(&self, s: &u8, a: &DoorAction) -> Option<Vec<Transition>> {
        self.0.transitions(s, a)
    }
}

impl EnumerableObservations for Unlisted {
    fn observations(&self) -> Vec<Option<u8>> {
        vec![None]
    }
}

#[test]
fn an_observation_missing_from_the_list_is_an_error_that_names_the_fix() {
    let p = Unlisted(TigerDoors::new(3));
    let err = solve(&p, &WeightedParticles::uniform(vec![0u8]), 50, 1)
        .unwrap_err()
        .to_string();
    assert!(err.contains("Listen"), "{err}");
    assert!(
        err.contains("EnumerableObservations::observations"),
        "{err}"
    );
    let empty = solve(
        &TigerDoors::new(3),
        &WeightedParticles::uniform(Vec::new()),
        50,
        1,
    );
    assert!(empty.is_err());
}

/// The α-vectors are a DESPOT lower bound: asked of POMCP or PFT-DPW, the bench refuses
/// with the leaves those planners take, and runs nothing.
#[test]
fn alpha_leaf_outside_despot_is_refused_with_the_leaves_that_work() {
    for planner in [PlannerKind::Pomcp, PlannerKind::PftDpw] {
        let opts = SingleOptions {
            problem: ProblemKind::Tiger3,
            planner,
            leaf: LeafKind::Alpha,
            sims: Some(1),
            episodes: 1,
            ..SingleOptions::default()
        };
        let err = run_single(&opts, |_| {}).unwrap_err().to_string();
        assert!(err.contains("DESPOT lower bound"), "{err}");
        assert!(err.contains("random, mdp, blind or belief"), "{err}");
    }
}

/// The uniform start belief of RockSample(4,4): every rock pattern at the start cell.
fn rock_start(rs: &RockSample) -> (WeightedParticles<RockState>, Vec<(u32, f64)>) {
    let states: Vec<RockState> = (0..1u16 << rs.rocks.len())
        .map(|good| RockState {
            x: rs.start.0,
            y: rs.start.1,
            good,
        })
        .collect();
    let w = 1.0 / states.len() as f64;
    let mut points: Vec<(u32, f64)> = states
        .iter()
        .map(|s| (rs.state_index(s).expect("indexed") as u32, w))
        .collect();
    points.sort_unstable_by_key(|p| p.0);
    (WeightedParticles::uniform(states), points)
}

/// RockSample is "check a rock, then go and sample it": random walks seldom follow such a
/// path, so Perseus on their beliefs leaves the bound far under what upper-bound-guided
/// trials reach. The guided bound is still the value of a real plan (run on the problem, it
/// earns it), and the trials' upper bound stays above what the plan earns while lying under
/// the MDP's full-information value it started from. A sawtooth that lowered the upper bound
/// too far, or a backup that mis-weighted an observation, breaks one of these.
#[test]
fn guided_trials_lift_the_bound_where_random_walks_miss_the_sensing_plan() {
    let rs = RockSample::rs_4_4();
    let (start, points) = rock_start(&rs);
    let walks = solve(&rs, &start, 1000, 4).unwrap();
    let guided = solve_with(
        &rs,
        &start,
        &PerseusConfig {
            beliefs: 1,
            max_rounds: 0,
            guided_trials: 100,
            ..PerseusConfig::default()
        },
        4,
    )
    .unwrap();
    let (bw, bg) = (walks.start_value, guided.start_value);
    assert!(bg > bw + 0.25, "guided {bg} walks {bw}");
    assert!((bg - guided.best_weighted(&points).0).abs() < 1e-9);
    // DESPOT weighs the vectors indexed under a node's most common state: at the start that
    // keeps the start's plan (up to rounding), and never exceeds the full maximum.
    let local = guided.best_local(&points).0;
    assert!(
        local <= bg + 1e-9 && local > bg - 1e-6,
        "local {local} full {bg}"
    );
    let mut rng = SimRng::seed_from_u64(9);
    let (mean, se) = run_plan(
        &rs,
        &guided,
        &points,
        |r| rs.initial_state(r),
        (4000, 100),
        &mut rng,
    );
    assert!(
        (mean - bg).abs() < 4.0 * se + 0.01,
        "plan {mean} ± {se}, bound {bg}"
    );
    let upper = guided.upper_start.expect("trials ran");
    let mdp = MdpValue::solve(&rs, 1, 1e-9, 100_000, &mut SimRng::seed_from_u64(4));
    let full_information = points
        .iter()
        .map(|&(i, w)| w * mdp.value_at(i as usize))
        .sum::<f64>();
    assert!(upper > mean + 3.0 * se, "upper {upper} plan {mean} ± {se}");
    assert!(
        upper < full_information - 0.5,
        "upper {upper} MDP {full_information}"
    );
    assert!(guided.upper_points > 0 && walks.upper_start.is_none());
}

/// Guided trials need no random numbers: the same problem and start give the same vectors,
/// bit for bit, whatever the seed.
#[test]
fn guided_trials_are_a_function_of_the_problem_and_start_only() {
    let rs = RockSample::rs_4_4();
    let (start, _) = rock_start(&rs);
    let config = PerseusConfig {
        beliefs: 1,
        max_rounds: 0,
        guided_trials: 20,
        ..PerseusConfig::default()
    };
    let (a, b) = (
        solve_with(&rs, &start, &config, 5).unwrap(),
        solve_with(&rs, &start, &config, 6).unwrap(),
    );
    assert_eq!((a.len(), a.backups), (b.len(), b.backups));
    assert_eq!(a.start_value.to_bits(), b.start_value.to_bits());
    assert_eq!(
        a.upper_start.map(f64::to_bits),
        b.upper_start.map(f64::to_bits)
    );
}
