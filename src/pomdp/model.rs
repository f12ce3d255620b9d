//! The problem: a generative POMDP model.

use crate::pomdp::reward::Reward;
use crate::rng::SimRng;
use std::fmt::Debug;
use std::hash::Hash;

/// One sampled transition `(s', o, r) ~ G(s, a)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Step<S, O> {
    pub next_state: S,
    pub observation: O,
    pub reward: Reward,
    /// The episode ends after this step; `next_state` is then not planned from.
    pub terminal: bool,
}

/// A POMDP given as a generative model (a simulator), as in POMDPs.jl's generative interface.
///
/// Only `initial_state`, `step`, `legal_actions`, `discount` and `reward_range` are required.
/// All randomness must come from the `rng` argument: the same seed then gives the same run.
pub trait Pomdp {
    type State: Clone + Debug;
    type Action: Clone + Eq + Debug;
    /// Observations are matched by equality (tree branching, rejection filtering) and hashed
    /// for lookup only; their hash never reaches an output.
    type Observation: Clone + Eq + Hash + Debug;

    /// A state drawn from the initial belief `b0`.
    fn initial_state(&self, rng: &mut SimRng) -> Self::State;

    /// Samples `(s', o, r)` given `s` and `a`.
    fn step(
        &self,
        state: &Self::State,
        action: &Self::Action,
        rng: &mut SimRng,
    ) -> Step<Self::State, Self::Observation>;

    /// Appends the legal actions in `state` to `out` (the caller clears it first).
    ///
    /// Hazard: planners ask this of one representative particle per belief node, so legal
    /// actions must depend only on what the agent can know (the observable part of the state);
    /// otherwise other particles may be given actions that are illegal for them.
    fn legal_actions(&self, state: &Self::State, out: &mut Vec<Self::Action>);

    /// The discount factor γ, in (0, 1].
    fn discount(&self) -> f64;

    /// Smallest and largest one-step total reward. Used to pick the UCB exploration constant
    /// automatically (`c = max − min`) and nothing else; a loose bound only slows learning.
    fn reward_range(&self) -> (f64, f64);

    /// Names of the reward components, in the order of [`Reward::components`].
    fn reward_component_names(&self) -> &[&'static str] {
        &["reward"]
    }

    /// `Z(o | s, a, s')` (a density is fine), if the problem can compute it. With it the
    /// particle filter and PFT-DPW weight particles; without it they fall back to rejection
    /// (matching the sampled observation), which degrades with large observation spaces.
    fn observation_likelihood(
        &self,
        _state: &Self::State,
        _action: &Self::Action,
        _next_state: &Self::State,
        _observation: &Self::Observation,
    ) -> Option<f64> {
        None
    }
}

/// Number of reward components of a problem, clamped to `1..=MAX_REWARD_COMPONENTS`.
pub(crate) fn component_count<P: Pomdp + ?Sized>(p: &P) -> usize {
    p.reward_component_names()
        .len()
        .clamp(1, crate::pomdp::MAX_REWARD_COMPONENTS)
}
