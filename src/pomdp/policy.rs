//! Policies: anything that maps a belief to an action. Planners, playback and baselines alike.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::diagnostics::Diagnostics;
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::Pomdp;
use crate::rng::SimRng;

/// An action and, for planners, what the search saw.
#[derive(Clone, Debug, PartialEq)]
pub struct Decision<A> {
    pub action: A,
    pub diagnostics: Option<Diagnostics<A>>,
}

/// A planner or a fixed policy; the [`crate::pomdp::Simulator`] drives either.
pub trait Policy<P: Pomdp> {
    /// The action for `belief`. The caller owns the belief (its particle filter).
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError>;

    /// The action was taken and `observation` seen (planners reuse their tree here).
    fn update(&mut self, _action: &P::Action, _observation: &P::Observation) {}

    /// Forget everything carried between steps (start of an episode).
    fn reset(&mut self) {}

    /// A short name for logs and bench tables.
    fn name(&self) -> String;
}

/// Replays a recorded action sequence, ignoring beliefs.
#[derive(Clone, Debug)]
pub struct PlaybackPolicy<A> {
    actions: Vec<A>,
    next: usize,
}

impl<A> PlaybackPolicy<A> {
    pub fn new(actions: Vec<A>) -> Self {
        Self { actions, next: 0 }
    }

    /// Actions replayed so far.
    pub fn position(&self) -> usize {
        self.next
    }
}

impl<P: Pomdp> Policy<P> for PlaybackPolicy<P::Action> {
    /// Errors with [`PomdpError::PlaybackExhausted`] past the end of the recording.
    fn decide(
        &mut self,
        _belief: &WeightedParticles<P::State>,
        _rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let a = self
            .actions
            .get(self.next)
            .cloned()
            .ok_or(PomdpError::PlaybackExhausted { step: self.next })?;
        self.next += 1;
        Ok(Decision {
            action: a,
            diagnostics: None,
        })
    }

    fn reset(&mut self) {
        self.next = 0;
    }

    fn name(&self) -> String {
        "playback".into()
    }
}

/// Uniformly random legal action (legal actions of one particle drawn from the belief).
#[derive(Clone, Debug)]
pub struct RandomPolicy<P> {
    problem: P,
}

impl<P> RandomPolicy<P> {
    pub fn new(problem: P) -> Self {
        Self { problem }
    }
}

impl<P: Pomdp> Policy<P> for RandomPolicy<P> {
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let s = belief.sample(rng).ok_or(PomdpError::EmptyBelief)?;
        let mut legal = Vec::new();
        self.problem.legal_actions(s, &mut legal);
        if legal.is_empty() {
            return Err(PomdpError::NoLegalActions);
        }
        let a = legal.swap_remove(rng.below(legal.len()));
        Ok(Decision {
            action: a,
            diagnostics: None,
        })
    }

    fn name(&self) -> String {
        "random".into()
    }
}

/// A policy from a closure over the belief (for baselines in tests and benches).
pub struct FnPolicy<F> {
    name: String,
    f: F,
}

impl<F> FnPolicy<F> {
    pub fn new(name: impl Into<String>, f: F) -> Self {
        Self {
            name: name.into(),
            f,
        }
    }
}

impl<P, F> Policy<P> for FnPolicy<F>
where
    P: Pomdp,
    F: FnMut(&WeightedParticles<P::State>, &mut SimRng) -> Option<P::Action>,
{
    /// Errors with [`PomdpError::NoLegalActions`] when the closure returns `None`.
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let a = (self.f)(belief, rng).ok_or(PomdpError::NoLegalActions)?;
        Ok(Decision {
            action: a,
            diagnostics: None,
        })
    }

    fn name(&self) -> String {
        self.name.clone()
    }
}
