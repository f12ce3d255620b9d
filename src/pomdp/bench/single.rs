//! One bench row: a (problem, planner, budget) with generic leaf estimates only, as
//! `virtuesim bench pomdp --problem P --planner Q --sims K --episodes N` runs it.
//!
//! No problem-specific help reaches the planner: POMCP and PFT-DPW use the automatic
//! exploration constant and uniformly random rollouts (`--leaf random`), the underlying
//! MDP's value of the leaf's state (`--leaf mdp` or `blind`, [`MdpLeaf`]) or QMDP's value
//! of the leaf's belief (`--leaf belief`, [`QmdpBeliefLeaf`]); DESPOT uses either a
//! random default policy with the trivial upper bound (`random`), the QMDP default policy
//! (`mdp`), the best blind policy (`blind`, the default; `belief` too) or the
//! most-likely-state policy (`mode`, DESPOT only), each with QMDP's value of the node's
//! states as upper bound ([`QmdpUpper`], `--upper qmdp`, the default) or the mean of the
//! states' MDP values ([`MdpUpper`], `--upper mdp`). The MDP is solved once per row, before the
//! episodes (its time is reported apart, not in the time per decision).

use super::control::{ControlVariate, regression_estimate};
use super::{
    BenchRow, EpisodeScore, Episodes, PlannerKind, Tally, row, score_rock_sample, score_tiger,
    score_tiger_doors,
};
use crate::pomdp::belief::{FilterMethod, ParticleFilter, WeightedParticles};
use crate::pomdp::error::PomdpError;
use crate::pomdp::planner::Budget;
use crate::pomdp::planner::bounds::{
    BlindDefault, MdpUpper, ModeDefault, QmdpDefault, QmdpUpper, RandomDefault, TrivialUpper,
    UpperBound,
};
use crate::pomdp::planner::despot::{Despot, DespotConfig};
use crate::pomdp::planner::mdp::{EnumerableStates, MdpLeaf, MdpValue};
use crate::pomdp::planner::pft_dpw::{PftDpwConfig, Pftdpw};
use crate::pomdp::planner::point_based::{
    AlphaDefault, AlphaVectors, EnumerableObservations, PerseusConfig,
};
use crate::pomdp::planner::pomcp::{Pomcp, PomcpConfig};
use crate::pomdp::planner::qmdp_leaf::QmdpBeliefLeaf;
use crate::pomdp::problems::rock_sample::RockSample;
use crate::pomdp::problems::tag::Tag;
use crate::pomdp::problems::tiger::Tiger;
use crate::pomdp::problems::tiger_n::TigerDoors;
use crate::pomdp::simulate::{History, InitialBelief, mean_and_se};
use crate::rng::SimRng;
use serde::Serialize;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// DESPOT trials per decision when no budget is given.
pub const DEFAULT_TRIALS: u64 = 1000;

/// The bench problems of one-row runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ProblemKind {
    Tiger,
    Tiger3,
    RockSample,
    Tag,
}

impl std::str::FromStr for ProblemKind {
    type Err = PomdpError;
    fn from_str(s: &str) -> Result<Self, PomdpError> {
        match s.to_ascii_lowercase().as_str() {
            "tiger" => Ok(Self::Tiger),
            "tiger3" => Ok(Self::Tiger3),
            "rocksample" | "rs78" => Ok(Self::RockSample),
            "tag" => Ok(Self::Tag),
            o => Err(PomdpError::InvalidConfig(format!("unknown problem {o:?}"))),
        }
    }
}

/// How leaves are valued (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum LeafKind {
    Random,
    Mdp,
    /// DESPOT: the best blind policy's value as lower bound, the MDP as upper bound.
    /// POMCP / PFT-DPW: as `Mdp`.
    Blind,
    /// POMCP / PFT-DPW: QMDP's value of the leaf's belief ([`QmdpBeliefLeaf`], tracked
    /// along the tree). DESPOT: as `Blind` (DESPOT has no rollout policy).
    Belief,
    /// DESPOT only: the most-likely-state default policy ([`ModeDefault`]) with the MDP
    /// upper bound.
    Mode,
    /// DESPOT only: point-based α-vectors ([`AlphaVectors`], Perseus from the problem's
    /// initial distribution) as the lower bound, in closed form ([`AlphaDefault`]).
    Alpha,
}

