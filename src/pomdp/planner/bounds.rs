//! DESPOT's bounds, chosen per problem without domain code: the default policy whose value
//! over a node's scenarios is the lower bound, and the upper bound on a state's value.
//!
//! Lower bounds ([`DefaultPolicy`]): the policy acts on the *set* of scenario states that
//! share a history (the node's particle belief, equally weighted), so one action is taken in
//! all of them and the bound is the value of a real policy, hence a valid lower bound:
//! * [`RandomDefault`]: uniformly random actions. Needs nothing; on problems where random
//!   play is ruinous (Tiger's doors) the bound is very loose and the search does all the work.
//! * [`QmdpDefault`]: the QMDP action over the set (needs [`EnumerableStates`]). Cheap and
//!   belief-aware, never gathers information for its own sake.
//! * [`ModeDefault`]: the MDP's action in the set's most frequent state (needs
//!   [`EnumerableStates`]). Goal-directed where one hidden value dominates the belief.
//! * [`FnDefault`]: any closure over the states (a heuristic the researcher has).
//! * [`super::point_based::AlphaDefault`]: the best of a set of point-based α-vectors
//!   (Perseus, computed once before planning; needs the states *and* the observations to be
//!   listable). The value of conditional plans, so it credits sensing, in closed form.
//!
//! Upper bounds ([`UpperBound`]):
//! * [`TrivialUpper`]: `r_max · (1 − γ^n)/(1 − γ)` from [`Pomdp::reward_range`]. Valid for
//!   any problem; loose, so the search explores broadly.
//! * [`MdpUpper`]: the underlying MDP's value (a fully informed agent does at least as
//!   well as any belief-based one). Tight where the hidden state matters little.
//!
//! Hazard: an "upper bound" that is not one (a heuristic below the true value) makes DESPOT
//! stop exploring branches too early; it then still acts, but on a pruned search.

use crate::pomdp::model::Pomdp;
use crate::pomdp::planner::mdp::{EnumerableStates, MdpValue, RowValue};
use crate::rng::SimRng;
use std::sync::Arc;

/// DESPOT's default policy π0: an action for a set of scenario states that share a history.
pub trait DefaultPolicy<P: Pomdp> {
    /// An action from `legal` (never empty) for the states `states` (never empty, equally
    /// likely). Randomness only from `rng`.
    fn action(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action;

    /// The policy's expected discounted return from `states` (mean over them), if known in
    /// closed form, with the index in `legal` of its first action; DESPOT then uses it instead
    /// of simulating the policy. `None` (the default): simulate.
    fn closed_form(
        &mut self,
        _problem: &P,
        _states: &[P::State],
        _legal: &[P::Action],
        _steps_left: usize,
    ) -> Option<(f64, usize)> {
        None
    }

    /// The value (mean over `states`) of a policy that takes over once a simulation of this
    /// one is cut short by [`DespotConfig::default_steps`](super::despot::DespotConfig::default_steps).
    /// It must be the value of a real policy (so the bound stays a lower bound). `None` (the
    /// default): the worst case, `r_min` per remaining step.
    fn tail_value(
        &mut self,
        _problem: &P,
        _states: &[P::State],
        _legal: &[P::Action],
    ) -> Option<f64> {
        None
    }

    /// Lazy evaluation: `true` makes DESPOT give every new node the [`Self::closed_form`]
    /// bound (which must then be `Some`) and simulate this policy only for the nodes that
    /// trials descend into, once each, keeping the higher value. Both are values of real
    /// policies, so the bound stays a lower bound; simulating a costly policy for a handful
    /// of nodes per trial instead of every child of every expansion is what makes it
    /// affordable. Default: `false`.
    fn is_lazy(&self) -> bool {
        false
    }
}

/// Uniformly random legal actions.
#[derive(Clone, Copy, Debug, Default)]
pub struct RandomDefault;

impl<P: Pomdp> DefaultPolicy<P> for RandomDefault {
    fn action(
        &mut self,
        _: &P,
        _: &[P::State],
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        legal[rng.below(legal.len())].clone()
    }
}

/// The QMDP action `argmax_a mean_s Q_MDP(s, a)` over the states (first of equals).
/// Where its simulation is cut short ([`DespotConfig::default_steps`]), the best blind
/// policy takes over if the values have blind policies ([`MdpValue::with_blind`]), the worst
/// case otherwise.
///
/// [`DespotConfig::default_steps`]: super::despot::DespotConfig::default_steps
#[derive(Clone, Debug)]
pub struct QmdpDefault<A> {
    values: Arc<MdpValue<A>>,
    lazy: bool,
}

impl<A> QmdpDefault<A> {
    pub fn new(values: Arc<MdpValue<A>>) -> Self {
        Self {
            values,
            lazy: false,
        }
    }

