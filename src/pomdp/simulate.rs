//! Running episodes: the real world, a particle filter and a policy, with a recorded history.

use crate::pomdp::belief::{ParticleFilter, Reinvigoration, WeightedParticles};
use crate::pomdp::diagnostics::Diagnostics;
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::{Pomdp, component_count};
use crate::pomdp::policy::Policy;
use crate::pomdp::reward::{BeliefReward, Reward};
use crate::rng::SimRng;
use serde::Serialize;
use std::sync::Arc;

/// What the agent believed when it acted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BeliefSummary {
    pub particles: usize,
    pub ess: f64,
    /// The update that produced this belief had to reinvigorate (see
    /// [`crate::pomdp::UpdateReport`]); `false` for the initial belief.
    pub reinvigorated: bool,
    /// User features of the belief (see [`Simulator::belief_features`]); empty by default.
    pub features: Vec<f64>,
}

/// One step of an episode. Serialisable when the problem's types are.
#[derive(Clone, Debug, Serialize)]
#[serde(bound(serialize = "S: Serialize, A: Serialize + std::fmt::Debug, O: Serialize"))]
pub struct HistoryStep<S, A, O> {
    /// The true state the action was taken in.
    pub state: S,
    pub action: A,
    pub observation: O,
    /// Reward components, belief reward included.
    pub reward: Reward,
    pub belief: BeliefSummary,
    pub diagnostics: Option<Diagnostics<A>>,
}

/// A recorded episode.
#[derive(Clone, Debug, Serialize)]
#[serde(bound(serialize = "S: Serialize, A: Serialize + std::fmt::Debug, O: Serialize"))]
pub struct History<S, A, O> {
    pub steps: Vec<HistoryStep<S, A, O>>,
    pub final_state: S,
    pub terminated: bool,
    pub discounted_return: f64,
    pub undiscounted_return: f64,
    /// Discounted return per reward component (sums to `discounted_return`).
    pub discounted_components: Vec<f64>,
}

impl<S, A: Clone, O> History<S, A, O> {
    /// The actions taken, for a [`crate::pomdp::PlaybackPolicy`].
    pub fn actions(&self) -> Vec<A> {
        self.steps.iter().map(|s| s.action.clone()).collect()
    }
}

/// Type of a user function summarising a belief into numbers for the history.
pub type BeliefFeatures<S> = Arc<dyn Fn(&WeightedParticles<S>) -> Vec<f64>>;

/// A user function building the agent's first belief from the true start state (for
/// problems where part of the start is observed, e.g. the robot's cell in Tag) and the
/// filter's particle count.
pub type InitialBelief<S> =
    Arc<dyn Fn(&S, usize, &mut SimRng) -> WeightedParticles<S> + Send + Sync>;

/// Runs episodes. The seed is split into independent streams (world, agent, filter) with
/// [`SimRng::fork`], so changing the planner's draws never changes the world's.
pub struct Simulator<P: Pomdp> {
    pub max_steps: usize,
    pub filter: ParticleFilter,
    /// Keep planner diagnostics in the history (costs memory).
    pub record_diagnostics: bool,
    pub belief_reward: Option<Arc<dyn BeliefReward<P::State, P::Action>>>,
    pub belief_features: Option<BeliefFeatures<P::State>>,
    /// The agent's first belief given the true start state. `None`: `n_particles` draws
    /// from `initial_state` (the start state is then not observed at all).
    pub initial_belief: Option<InitialBelief<P::State>>,
    /// How the filter recovers from depletion ([`Reinvigoration::Prior`] by default).
    /// How often it had to is in each step's [`BeliefSummary::reinvigorated`].
    pub reinvigoration: Reinvigoration<P>,
}

impl<P: Pomdp> Simulator<P> {
    pub fn new(max_steps: usize, filter: ParticleFilter) -> Self {
        Self {
            max_steps,
            filter,
            record_diagnostics: false,
            belief_reward: None,
            belief_features: None,
            initial_belief: None,
            reinvigoration: Reinvigoration::Prior,
        }
    }