impl std::str::FromStr for LeafKind {
    type Err = PomdpError;
    fn from_str(s: &str) -> Result<Self, PomdpError> {
        match s.to_ascii_lowercase().as_str() {
            "random" => Ok(Self::Random),
            "mdp" | "qmdp" => Ok(Self::Mdp),
            "blind" => Ok(Self::Blind),
            "belief" | "qmdp-belief" => Ok(Self::Belief),
            "mode" | "mls" => Ok(Self::Mode),
            "alpha" | "perseus" => Ok(Self::Alpha),
            o => Err(PomdpError::InvalidConfig(format!("unknown leaf {o:?}"))),
        }
    }
}

/// DESPOT's upper bound in a row whose leaf is not `random`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum UpperKind {
    /// The mean over the node's states of `V_MDP` ([`MdpUpper`]).
    Mdp,
    /// QMDP's value of the node's states, `max_a mean_s Q_MDP` ([`QmdpUpper`]): tighter.
    Qmdp,
}

impl std::str::FromStr for UpperKind {
    type Err = PomdpError;
    fn from_str(s: &str) -> Result<Self, PomdpError> {
        match s.to_ascii_lowercase().as_str() {
            "mdp" => Ok(Self::Mdp),
            "qmdp" => Ok(Self::Qmdp),
            o => Err(PomdpError::InvalidConfig(format!(
                "unknown upper bound {o:?} (mdp or qmdp)"
            ))),
        }
    }
}

/// The row's upper bound, one type for both kinds.
enum RowUpper<A> {
    Mdp(MdpUpper<A>),
    Qmdp(QmdpUpper<A>),
}

impl<P: EnumerableStates> UpperBound<P> for RowUpper<P::Action> {
    fn upper(&self, problem: &P, state: &P::State, steps_left: usize) -> f64 {
        match self {
            Self::Mdp(u) => u.upper(problem, state, steps_left),
            Self::Qmdp(u) => u.upper(problem, state, steps_left),
        }
    }

    fn upper_mean(&self, problem: &P, states: &[P::State], steps_left: usize) -> f64 {
        match self {
            Self::Mdp(u) => u.upper_mean(problem, states, steps_left),
            Self::Qmdp(u) => u.upper_mean(problem, states, steps_left),
        }
    }
}

fn upper<A>(opts: &SingleOptions, v: &Arc<MdpValue<A>>) -> RowUpper<A> {
    match opts.upper {
        UpperKind::Mdp => RowUpper::Mdp(MdpUpper::new(v.clone())),
        UpperKind::Qmdp => RowUpper::Qmdp(QmdpUpper::new(v.clone())),
    }
}

/// Settings of one row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SingleOptions {
    pub problem: ProblemKind,
    pub planner: PlannerKind,
    pub leaf: LeafKind,
    /// Simulations (DESPOT: trials) per decision; takes precedence over `budget_ms`.
    pub sims: Option<u64>,
    pub budget_ms: Option<u64>,
    pub episodes: usize,
    /// Steps per episode (Tiger) or cap (others).
    pub max_steps: usize,
    pub seed: u64,
    pub filter_particles: usize,
    /// DESPOT's scenarios `K`.
    pub scenarios: usize,
    /// DESPOT's λ.
    pub lambda: f64,
    /// DESPOT: simulated default-policy steps before the tail value (`None`: to the depth).
    pub default_steps: Option<usize>,
    /// DESPOT with `mdp` or `mode` leaves: the default policy is lazy
    /// ([`DefaultPolicy::is_lazy`](crate::pomdp::DefaultPolicy::is_lazy)).
    pub lazy_default: bool,
    /// DESPOT's upper bound where the leaf is not `random` (default: QMDP, the better one on
    /// the 3-door Tiger, RockSample and Tag; see docs/pomdp_bench.md).
    pub upper: UpperKind,
    /// DESPOT with `--leaf alpha`: beliefs Perseus collects before the episodes.
    pub alpha_beliefs: usize,
    /// DESPOT with `--leaf alpha`: Perseus's rounds at most.
    pub alpha_rounds: usize,
    /// DESPOT with `--leaf alpha`: upper-bound-guided trials before the rounds (0: random
    /// walks only; see [`PerseusConfig::guided_trials`]).
    pub alpha_trials: usize,
}

/// The agent's belief-filter particles unless told otherwise.
pub const DEFAULT_FILTER_PARTICLES: usize = 1000;

impl Default for SingleOptions {
    fn default() -> Self {
        Self {
            problem: ProblemKind::Tiger3,
            planner: PlannerKind::Despot,
            leaf: LeafKind::Blind,
            sims: None,
            budget_ms: None,
            episodes: 100,
            max_steps: 100,
            seed: 1,
            filter_particles: DEFAULT_FILTER_PARTICLES,
            scenarios: 500,
            lambda: 0.0,
            default_steps: None,
            lazy_default: false,
            upper: UpperKind::Qmdp,
            alpha_beliefs: PerseusConfig::default().beliefs,
            alpha_rounds: PerseusConfig::default().max_rounds,
            alpha_trials: PerseusConfig::default().guided_trials,
        }
    }
}