    /// New nodes start from the best blind policy's bound; the QMDP policy is simulated
    /// only below the nodes trials reach ([`DefaultPolicy::is_lazy`]). Needs blind values.
    pub fn lazy(values: Arc<MdpValue<A>>) -> Self {
        Self { values, lazy: true }
    }
}

impl<P: EnumerableStates> DefaultPolicy<P> for QmdpDefault<P::Action> {
    fn action(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        _: &mut SimRng,
    ) -> P::Action {
        let idx = states.iter().map(|s| problem.state_index(s));
        let (sums, _) = self.values.action_sums(idx, legal, RowValue::Q, f64::MIN);
        let mut best = (f64::NEG_INFINITY, 0);
        for (j, v) in sums.into_iter().enumerate() {
            if v > best.0 {
                best = (v, j);
            }
        }
        legal[best.1].clone()
    }

    fn closed_form(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        _steps_left: usize,
    ) -> Option<(f64, usize)> {
        lazy_start(self.lazy, &self.values, problem, states, legal)
    }

    fn tail_value(&mut self, problem: &P, states: &[P::State], legal: &[P::Action]) -> Option<f64> {
        best_blind(&self.values, problem, states, legal).map(|(v, _)| v)
    }

    fn is_lazy(&self) -> bool {
        self.lazy
    }
}

/// The most-likely-state policy (Cassandra, Kaelbling & Kurien 1996): the MDP's best action
/// in the state most of the set's states are (the smallest index among equally frequent
/// ones). It acts as if the belief's mode were the truth, so it heads for goals (on Tag: the
/// opponent's likeliest cell) but never gathers information for its own sake, and where no
/// state dominates the mode is an arbitrary one. Cut short
/// ([`DespotConfig::default_steps`]), the best blind policy takes over as for
/// [`QmdpDefault`]. A set with a state the problem cannot index gets a random action.
///
/// [`DespotConfig::default_steps`]: super::despot::DespotConfig::default_steps
#[derive(Clone, Debug)]
pub struct ModeDefault<A> {
    values: Arc<MdpValue<A>>,
    scratch: Vec<usize>,
    lazy: bool,
}

impl<A> ModeDefault<A> {
    pub fn new(values: Arc<MdpValue<A>>) -> Self {
        Self {
            values,
            scratch: Vec::new(),
            lazy: false,
        }
    }

    /// New nodes start from the best blind policy's bound; this policy is simulated only
    /// below the nodes trials reach ([`DefaultPolicy::is_lazy`]). Needs blind values.
    pub fn lazy(values: Arc<MdpValue<A>>) -> Self {
        Self {
            lazy: true,
            ..Self::new(values)
        }
    }
}

impl<P: EnumerableStates> DefaultPolicy<P> for ModeDefault<P::Action> {
    fn action(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        let best = mode_index(problem, states, &mut self.scratch).and_then(|mode| {
            let mut best: Option<(f64, usize)> = None;
            for (j, a) in legal.iter().enumerate() {
                if let Some(q) = self.values.q_at(mode, a)
                    && best.is_none_or(|(b, _)| q > b)
                {
                    best = Some((q, j));
                }
            }
            best
        });
        chosen_or_random(best, legal, rng)
    }

    fn closed_form(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        _steps_left: usize,
    ) -> Option<(f64, usize)> {
        lazy_start(self.lazy, &self.values, problem, states, legal)
    }

    fn tail_value(&mut self, problem: &P, states: &[P::State], legal: &[P::Action]) -> Option<f64> {
        best_blind(&self.values, problem, states, legal).map(|(v, _)| v)
    }

