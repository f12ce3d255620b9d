//! Rollout policies: how a planner estimates the value of a leaf.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::model::Pomdp;
use crate::pomdp::reward::{BeliefReward, Reward};
use crate::rng::SimRng;

/// Picks actions past the tree's leaves.
///
/// Each rollout calls [`RolloutPolicy::start`] once, then alternates
/// [`RolloutPolicy::rollout_action`] and [`RolloutPolicy::observe`], so a rollout policy can
/// be a proper history-based policy (e.g. Silver & Veness's "preferred actions") that acts on
/// what it observed during the rollout. Hazard: `rollout_action` also sees the sampled full
/// state; a policy that uses its hidden parts values leaves as if the agent knew them
/// (optimistic leaves that undervalue information gathering).
///
/// Optional hooks (all neutral by default):
/// * [`RolloutPolicy::begin_search`]: sees the root belief once per decision, so a policy can
///   start from what the agent actually believes (e.g. Tiger's net listen count).
/// * [`RolloutPolicy::follows_tree`]: if `true`, POMCP calls `start` once per simulation at
///   the root and `observe` after every tree step too, so the policy's internal state at a
///   leaf (and in [`RolloutPolicy::prior`]) reflects the whole simulated history, not only
///   the rollout part.
/// * [`RolloutPolicy::prior`]: Silver & Veness's domain-knowledge priors: `(N_init, V_init)`
///   for a freshly expanded action node (POMCP; PFT-DPW with
///   [`PftDpwConfig::tree_priors`](crate::pomdp::planner::pft_dpw::PftDpwConfig::tree_priors)).
/// * [`RolloutPolicy::leaf_value`]: a value for the leaf instead of simulating the rollout
///   (both planners), e.g. the exact value of the rollout policy where it is known.
pub trait RolloutPolicy<S, A, O> {
    /// The planner is about to search from `belief` (once per decision).
    fn begin_search(&mut self, _belief: &WeightedParticles<S>) {}

    /// See the trait docs: `true` makes POMCP feed tree steps to `observe`.
    fn follows_tree(&self) -> bool {
        false
    }

    /// Prior visit count and value for `action` in a node just reached by a simulation in
    /// `state` (only its observable part should matter). `None`: no prior (0 visits).
    /// With [`RolloutPolicy::follows_tree`] the policy has observed the node's history.
    fn prior(&mut self, _state: &S, _action: &A) -> Option<(u32, f64)> {
        None
    }

    /// A rollout begins from `state` (the observable parts of which the agent knows).
    fn start(&mut self, _state: &S) {}

    /// The expected discounted return of the rollout from here (after `start`, or at a leaf
    /// of a tree the policy follows), to be used instead of simulating it. `None` (the
    /// default): simulate. `depth` is the leaf's depth, `max_depth` the simulation's.
    /// An exact value over the leaf's belief is a Rao–Blackwellised rollout: same mean,
    /// none of its noise. Booked on the first reward component.
    fn leaf_value(&mut self, _state: &S, _depth: usize, _max_depth: usize) -> Option<f64> {
        None
    }

    /// An action from `legal` (never empty) for `state`.
    fn rollout_action(&mut self, state: &S, legal: &[A], rng: &mut SimRng) -> A;

    /// The rollout took `action` and saw `observation`.
    fn observe(&mut self, _action: &A, _observation: &O) {}
}

/// Uniformly random legal actions (the default).
#[derive(Clone, Copy, Debug, Default)]
pub struct UniformRollout;

impl<S, A: Clone, O> RolloutPolicy<S, A, O> for UniformRollout {
    #[inline]
    fn rollout_action(&mut self, _state: &S, legal: &[A], rng: &mut SimRng) -> A {
        legal[rng.below(legal.len())].clone()
    }
}

/// Discounted return of a rollout from `state` at tree depth `depth` up to `max_depth`,
/// split by component. Stops at a terminal step or a state without legal actions.
/// `restart`: call `policy.start` first (false when the policy already follows the tree).
///
/// With `belief_reward`, the rollout is scored and steered by it too, so that belief
/// rewards count over the same horizon as the state rewards (not only inside the tree,
/// whose depth grows with the budget): each step it is evaluated on the one-particle belief
/// of the rollout's state for every legal action, the policy chooses among the actions
/// whose [`BeliefReward::steering_reward`] is highest (all of them when they tie, e.g. with
/// weight 0), and the chosen action's belief reward is added. Hazard: on one particle a belief reward that is not linear in the
/// belief (|E_b[f] − ŝ|) is judged as if the state were known; the rollout is then greedy in
/// it, which is what makes the leaf's value that of a policy following R, not a penalty
/// for whatever a random answer would say.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout<P: Pomdp, R: RolloutPolicy<P::State, P::Action, P::Observation> + ?Sized>(
    problem: &P,
    policy: &mut R,
    belief_reward: Option<&dyn BeliefReward<P::State, P::Action>>,
    state: &P::State,
    depth: usize,
    max_depth: usize,
    n_components: usize,
    buf: &mut Vec<P::Action>,
    rng: &mut SimRng,
    restart: bool,
) -> Reward {
    let mut ret = Reward::zero(n_components);
    if depth >= max_depth {
        return ret;
    }
    let gamma = problem.discount();
    let mut disc = 1.0;
    let mut s = state.clone();
    if restart {
        policy.start(&s);
    }
    if let Some(v) = policy.leaf_value(&s, depth, max_depth)
        && v.is_finite()
    {
        return ret.with(0, v);
    }
    let mut best: Vec<P::Action> = Vec::new();
    let mut candidates: Vec<P::Action> = Vec::new();
    let mut here = WeightedParticles::default();
    for _ in depth..max_depth {
        buf.clear();
        problem.legal_actions(&s, buf);
        if buf.is_empty() {
            break;
        }
        let a = match belief_reward {
            None => policy.rollout_action(&s, buf, rng),
            Some(br) => {
                here.set_single(s.clone());
                best.clear();
                let mut top = f64::NEG_INFINITY;
                for a in buf.iter() {
                    let t = br.steering_reward(&here, a).total();
                    if t > top + 1e-9 {
                        top = t;
                        best.clear();
                    }
                    if t >= top - 1e-9 {
                        best.push(a.clone());
                    }
                }
                candidates.clear();
                candidates.append(&mut best);
                let a = policy.rollout_action(&s, &candidates, rng);
                ret.add_scaled(&br.belief_reward(&here, &a), disc);
                a
            }
        };
        let st = problem.step(&s, &a, rng);
        ret.add_scaled(&st.reward, disc);
        if st.terminal {
            break;
        }
        policy.observe(&a, &st.observation);
        s = st.next_state;
        disc *= gamma;
    }
    ret
}