/// Perseus's result for a `--leaf alpha` row.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AlphaSummary {
    pub vectors: usize,
    pub rounds: usize,
    pub backups: usize,
    pub beliefs: usize,
    /// The bound's value at the start belief (1000 draws of the initial state).
    pub start_value: f64,
    /// With guided trials: their upper bound at the start belief, and its points.
    pub upper_start: Option<f64>,
    pub upper_points: usize,
}

/// The row and what it took.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SingleReport {
    pub options: SingleOptions,
    pub row: BenchRow,
    /// Time to solve the MDP once for the row (0 with random leaves), Perseus included.
    pub mdp_solve_ms: f64,
    /// With `--leaf alpha`: what Perseus computed.
    pub alpha_vectors: Option<AlphaSummary>,
    /// The returns adjusted by the true start state's MDP value ([`super::control`]), where
    /// an MDP was solved (every leaf but `random`) and the start states' values vary.
    pub control_variate: Option<ControlVariate>,
    pub total_seconds: f64,
}

impl SingleOptions {
    fn budget(&self) -> (Budget, String) {
        match (self.sims, self.budget_ms) {
            (Some(n), _) => (Budget::Simulations(n.max(1)), format!("{n} sims")),
            (None, Some(ms)) => (
                Budget::WallTime(Duration::from_millis(ms.max(1))),
                format!("{ms} ms"),
            ),
            (None, None) => (
                Budget::Simulations(DEFAULT_TRIALS),
                format!("{DEFAULT_TRIALS} sims"),
            ),
        }
    }
}

/// Runs one row (see the module docs). Errors only on an invalid configuration.
pub fn run_single(
    opts: &SingleOptions,
    mut progress: impl FnMut(&str),
) -> Result<SingleReport, PomdpError> {
    let start = Instant::now();
    let run = match opts.problem {
        ProblemKind::Tiger => {
            let t = Tiger::default();
            let score = |h: &History<_, _, _>| score_tiger(&t, h);
            run_problem(&t, "tiger", opts, &score, None, &mut progress)?
        }
        ProblemKind::Tiger3 => {
            let t = TigerDoors::new(3);
            let score = |h: &History<_, _, _>| score_tiger_doors(&t, h);
            run_problem(&t, "tiger3", opts, &score, None, &mut progress)?
        }
        ProblemKind::RockSample => {
            let r = RockSample::rs_7_8();
            let score = |h: &History<_, _, _>| score_rock_sample(&r, h);
            run_problem(&r, "rocksample(7,8)", opts, &score, None, &mut progress)?
        }
        ProblemKind::Tag => {
            let init: InitialBelief<_> =
                Arc::new(|s, n, _: &mut SimRng| Tag::belief_given_start(s, n));
            run_problem(
                &Tag,
                "tag",
                opts,
                &realised::<_, _, _>,
                Some(init),
                &mut progress,
            )?
        }
    };
    Ok(SingleReport {
        options: opts.clone(),
        row: run.row,
        mdp_solve_ms: run.mdp_ms,
        alpha_vectors: run.alpha,
        control_variate: run.control,
        total_seconds: start.elapsed().as_secs_f64(),
    })
}

/// The realised return as the score (problems without an exact-belief scorer).
fn realised<S, A, O>(h: &History<S, A, O>) -> EpisodeScore {
    EpisodeScore {
        belief_expected_return: h.discounted_return,
        regret: None,
        suboptimal_decisions: 0,
    }
}

type Score<'a, P> = super::Scorer<'a, P>;

/// What [`run_problem`] measured.
struct ProblemRun {
    row: BenchRow,
    mdp_ms: f64,
    alpha: Option<AlphaSummary>,
    control: Option<ControlVariate>,
}