    fn is_lazy(&self) -> bool {
        self.lazy
    }
}

/// A lazy simulated policy's closed form: the best blind policy, the bound a new node starts
/// from until DESPOT simulates the policy itself ([`DefaultPolicy::is_lazy`]); `None` (always
/// simulate) when not lazy.
fn lazy_start<P: EnumerableStates>(
    lazy: bool,
    values: &MdpValue<P::Action>,
    problem: &P,
    states: &[P::State],
    legal: &[P::Action],
) -> Option<(f64, usize)> {
    lazy.then(|| best_blind(values, problem, states, legal))
        .flatten()
}

/// The most frequent state index of `states` (smallest of equals); `None` if one has none.
fn mode_index<P: EnumerableStates>(
    problem: &P,
    states: &[P::State],
    scratch: &mut Vec<usize>,
) -> Option<usize> {
    scratch.clear();
    for s in states {
        scratch.push(problem.state_index(s)?);
    }
    scratch.sort_unstable();
    let mut best: Option<(usize, usize)> = None;
    for run in scratch.chunk_by(|a, b| a == b) {
        if best.is_none_or(|(n, _)| run.len() > n) {
            best = Some((run.len(), run[0]));
        }
    }
    best.map(|(_, i)| i)
}

/// The best blind policy (one action forever, Hauskrecht 1997) for the states: a valid
/// lower bound in closed form, no rollouts (needs [`MdpValue::with_blind`]). Cheapest of
/// the lower bounds per node, loosest where acting on observations matters. Hazard: the
/// values are infinite-horizon; a blind policy whose rewards are positive beyond the
/// remaining depth is then credited with them.
#[derive(Clone, Debug)]
pub struct BlindDefault<A> {
    values: Arc<MdpValue<A>>,
}

impl<A> BlindDefault<A> {
    pub fn new(values: Arc<MdpValue<A>>) -> Self {
        Self { values }
    }
}

impl<P: EnumerableStates> DefaultPolicy<P> for BlindDefault<P::Action> {
    fn action(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        let best = self.closed_form(problem, states, legal, usize::MAX);
        chosen_or_random(best, legal, rng)
    }

    fn closed_form(
        &mut self,
        problem: &P,
        states: &[P::State],
        legal: &[P::Action],
        _steps_left: usize,
    ) -> Option<(f64, usize)> {
        best_blind(&self.values, problem, states, legal)
    }
}

/// The action of a closed-form choice `(value, index in legal)`, or a uniformly random one
/// where there is none (a state without an index): the fallback every closed-form default
/// policy shares.
pub(crate) fn chosen_or_random<A: Clone>(
    choice: Option<(f64, usize)>,
    legal: &[A],
    rng: &mut SimRng,
) -> A {
    match choice {
        Some((_, j)) => legal[j].clone(),
        None => legal[rng.below(legal.len())].clone(),
    }
}

/// The best blind policy's mean value over `states` and its index in `legal`; `None` if a
/// state has no index or no action has a blind value in every state.
fn best_blind<P: EnumerableStates>(
    values: &MdpValue<P::Action>,
    problem: &P,
    states: &[P::State],
    legal: &[P::Action],
) -> Option<(f64, usize)> {
    let idx = states.iter().map(|s| problem.state_index(s));
    // NaN marks an action without a value for some state (not computed or not legal): it
    // poisons that action's sum, which is then skipped.
    let (sums, all_indexed) = values.action_sums(idx, legal, RowValue::Blind, f64::NAN);
    if !all_indexed {
        return None;
    }
    let mut best: Option<(f64, usize)> = None;
    for (j, sum) in sums.into_iter().enumerate() {
        if sum.is_nan() {
            continue;
        }
        let v = sum / states.len().max(1) as f64;
        if best.is_none_or(|(b, _)| v > b) {
            best = Some((v, j));
        }
    }
    best
}

/// A default policy from a closure `(states, legal, rng) -> action`.
pub struct FnDefault<F> {
    f: F,
}

impl<F> FnDefault<F> {
    pub fn new(f: F) -> Self {
        Self { f }
    }
}

impl<P, F> DefaultPolicy<P> for FnDefault<F>
where
    P: Pomdp,
    F: FnMut(&[P::State], &[P::Action], &mut SimRng) -> P::Action,
{
    fn action(
        &mut self,
        _: &P,
        states: &[P::State],
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        (self.f)(states, legal, rng)
    }
}

/// An upper bound on the optimal value from one state.
pub trait UpperBound<P: Pomdp> {
    /// At least the best expected discounted return from `state` over `steps_left` steps.
    fn upper(&self, problem: &P, state: &P::State, steps_left: usize) -> f64;

