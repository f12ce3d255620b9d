//! A generic belief-tracking leaf estimate: QMDP's value of the belief at the leaf.
//!
//! [`QmdpBeliefLeaf`] is what the library's `TigerRollout` (a net listen count) and
//! `RockSampleRollout` (rock probabilities) do by hand for their own problems, written once
//! for any problem with [`EnumerableStates`] and observation likelihoods
//! ([`Pomdp::observation_likelihood`](crate::pomdp::Pomdp::observation_likelihood)): it
//! keeps an exact belief over state indices along the simulated history and values a leaf at
//! `V_QMDP(b) = max_a Σ_s b(s) Q_MDP(s, a)`.
//!
//! * POMCP (`follows_tree`): the root belief is taken once per decision (`begin_search`),
//!   restarted at every simulation (`start`) and updated by Bayes' rule after every tree step
//!   (`observe`) with the MDP model's transitions and the problem's likelihood.
//! * PFT-DPW: `begin_search` hands it the leaf node's own particle belief, so no tracking is
//!   needed.
//!
//! Trade-offs against [`MdpLeaf`](super::mdp::MdpLeaf) (`V_MDP` of one sampled state):
//! `V_QMDP(b) ≤ E_b[V_MDP]`, so it is less optimistic and, above all, it sees the risk in an
//! uncertain leaf: at a 50/50 Tiger belief, opening a door is worth −45 now, where one
//! sampled state says +10 or −100. It still assumes the state becomes known after one step
//! (information is undervalued beyond the tree). Cost per tree step: the belief's support
//! times the successors per state (3 states in Tiger; up to 256 rock patterns in RS(7,8));
//! the support is capped at [`QmdpBeliefLeaf::max_support`] heaviest states.
//!
//! Fallbacks (each keeps the estimate defined, none is silent in effect): a state without
//! an index, a problem without likelihoods, or an observation the tracked belief cannot
//! explain (exactness fails only with a sampled model) all value the leaf at `V_MDP` of its
//! sampled state, as `MdpLeaf` does.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::planner::mdp::{EnumerableStates, MdpValue};
use crate::pomdp::planner::rollout::RolloutPolicy;
use crate::rng::SimRng;
use std::sync::Arc;

/// The leaf estimate of the module docs. Deterministic: it draws nothing.
#[derive(Clone, Debug)]
pub struct QmdpBeliefLeaf<P: EnumerableStates> {
    problem: P,
    values: Arc<MdpValue<P::Action>>,
    states: Arc<Vec<P::State>>,
    /// Keep at most this many states (the heaviest; ties by index) after each update.
    pub max_support: usize,
    root: Vec<(usize, f64)>,
    current: Vec<(usize, f64)>,
}

impl<P: EnumerableStates> QmdpBeliefLeaf<P> {
    /// The estimate for `problem` with its solved MDP (which keeps its model).
    pub fn new(problem: P, values: Arc<MdpValue<P::Action>>) -> Self {
        let states = Arc::new(problem.states());
        Self {
            problem,
            values,
            states,
            max_support: 1024,
            root: Vec::new(),
            current: Vec::new(),
        }
    }

    /// `V_QMDP` of the tracked belief, `None` if it is empty or no action is legal in all
    /// of its states.
    pub fn belief_value(&self) -> Option<f64> {
        let &(first, _) = self.current.first()?;
        let mass: f64 = self.current.iter().map(|(_, w)| w).sum();
        let mut best: Option<f64> = None;
        'actions: for (j, (a, _)) in self.values.actions_at(first).iter().enumerate() {
            let mut v = 0.0;
            for &(i, w) in &self.current {
                let acts = self.values.actions_at(i);
                let q = match acts.get(j) {
                    Some((b, q)) if b == a => *q,
                    _ => match acts.iter().find(|(b, _)| b == a) {
                        Some((_, q)) => *q,
                        None => continue 'actions,
                    },
                };
                v += w * q;
            }
            let v = v / mass;
            if best.is_none_or(|b| v > b) {
                best = Some(v);
            }
        }
        best
    }

    /// Bayes' rule on the tracked belief: `b'(s') ∝ Σ_s b(s) T(s'|s,a) Z(o|s,a,s')`.
    fn update(&mut self, action: &P::Action, observation: &P::Observation) {
        let mut next: Vec<(usize, f64)> = Vec::new();
        for &(i, w) in &self.current {
            let acts = self.values.actions_at(i);
            let Some(j) = acts.iter().position(|(b, _)| b == action) else {
                continue;
            };
            let Some(ts) = self.values.successors(i, j) else {
                continue;
            };
            for t in ts.iter().filter(|t| !t.terminal) {
                let (Some(s), Some(n)) = (self.states.get(i), self.states.get(t.next)) else {
                    continue;
                };
                let z = self
                    .problem
                    .observation_likelihood(s, action, n, observation)
                    .unwrap_or(0.0);
                let m = w * t.probability * z;
                if m > 0.0 && m.is_finite() {
                    next.push((t.next, m));
                }
            }
        }
        self.current = merge(next, self.max_support.max(1));
    }
}

/// Sums weights per index (result sorted by index), keeping the `cap` heaviest.
fn merge(mut v: Vec<(usize, f64)>, cap: usize) -> Vec<(usize, f64)> {
    v.sort_by_key(|(i, _)| *i);
    let mut out: Vec<(usize, f64)> = Vec::with_capacity(v.len());
    for (i, w) in v {
        match out.last_mut() {
            Some((j, m)) if *j == i => *m += w,
            _ => out.push((i, w)),
        }
    }
    if out.len() > cap {
        out.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        out.truncate(cap);
        out.sort_by_key(|(i, _)| *i);
    }
    out
}

impl<P: EnumerableStates> RolloutPolicy<P::State, P::Action, P::Observation> for QmdpBeliefLeaf<P> {
    fn begin_search(&mut self, belief: &WeightedParticles<P::State>) {
        let mut v = Vec::with_capacity(belief.len());
        for (s, w) in belief.iter() {
            match self.problem.state_index(s) {
                Some(i) if w > 0.0 => v.push((i, w)),
                Some(_) => {}
                None => {
                    v.clear();
                    break;
                }
            }
        }
        self.root = merge(v, self.max_support.max(1));
        self.current = self.root.clone();
    }

    fn follows_tree(&self) -> bool {
        true
    }

    fn start(&mut self, _state: &P::State) {
        self.current.clone_from(&self.root);
    }

    fn leaf_value(&mut self, state: &P::State, _depth: usize, _max_depth: usize) -> Option<f64> {
        Some(
            self.belief_value()
                .unwrap_or_else(|| self.values.value(&self.problem, state)),
        )
    }

    fn rollout_action(
        &mut self,
        _state: &P::State,
        legal: &[P::Action],
        rng: &mut SimRng,
    ) -> P::Action {
        legal[rng.below(legal.len())].clone()
    }

    fn observe(&mut self, action: &P::Action, observation: &P::Observation) {
        if !self.current.is_empty() {
            self.update(action, observation);
        }
    }
}