fn run_problem<P>(
    problem: &P,
    name: &str,
    opts: &SingleOptions,
    score: &Score<'_, P>,
    initial_belief: Option<InitialBelief<P::State>>,
    progress: &mut dyn FnMut(&str),
) -> Result<ProblemRun, PomdpError>
where
    P: EnumerableObservations + Clone + Sync,
    P::Action: Send + Sync,
{
    if opts.filter_particles == 0 {
        return Err(PomdpError::InvalidConfig(format!(
            "belief filter with 0 particles; give at least 1 (the default is {DEFAULT_FILTER_PARTICLES})"
        )));
    }
    let root = SimRng::seed_from_u64(opts.seed);
    let filter = ParticleFilter::new(opts.filter_particles, FilterMethod::Importance);
    let rng = root.fork(600);
    if matches!(opts.leaf, LeafKind::Mode | LeafKind::Alpha) && opts.planner != PlannerKind::Despot
    {
        return Err(PomdpError::InvalidConfig(format!(
            "leaf {:?} is a DESPOT lower bound; POMCP and PFT-DPW take random, mdp, blind or belief",
            opts.leaf
        )));
    }
    let t0 = Instant::now();
    let mdp = (opts.leaf != LeafKind::Random).then(|| {
        // Blind values too: the lower bound of `blind`, the tail of `mdp`'s QMDP default.
        let v = MdpValue::solve(problem, 1, 1e-6, 10_000, &mut root.fork(601));
        Arc::new(v.with_blind(1e-6, 10_000))
    });
    let alpha = match (&mdp, opts.leaf) {
        (Some(v), LeafKind::Alpha) => Some(Arc::new(alpha_vectors(problem, v, opts, &root)?)),
        _ => None,
    };
    let mdp_ms = t0.elapsed().as_secs_f64() * 1e3;
    let start_value = mdp.clone().map(|v| move |s: &P::State| v.value(problem, s));
    let episodes = Episodes {
        problem,
        score,
        max_steps: opts.max_steps,
        filter: &filter,
        rng: &rng,
        initial_belief,
        start_value: start_value.as_ref().map(|f| f as &super::StartValue<'_, P>),
    };
    let (budget, label) = opts.budget();
    let label = format!("{label}, leaf {:?}", opts.leaf);
    let n = opts.episodes;
    let tag = format!("{name}/{}", opts.planner.name());
    let pomcp = PomcpConfig {
        budget,
        ..PomcpConfig::default()
    };
    let pft = PftDpwConfig {
        budget,
        ..PftDpwConfig::default()
    };
    let despot = despot_config(opts, budget);
    let control_mean = mdp
        .as_ref()
        .map(|v| start_value_mean(problem, v, &mut root.fork(603)));
    let t: Tally = match (opts.planner, mdp) {
        (PlannerKind::Pomcp, None) => episodes.run(
            &|| Pomcp::new(problem.clone(), pomcp.clone()),
            n,
            &tag,
            progress,
        )?,
        (PlannerKind::Pomcp, Some(v)) if opts.leaf == LeafKind::Belief => {
            let make = || {
                let leaf = QmdpBeliefLeaf::new(problem.clone(), v.clone());
                Pomcp::with_rollout(problem.clone(), pomcp.clone(), leaf)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Pomcp, Some(v)) => {
            let make = || {
                let leaf = MdpLeaf::new(problem.clone(), v.clone());
                Pomcp::with_rollout(problem.clone(), pomcp.clone(), leaf)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::PftDpw, None) => episodes.run(
            &|| Pftdpw::new(problem.clone(), pft.clone()),
            n,
            &tag,
            progress,
        )?,
        (PlannerKind::PftDpw, Some(v)) if opts.leaf == LeafKind::Belief => {
            let make = || {
                let leaf = QmdpBeliefLeaf::new(problem.clone(), v.clone());
                Pftdpw::with_rollout(problem.clone(), pft.clone(), leaf)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::PftDpw, Some(v)) => {
            let make = || {
                let leaf = MdpLeaf::new(problem.clone(), v.clone());
                Pftdpw::with_rollout(problem.clone(), pft.clone(), leaf)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Despot, None) => {
            let make = || {
                Despot::with_bounds(problem.clone(), despot.clone(), RandomDefault, TrivialUpper)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Despot, Some(v))
            if matches!(opts.leaf, LeafKind::Blind | LeafKind::Belief) =>
        {
            let make = || {
                let (lo, up) = (BlindDefault::new(v.clone()), upper(opts, &v));
                Despot::with_bounds(problem.clone(), despot.clone(), lo, up)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Despot, Some(v)) if alpha.is_some() => {
            let vectors = alpha.clone().ok_or(PomdpError::EmptyBelief)?;
            let make = || {
                let (lo, up) = (AlphaDefault::new(vectors.clone()), upper(opts, &v));
                Despot::with_bounds(problem.clone(), despot.clone(), lo, up)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Despot, Some(v)) if opts.leaf == LeafKind::Mode => {
            let make = || {
                let lo = if opts.lazy_default {
                    ModeDefault::lazy(v.clone())
                } else {
                    ModeDefault::new(v.clone())
                };
                let up = upper(opts, &v);
                Despot::with_bounds(problem.clone(), despot.clone(), lo, up)
            };
            episodes.run(&make, n, &tag, progress)?
        }
        (PlannerKind::Despot, Some(v)) => {
            let make = || {
                let lo = if opts.lazy_default {
                    QmdpDefault::lazy(v.clone())
                } else {
                    QmdpDefault::new(v.clone())
                };
                let up = upper(opts, &v);
                Despot::with_bounds(problem.clone(), despot.clone(), lo, up)
            };
            episodes.run(&make, n, &tag, progress)?
        }
    };
    let label = if opts.planner == PlannerKind::Despot {
        let steps = opts
            .default_steps
            .map_or(String::new(), |n| format!(", default steps {n}"));
        let simulated = matches!(opts.leaf, LeafKind::Mdp | LeafKind::Mode);
        let lazy = if opts.lazy_default && simulated {
            ", lazy default"
        } else {
            ""
        };
        let upper = match (opts.upper, opts.leaf) {
            (UpperKind::Qmdp, l) if l != LeafKind::Random => ", QMDP upper bound",
            _ => "",
        };
        format!(
            "{label}, K={}, λ={}{steps}{lazy}{upper}",
            opts.scenarios, opts.lambda
        )
    } else {
        label
    };
    Ok(ProblemRun {
        row: row(
            opts.planner.name(),
            name,
            label,
            &t,
            reference(opts.problem),
            None,
        ),
        mdp_ms,
        alpha: alpha.map(|a| AlphaSummary {
            vectors: a.len(),
            rounds: a.rounds,
            backups: a.backups,
            beliefs: a.beliefs,
            start_value: a.start_value,
            upper_start: a.upper_start,
            upper_points: a.upper_points,
        }),
        control: control_mean.and_then(|mu| control_variate(&t, mu)),
    })
}

/// Draws of the initial state behind the control variate's mean: its standard error is
/// then about `s.d.(V_MDP(s_0)) / 450`, well under the rows' own.
const CONTROL_DRAWS: usize = 200_000;

/// Mean and variance of the mean of `V_MDP(s_0)` over [`CONTROL_DRAWS`] draws of the
/// problem's initial state (the control variate's `μ`, see [`super::control`]).
fn start_value_mean<P: EnumerableStates>(
    problem: &P,
    mdp: &MdpValue<P::Action>,
    rng: &mut SimRng,
) -> (f64, f64) {
    let values: Vec<f64> = (0..CONTROL_DRAWS)
        .map(|_| mdp.value(problem, &problem.initial_state(rng)))
        .collect();
    let (mean, se) = mean_and_se(&values);
    (mean, se * se)
}

/// Both returns adjusted by the start states' MDP values (`None` if they do not vary).
fn control_variate(t: &Tally, (mu, mu_var): (f64, f64)) -> Option<ControlVariate> {
    let x = &t.start_values;
    Some(ControlVariate {
        control_mean: (mu, mu_var.sqrt()),
        control_draws: CONTROL_DRAWS,
        realised: regression_estimate(&t.returns, x, mu, mu_var)?,
        belief_expected: regression_estimate(&t.expected_returns, x, mu, mu_var)?,
    })
}

/// Perseus from 1000 draws of the problem's initial state (the bench's start beliefs are
/// narrower, e.g. Tag's robot cell is known: one step of the walks reaches them).
fn alpha_vectors<P>(
    problem: &P,
    mdp: &MdpValue<P::Action>,
    opts: &SingleOptions,
    root: &SimRng,
) -> Result<AlphaVectors<P::Action>, PomdpError>
where
    P: EnumerableObservations,
{
    let mut rng = root.fork(602);
    let start =
        WeightedParticles::uniform((0..1000).map(|_| problem.initial_state(&mut rng)).collect());
    let config = PerseusConfig {
        beliefs: opts.alpha_beliefs,
        max_rounds: opts.alpha_rounds,
        guided_trials: opts.alpha_trials,
        ..PerseusConfig::default()
    };
    AlphaVectors::solve(problem, mdp, &start, &config, &mut rng)
}

fn despot_config(opts: &SingleOptions, budget: Budget) -> DespotConfig {
    DespotConfig {
        budget,
        scenarios: opts.scenarios.max(1),
        lambda: opts.lambda,
        default_steps: opts.default_steps,
        ..DespotConfig::default()
    }
}

/// Published reference values (see `docs/pomdp_bench.md`).
fn reference(p: ProblemKind) -> Option<f64> {
    Some(match p {
        ProblemKind::Tiger => 19.26,
        ProblemKind::Tiger3 => 37.63,
        ProblemKind::RockSample => 21.42,
        ProblemKind::Tag => -6.26,
    })
}