    /// At least the best expected return from the equally likely `states` (never empty),
    /// which share a history. Default: the mean of [`Self::upper`].
    fn upper_mean(&self, problem: &P, states: &[P::State], steps_left: usize) -> f64 {
        states
            .iter()
            .map(|s| self.upper(problem, s, steps_left))
            .sum::<f64>()
            / states.len().max(1) as f64
    }
}

/// `r_max · (1 − γ^n)/(1 − γ)` (`r_max · n` for γ = 1), `r_max` from the reward range.
#[derive(Clone, Copy, Debug, Default)]
pub struct TrivialUpper;

impl<P: Pomdp> UpperBound<P> for TrivialUpper {
    fn upper(&self, problem: &P, _: &P::State, steps_left: usize) -> f64 {
        let rmax = problem.reward_range().1;
        let g = problem.discount();
        if g >= 1.0 {
            return rmax * steps_left as f64;
        }
        let n = steps_left.min(i32::MAX as usize) as i32;
        rmax * (1.0 - crate::math::powi(g, n)) / (1.0 - g)
    }
}

/// The underlying MDP's (infinite-horizon) value. Hazard: with negative rewards an
/// infinite-horizon value can be below a short horizon's; it is capped at
/// [`TrivialUpper`] only from above, so keep `max_depth` near the effective horizon.
#[derive(Clone, Debug)]
pub struct MdpUpper<A> {
    values: Arc<MdpValue<A>>,
}

impl<A> MdpUpper<A> {
    pub fn new(values: Arc<MdpValue<A>>) -> Self {
        Self { values }
    }
}

impl<P: EnumerableStates> UpperBound<P> for MdpUpper<P::Action> {
    fn upper(&self, problem: &P, state: &P::State, steps_left: usize) -> f64 {
        if steps_left == 0 {
            return 0.0;
        }
        let v = self.values.value(problem, state);
        v.min(TrivialUpper.upper(problem, state, steps_left))
    }
}

/// QMDP's value of the set, `max_a mean_s Q_MDP(s, a)`: one action for all the states (they
/// share a history, so the agent cannot tell them apart now), full information after. At
/// most [`MdpUpper`]'s `mean_s max_a Q_MDP(s, a)`, and still an upper bound.
#[derive(Clone, Debug)]
pub struct QmdpUpper<A> {
    /// One state's bound is the MDP's; only sets differ.
    mdp: MdpUpper<A>,
}

impl<A> QmdpUpper<A> {
    pub fn new(values: Arc<MdpValue<A>>) -> Self {
        Self {
            mdp: MdpUpper::new(values),
        }
    }
}

impl<P: EnumerableStates> UpperBound<P> for QmdpUpper<P::Action> {
    fn upper(&self, problem: &P, state: &P::State, steps_left: usize) -> f64 {
        self.mdp.upper(problem, state, steps_left)
    }

    fn upper_mean(&self, problem: &P, states: &[P::State], steps_left: usize) -> f64 {
        if steps_left == 0 {
            return 0.0;
        }
        let trivial = TrivialUpper.upper(problem, &states[0], steps_left);
        let mut legal = Vec::new();
        problem.legal_actions(&states[0], &mut legal);
        let idx = states.iter().map(|s| problem.state_index(s));
        let (sums, all_indexed) =
            self.mdp
                .values
                .action_sums(idx, &legal, RowValue::Q, f64::INFINITY);
        if !all_indexed {
            return trivial;
        }
        let best = sums.into_iter().fold(f64::NEG_INFINITY, f64::max);
        (best / states.len().max(1) as f64).min(trivial)
    }
}