    /// The agent's first belief from the true start state (see [`Self::initial_belief`]).
    pub fn with_initial_belief(mut self, f: InitialBelief<P::State>) -> Self {
        self.initial_belief = Some(f);
        self
    }

    /// How the filter recovers from depletion (see [`Self::reinvigoration`]).
    pub fn with_reinvigoration(mut self, r: Reinvigoration<P>) -> Self {
        self.reinvigoration = r;
        self
    }

    /// Counts a belief reward in the realised reward (exact on the filter's belief).
    pub fn with_belief_reward(mut self, br: Arc<dyn BeliefReward<P::State, P::Action>>) -> Self {
        self.belief_reward = Some(br);
        self
    }

    fn summary(&self, b: &WeightedParticles<P::State>, reinvigorated: bool) -> BeliefSummary {
        BeliefSummary {
            particles: b.len(),
            ess: b.ess(),
            reinvigorated,
            features: self
                .belief_features
                .as_ref()
                .map(|f| f(b))
                .unwrap_or_default(),
        }
    }

    /// One episode from a fresh initial state and belief; calls `policy.reset()` first.
    /// Runs until a terminal step or `max_steps`.
    ///
    /// Errors if the policy does (e.g. no legal action, playback exhausted); the filter
    /// never errors on depletion (it reinvigorates and the step's summary says so).
    #[allow(clippy::type_complexity)]
    pub fn run_episode(
        &self,
        problem: &P,
        policy: &mut dyn Policy<P>,
        rng: &mut SimRng,
    ) -> Result<History<P::State, P::Action, P::Observation>, PomdpError> {
        let mut world = rng.fork(1);
        let mut agent = rng.fork(2);
        let mut filt = rng.fork(3);
        rng.next_u64();
        policy.reset();
        let gamma = problem.discount();
        let mut state = problem.initial_state(&mut world);
        let mut belief = match &self.initial_belief {
            Some(f) => f(&state, self.filter.n_particles.max(1), &mut filt),
            None => self.filter.initial_belief(problem, &mut filt),
        };
        let mut reinvigorated = false;
        let mut steps = Vec::new();
        let mut disc = 1.0;
        let (mut dret, mut uret) = (0.0, 0.0);
        let mut comps = Reward::zero(component_count(problem));
        let mut terminated = false;
        for _ in 0..self.max_steps {
            let summary = self.summary(&belief, reinvigorated);
            let decision = policy.decide(&belief, &mut agent)?;
            let st = problem.step(&state, &decision.action, &mut world);
            let mut reward = st.reward;
            if let Some(br) = &self.belief_reward {
                reward.add_scaled(&br.belief_reward(&belief, &decision.action), 1.0);
            }
            dret += disc * reward.total();
            uret += reward.total();
            comps.add_scaled(&reward, disc);
            disc *= gamma;
            policy.update(&decision.action, &st.observation);
            if !st.terminal {
                let (b, report) = self.filter.update_with(
                    problem,
                    &belief,
                    &decision.action,
                    &st.observation,
                    &self.reinvigoration,
                    &mut filt,
                )?;
                belief = b;
                reinvigorated = report.reinvigorated;
            }
            steps.push(HistoryStep {
                state: std::mem::replace(&mut state, st.next_state),
                action: decision.action,
                observation: st.observation,
                reward,
                belief: summary,
                diagnostics: if self.record_diagnostics {
                    decision.diagnostics
                } else {
                    None
                },
            });
            if st.terminal {
                terminated = true;
                break;
            }
        }
        Ok(History {
            steps,
            final_state: state,
            terminated,
            discounted_return: dret,
            undiscounted_return: uret,
            discounted_components: comps.components().to_vec(),
        })
    }
}

/// Mean and standard error of a sample (SE 0 for fewer than two values).
pub fn mean_and_se(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (0.0, 0.0);
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}
