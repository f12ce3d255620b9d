//! A point-based lower bound for problems whose states and observations can be listed:
//! α-vectors from Perseus (Spaan & Vlassis 2005, "Perseus: Randomized Point-based Value
//! Iteration for POMDPs", JAIR 24), computed once before planning.
//!
//! Each α-vector is the value, state by state, of a real conditional plan (take its action,
//! then on each observation follow one of the previous vectors' plans), so
//! `max_α Σ_s b(s) α(s)` is the value of a policy, a lower bound on the optimum at every
//! belief. The set starts from the best blind policies (one vector per action,
//! [`MdpValue::with_blind`]) and is improved by backups at beliefs met on random walks from
//! a start belief; each round keeps, for every collected belief, a vector at least as good
//! as before, so the bound never gets worse and rounds can stop at any point.
//!
//! Trade-offs against the other generic bounds of [`super::bounds`]:
//! * it values acting on observations (the blind bound does not), so on problems where
//!   sensing matters (Tag's search, Tiger's listening) it is much tighter;
//! * it costs time before the first decision (reported apart by the bench) and memory of
//!   `vectors × states`; a DESPOT node pays `vectors × distinct states` per new node;
//! * it needs the exact observation model ([`EnumerableObservations`]) and transitions
//!   (exact, or sampled by [`MdpValue::solve`]: then the bound is exact for the sampled model
//!   only);
//! * it is only as good as the beliefs the walks reach: beliefs far from them get the best
//!   vector for another belief (still a lower bound, just looser).
//!
//! Hazards: like the blind values the vectors are infinite-horizon (a planner with a short
//! depth limit is credited with rewards beyond it), and where an action is not legal in a
//! state its vector holds the worst case `r_min / (1 − γ)` there.
//!
//! With [`PerseusConfig::guided_trials`] the beliefs come (also) from upper-bound-guided
//! trials ([`super::point_based_trials`]), which reach the long sensing plans random walks
//! miss; such sets hold thousands of vectors and are indexed by state
//! ([`AlphaVectors::best_local`]).
//!
//! Determinism: the walks and the order of backups come from the `rng` given to
//! [`AlphaVectors::solve`]; ties go to the lower index. Budgets are counts (rounds, vectors),
//! never time.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::error::PomdpError;
use crate::pomdp::planner::bounds::{DefaultPolicy, chosen_or_random};
use crate::pomdp::planner::mdp::{EnumerableStates, MdpValue};
use crate::pomdp::planner::point_based_trials::{TrialBudget, guided_beliefs};
use crate::rng::SimRng;
use std::sync::Arc;

/// A problem whose observations can be listed, with exact likelihoods.
///
/// Hazard: [`Self::observations`] must hold every observation `step` can give, and
/// [`crate::pomdp::Pomdp::observation_likelihood`] must return `Some` for them; the model
/// builder normalises the likelihoods per transition and reports a transition that no listed
/// observation explains.
pub trait EnumerableObservations: EnumerableStates {
    /// Every observation, in a fixed order.
    fn observations(&self) -> Vec<Self::Observation>;
}

/// Budgets of [`AlphaVectors::solve`] (all counts: the result is a function of the seed).
#[derive(Clone, Debug, PartialEq)]
pub struct PerseusConfig {
    /// Beliefs to collect by random walks.
    pub beliefs: usize,
    /// Steps of one walk before it restarts from the start belief.
    pub walk_steps: usize,
    /// Rounds of backups at most (each round improves every collected belief or stops).
    pub max_rounds: usize,
    /// Stop adding vectors past this many (the bound stays valid, it just stops improving).
    pub max_vectors: usize,
    /// A round whose largest gain at a collected belief is below this ends the solve.
    pub tolerance: f64,
    /// Upper-bound-guided trials (HSVI-style, [`super::point_based_trials`]) run after the
    /// walks; the beliefs they meet join the walks' for the rounds. 0: walks only.
    pub guided_trials: usize,
    /// Steps of one guided trial at most.
    pub trial_depth: usize,
    /// The gap between the bounds the trials aim for at the start belief; they stop early
    /// once it is reached.
    pub trial_gap: f64,
}

impl Default for PerseusConfig {
    fn default() -> Self {
        Self {
            beliefs: 1000,
            walk_steps: 20,
            max_rounds: 500,
            max_vectors: 400,
            tolerance: 1e-3,
            guided_trials: 0,
            trial_depth: 100,
            trial_gap: 0.1,
        }
    }
}

/// One `(s, a)`'s outcomes: next state, observation (`u32::MAX` after a terminal step) and
/// joint probability `T(s'|s,a)·Z(o|s,a,s')`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Outcome {
    pub(super) next: u32,
    pub(super) obs: u32,
    pub(super) p: f64,
    pub(super) terminal: bool,
}

/// The flat model: per `(state, action)` slot its expected reward and its outcome range.
pub(super) struct ObservationModel {
    pub(super) n_states: usize,
    pub(super) n_actions: usize,
    /// Per slot `s * n_actions + a`: `None` where `a` is not legal in `s`.
    slots: Vec<Option<(f64, u32, u32)>>,
    outcomes: Vec<Outcome>,
}

impl ObservationModel {
    fn build<P: EnumerableObservations>(
        problem: &P,
        mdp: &MdpValue<P::Action>,
        actions: &[P::Action],
    ) -> Result<Self, PomdpError> {
        let states = problem.states();
        let observations = problem.observations();
        let (n_states, n_actions) = (states.len(), actions.len());
        let mut slots = vec![None; n_states * n_actions];
        let mut outcomes = Vec::new();
        let mut joint = Vec::new();
        for (i, s) in states.iter().enumerate() {
            for (j, (a, _)) in mdp.actions_at(i).iter().enumerate() {
                let ts = mdp.successors(i, j).ok_or_else(|| {
                    PomdpError::InvalidConfig(
                        "point-based bound: MDP values without a model".into(),
                    )
                })?;
                let start = outcomes.len() as u32;
                let mut reward = 0.0;
                for t in ts {
                    reward += t.probability * t.reward;
                    if t.terminal {
                        outcomes.push(Outcome {
                            next: t.next as u32,
                            obs: u32::MAX,
                            p: t.probability,
                            terminal: true,
                        });
                        continue;
                    }
                    let next = states.get(t.next).ok_or_else(|| {
                        PomdpError::InvalidConfig(format!(
                            "point-based bound: state {i} leads to unknown state {}",
                            t.next
                        ))
                    })?;
                    joint.clear();
                    for (k, o) in observations.iter().enumerate() {
                        let z = problem.observation_likelihood(s, a, next, o).unwrap_or(0.0);
                        if z > 0.0 && z.is_finite() {
                            joint.push((k as u32, z));
                        }
                    }
                    let total: f64 = joint.iter().map(|(_, z)| z).sum();
                    if !(total > 0.0) {
                        return Err(PomdpError::InvalidConfig(format!(
                            "point-based bound: no listed observation explains state {i} → {} under {a:?} \
                             (list it in EnumerableObservations::observations and give its likelihood)",
                            t.next
                        )));
                    }
                    for &(k, z) in &joint {
                        let p = t.probability * z / total;
                        outcomes.push(Outcome {
                            next: t.next as u32,
                            obs: k,
                            p,
                            terminal: false,
                        });
                    }
                }
                let a_idx = actions.iter().position(|b| b == a).unwrap_or(0);
                slots[i * n_actions + a_idx] = Some((reward, start, outcomes.len() as u32));
            }
        }
        Ok(Self {
            n_states,
            n_actions,
            slots,
            outcomes,
        })
    }

    pub(super) fn slot(&self, s: usize, a: usize) -> Option<(f64, &[Outcome])> {
        let (r, lo, hi) = (*self.slots.get(s * self.n_actions + a)?)?;
        Some((r, &self.outcomes[lo as usize..hi as usize]))
    }
}

/// A sparse belief: `(state index, probability)`, sorted by index.
pub(super) type Belief = Vec<(u32, f64)>;

/// One step of a conditional plan: take `action`, then on observation `o` continue with
/// the node `choices[o]` (sorted by observation), or with `fallback` for one not listed.
#[derive(Clone, Debug, PartialEq)]
struct PlanNode {
    action: u32,
    choices: Vec<(u32, u32)>,
    fallback: u32,
}

/// The α-vectors of a point-based lower bound (see the module docs).
#[derive(Clone, Debug)]
pub struct AlphaVectors<A> {
    n_states: usize,
    /// Vector `k` is `data[k * n_states..(k + 1) * n_states]`.
    data: Vec<f64>,
    /// Vector `k`'s plan starts with `action_list[first[k]]`.
    first: Vec<u32>,
    /// Every action legal somewhere, in first-seen order over the states.
    action_list: Vec<A>,
    /// Vector `k` is the value of the plan that starts at node `plan_of[k]` of `plans`.
    plan_of: Vec<u32>,
    /// Every plan node made (kept so that the plans can be run, see [`Self::plan_action`]).
    plans: Vec<PlanNode>,
    /// Per state index, the vectors [`Self::node_value`] and the backups weigh at beliefs
    /// whose most common state it is (sorted; empty: all of them); only sets made with
    /// guided trials have it, see [`Self::best_local`].
    by_state: Vec<Vec<u32>>,
    /// Rounds of backups run, and backups done.
    pub rounds: usize,
    pub backups: usize,
    /// Beliefs the walks collected.
    pub beliefs: usize,
    /// The bound at the start belief: the value of the best plan found for it.
    pub start_value: f64,
    /// The guided trials' upper bound at the start belief (`None` without trials), and its
    /// number of points.
    pub upper_start: Option<f64>,
    pub upper_points: usize,
}

impl<A: Clone + Eq + std::fmt::Debug> AlphaVectors<A> {
    /// Runs Perseus on `problem` from the start belief `start` (see the module docs).
    /// `mdp` gives the transitions and the blind values the set starts from (solve it with
    /// [`MdpValue::with_blind`]).
    ///
    /// Errors: a start belief without mass, a state the problem cannot index, or an
    /// observation model that does not explain a transition (the message says which).
    pub fn solve<P>(
        problem: &P,
        mdp: &MdpValue<A>,
        start: &WeightedParticles<P::State>,
        config: &PerseusConfig,
        rng: &mut SimRng,
    ) -> Result<Self, PomdpError>
    where
        P: EnumerableObservations<Action = A>,
    {
        let actions = all_actions(mdp, problem.states().len());
        let model = ObservationModel::build(problem, mdp, &actions)?;
        let b0 = start_belief(problem, start, model.n_states)?;
        let mut set = Self::blind(mdp, &model, &actions, problem);
        let mut beliefs = collect_beliefs(&model, &b0, config, rng);
        let limits = (
            problem.discount(),
            worst_value(problem),
            config.max_vectors.max(1),
        );
        if config.guided_trials > 0 {
            let corner = (0..model.n_states).map(|i| mdp.value_at(i)).collect();
            let budget = TrialBudget {
                trials: config.guided_trials,
                depth: config.trial_depth.max(1),
                gap: config.trial_gap,
            };
            let (met, upper, points) =
                guided_beliefs(&mut set, &model, &b0, corner, budget, (limits.0, limits.1));
            beliefs.extend(met);
            (set.upper_start, set.upper_points) = (Some(upper), points);
        }
        set.beliefs = beliefs.len();
        if config.max_rounds > 0 {
            // Rounds replace the vectors (their indices change): they weigh all of them.
            set.by_state.clear();
        }
        let mut values: Vec<f64> = beliefs.iter().map(|b| set.best_weighted(b).0).collect();
        // Perseus rounds while they gain; a full round to confirm convergence.
        let mut full = false;
        for _ in 0..config.max_rounds {
            let (layer, gain) = set.round(&model, &beliefs, &mut values, limits, full, rng);
            (set.data, set.first, set.plan_of) = layer;
            set.rounds += 1;
            if gain >= config.tolerance {
                full = false;
            } else if full {
                break;
            } else {
                full = true;
            }
        }
        set.start_value = set.best_weighted(&b0).0;
        if config.guided_trials > 0 && set.by_state.is_empty() {
            // Guided sets are large: index them again after the rounds (see `best_local`).
            set.keep_best_at(&beliefs);
        }
        Ok(set)
    }

    /// The best blind policies: one vector per action, the worst case where it is not legal.
    fn blind<P: EnumerableStates<Action = A>>(
        mdp: &MdpValue<A>,
        model: &ObservationModel,
        actions: &[A],
        problem: &P,
    ) -> Self {
        let worst = worst_value(problem);
        let mut data = Vec::with_capacity(actions.len() * model.n_states);
        for a in actions {
            data.extend((0..model.n_states).map(|i| mdp.blind_at(i, a).unwrap_or(worst)));
        }
        Self {
            n_states: model.n_states,
            data,
            first: (0..actions.len() as u32).collect(),
            action_list: actions.to_vec(),
            plan_of: (0..actions.len() as u32).collect(),
            plans: (0..actions.len() as u32)
                .map(|a| PlanNode {
                    action: a,
                    choices: Vec::new(),
                    fallback: a,
                })
                .collect(),
            rounds: 0,
            backups: 0,
            beliefs: 0,
            start_value: f64::NEG_INFINITY,
            upper_start: None,
            upper_points: 0,
            by_state: Vec::new(),
        }
    }

    /// Backs up at `b` and adds the new vector if it raises the bound there (as weighed by
    /// [`Self::best_local`]); the index files it under every state of `b`.
    pub(super) fn improve_at(
        &mut self,
        model: &ObservationModel,
        b: &Belief,
        gamma: f64,
        worst: f64,
    ) {
        let (alpha, plan) = self.backup(model, b, gamma, worst);
        self.backups += 1;
        if dot(b, &alpha) <= self.best_local(b).0 + 1e-9 {
            return;
        }
        let k = self.len() as u32;
        self.data.extend_from_slice(&alpha);
        self.first.push(plan.action);
        self.plan_of.push(self.plans.len() as u32);
        self.plans.push(plan);
        if !self.by_state.is_empty() {
            // `k` is the largest index: pushing keeps every list sorted.
            b.iter()
                .for_each(|&(s, _)| self.by_state[s as usize].push(k));
        }
    }

    /// The blind vectors: those whose plan is one of the first (blind) plan nodes.
    fn blind_ids(&self) -> Vec<u32> {
        let blind = self.action_list.len() as u32;
        (0..self.len() as u32)
            .filter(|&k| self.plan_of[k as usize] < blind)
            .collect()
    }

    /// Keeps the blind vectors and, for every one of `beliefs`, its best vector by
    /// [`Self::best_local`] (global without an index), and indexes them by state (see
    /// [`Self::best_local`]); the plans stay, so every kept vector's plan still runs.
    pub(super) fn keep_best_at(&mut self, beliefs: &[Belief]) {
        let best: Vec<usize> = beliefs.iter().map(|b| self.best_local(b).1).collect();
        let mut keep = vec![false; self.len()];
        self.blind_ids()
            .iter()
            .for_each(|&k| keep[k as usize] = true);
        best.iter().for_each(|&k| keep[k] = true);
        let mut renumber = vec![u32::MAX; self.len()];
        let mut data = Vec::with_capacity(self.data.len());
        let (mut first, mut plan_of) = (Vec::new(), Vec::new());
        for (k, _) in keep.iter().enumerate().filter(|(_, x)| **x) {
            renumber[k] = first.len() as u32;
            data.extend_from_slice(self.vector(k));
            first.push(self.first[k]);
            plan_of.push(self.plan_of[k]);
        }
        (self.data, self.first, self.plan_of) = (data, first, plan_of);
        let mut by_state = vec![self.blind_ids(); self.n_states];
        for (b, &k) in beliefs.iter().zip(&best) {
            b.iter()
                .for_each(|&(s, _)| by_state[s as usize].push(renumber[k]));
        }
        for list in &mut by_state {
            list.sort_unstable();
            list.dedup();
        }
        self.by_state = by_state;
    }

    /// Starts the index by state with the blind vectors only (see [`Self::best_local`]).
    pub(super) fn start_index(&mut self) {
        self.by_state = vec![self.blind_ids(); self.n_states];
    }

    /// The vectors to weigh at `points`: those indexed under its most common state (first
    /// of equals), `None` for all of them (no index, or none under that state).
    fn candidates(&self, points: &[(u32, f64)]) -> Option<&[u32]> {
        points
            .iter()
            .fold(None, |m: Option<(u32, f64)>, &(s, w)| match m {
                Some((_, mw)) if mw >= w => m,
                _ => Some((s, w)),
            })
            .and_then(|(s, _)| self.by_state.get(s as usize))
            .filter(|list| !list.is_empty())
            .map(|list| list.as_slice())
    }

    /// Like [`Self::best_weighted`], over the vectors indexed under the most common state
    /// of `points` only: the blind vectors and the best vector at every collected belief
    /// that holds the state. A plan made for beliefs far from `points` seldom wins there,
    /// and the maximum over fewer real plans is still a lower bound (just possibly looser).
    /// Without the index every vector costs `distinct states` per DESPOT node and
    /// `actions × observations × support` per backup, which with the thousands of vectors
    /// of guided trials is several times the 0.1 s budget on RockSample.
    pub fn best_local(&self, points: &[(u32, f64)]) -> (f64, usize) {
        let Some(list) = self.candidates(points) else {
            return self.best_weighted(points);
        };
        let mut best = (f64::NEG_INFINITY, 0);
        for &k in list {
            let x = dot(points, self.vector(k as usize));
            if x > best.0 {
                best = (x, k as usize);
            }
        }
        best
    }

    /// Number of vectors.
    pub fn len(&self) -> usize {
        self.first.len()
    }

    pub fn is_empty(&self) -> bool {
        self.first.is_empty()
    }

    fn vector(&self, k: usize) -> &[f64] {
        &self.data[k * self.n_states..(k + 1) * self.n_states]
    }

    /// The first action of vector `k`'s plan.
    pub fn action(&self, k: usize) -> Option<&A> {
        self.action_list.get(*self.first.get(k)? as usize)
    }

    /// The plan node of the best vector at the `(state index, weight)` pairs: run it with
    /// [`Self::plan_action`] and [`Self::plan_next`]; its expected return from that belief is
    /// the bound (this is what makes the bound the value of a real policy).
    pub fn best_plan(&self, points: &[(u32, f64)]) -> Option<u32> {
        (!self.is_empty()).then(|| self.plan_of[self.best_weighted(points).1])
    }

    /// The action plan node `node` takes.
    pub fn plan_action(&self, node: u32) -> Option<&A> {
        let n = self.plans.get(node as usize)?;
        self.action_list.get(n.action as usize)
    }

    /// The node that follows `node` on the observation of index `observation` (its position
    /// in [`EnumerableObservations::observations`]).
    pub fn plan_next(&self, node: u32, observation: u32) -> Option<u32> {
        let n = self.plans.get(node as usize)?;
        Some(
            n.choices
                .binary_search_by_key(&observation, |c| c.0)
                .map_or(n.fallback, |i| n.choices[i].1),
        )
    }

    /// `(max_k Σ w·α_k(s), argmax k)` over `(state index, weight)` pairs (first of equals).
    pub fn best_weighted(&self, points: &[(u32, f64)]) -> (f64, usize) {
        let mut best = (f64::NEG_INFINITY, 0);
        for k in 0..self.len() {
            let x = dot(points, self.vector(k));
            if x > best.0 {
                best = (x, k);
            }
        }
        best
    }

    /// The bound at the equally likely `states` (a DESPOT node's scenarios): the best mean
    /// over them of a vector whose plan starts with an action of `legal`, and that action's
    /// index in `legal`. `None` if a state has no index or no such vector exists.
    pub fn node_value<P: EnumerableStates<Action = A>>(
        &self,
        problem: &P,
        states: &[P::State],
        legal: &[A],
        scratch: &mut Vec<u32>,
    ) -> Option<(f64, usize)> {
        scratch.clear();
        for s in states {
            let i = problem.state_index(s).filter(|&i| i < self.n_states)?;
            scratch.push(i as u32);
        }
        // Equal states summed once: a node's scenarios share few distinct states.
        scratch.sort_unstable();
        let w = 1.0 / states.len().max(1) as f64;
        let points: Vec<(u32, f64)> = scratch
            .chunk_by(|a, b| a == b)
            .map(|run| (run[0], run.len() as f64 * w))
            .collect();
        let position: Vec<Option<usize>> = self
            .action_list
            .iter()
            .map(|a| legal.iter().position(|b| b == a))
            .collect();
        let common = self.candidates(&points);
        let n = common.map_or(self.len(), |list| list.len());
        let mut best: Option<(f64, usize)> = None;
        for i in 0..n {
            let k = common.map_or(i, |list| list[i] as usize);
            let Some(j) = position[self.first[k] as usize] else {
                continue;
            };
            let x = dot(&points, self.vector(k));
            if best.is_none_or(|(b, _)| x > b) {
                best = Some((x, j));
            }
        }
        best
    }

    /// One round: new vectors (and their first actions) at least as good as the current set
    /// at every collected belief, and the largest gain at one; `values` is updated to the new
    /// set's values. A Perseus round (`full` false) backs up beliefs in random order until
    /// every belief is at least as well off, so one lucky backup can end it; a full round
    /// backs up every belief and keeps the vectors that gain somewhere, which is what tells
    /// convergence from such a stall (on the 3-door Tiger, listening forever is one).
    fn round(
        &mut self,
        model: &ObservationModel,
        beliefs: &[Belief],
        values: &mut [f64],
        limits: (f64, f64, usize),
        full: bool,
        rng: &mut SimRng,
    ) -> (Layer, f64) {
        let (gamma, worst, max_vectors) = limits;
        let (mut data, mut first, mut plan_of) = (Vec::new(), Vec::new(), Vec::new());
        let mut new_values = vec![f64::NEG_INFINITY; beliefs.len()];
        let mut todo: Vec<usize> = (0..beliefs.len()).rev().collect();
        let mut kept_old: Vec<usize> = Vec::new();
        while !todo.is_empty() {
            let pick = if full {
                todo.pop().unwrap_or(0)
            } else {
                todo[rng.below(todo.len())]
            };
            let b = &beliefs[pick];
            let (alpha, plan) = self.backup(model, b, gamma, worst);
            self.backups += 1;
            // Compared by the same sum as `values`, so a vector that is kept always removes
            // its belief from `todo` (no loop on rounding).
            let x = dot(b, &alpha);
            let room = first.len() < max_vectors;
            let mut added = false;
            if room && x >= values[pick] && (!full || x > values[pick].max(new_values[pick])) {
                data.extend_from_slice(&alpha);
                first.push(plan.action);
                plan_of.push(self.plans.len() as u32);
                self.plans.push(plan);
                added = true;
            } else if new_values[pick] < values[pick] {
                // No gain here (or no room): keep the old best vector for this belief.
                let k = self.best_weighted(b).1;
                if !kept_old.contains(&k) {
                    kept_old.push(k);
                    data.extend_from_slice(self.vector(k));
                    first.push(self.first[k]);
                    plan_of.push(self.plan_of[k]);
                    added = true;
                }
            }
            if added {
                let last = &data[data.len() - self.n_states..];
                for (i, b) in beliefs.iter().enumerate() {
                    new_values[i] = new_values[i].max(dot(b, last));
                }
            }
            if !full {
                todo.retain(|&i| new_values[i] < values[i]);
            }
        }
        let gain = new_values
            .iter()
            .zip(values.iter())
            .map(|(n, o)| n - o)
            .fold(0.0, f64::max);
        values.copy_from_slice(&new_values);
        ((data, first, plan_of), gain)
    }

    /// The point-based backup at `b`: the best action's new vector and its plan (the current
    /// best vector and its plan if no action is legal in all of `b`'s states).
    fn backup(
        &self,
        model: &ObservationModel,
        b: &Belief,
        gamma: f64,
        worst: f64,
    ) -> (Vec<f64>, PlanNode) {
        let fallback = self.best_local(b).1;
        let mut best: Option<(f64, usize, Choices)> = None;
        let mut tau: Vec<(u32, u32, f64)> = Vec::new();
        for a in 0..model.n_actions {
            // τ_o(s') = Σ_s b(s) T·Z, grouped by observation.
            tau.clear();
            let mut reward = 0.0;
            let mut legal = true;
            for &(s, w) in b {
                let Some((r, outs)) = model.slot(s as usize, a) else {
                    legal = false;
                    break;
                };
                reward += w * r;
                tau.extend(
                    outs.iter()
                        .filter(|o| !o.terminal)
                        .map(|o| (o.obs, o.next, w * o.p)),
                );
            }
            if !legal {
                continue;
            }
            tau.sort_unstable_by_key(|t| (t.0, t.1));
            let mut value = reward;
            let mut choice: Vec<(u32, usize)> = Vec::new();
            for group in tau.chunk_by(|x, y| x.0 == y.0) {
                let points: Vec<(u32, f64)> = group.iter().map(|t| (t.1, t.2)).collect();
                let (v, k) = self.best_local(&points);
                value += gamma * v;
                choice.push((group[0].0, k));
            }
            if best.as_ref().is_none_or(|(bv, _, _)| value > *bv) {
                best = Some((value, a, choice));
            }
        }
        let Some((_, a, choice)) = best else {
            let node = self.plans[self.plan_of[fallback] as usize].clone();
            return (self.vector(fallback).to_vec(), node);
        };
        let alpha = self.plan_vector(model, a, &choice, fallback, gamma, worst);
        let node = PlanNode {
            action: a as u32,
            choices: choice.iter().map(|&(o, k)| (o, self.plan_of[k])).collect(),
            fallback: self.plan_of[fallback],
        };
        (alpha, node)
    }

    /// The value, state by state, of "take `a`, then on observation `o` follow the plan of
    /// vector `choice[o]`" (vector `fallback` for observations not in `choice`).
    fn plan_vector(
        &self,
        model: &ObservationModel,
        a: usize,
        choice: &[(u32, usize)],
        fallback: usize,
        gamma: f64,
        worst: f64,
    ) -> Vec<f64> {
        (0..model.n_states)
            .map(|s| {
                let Some((r, outs)) = model.slot(s, a) else {
                    return worst;
                };
                let future: f64 = outs
                    .iter()
                    .filter(|o| !o.terminal)
                    .map(|o| {
                        let k = choice
                            .binary_search_by_key(&o.obs, |c| c.0)
                            .map_or(fallback, |i| choice[i].1);
                        o.p * self.vector(k)[o.next as usize]
                    })
                    .sum();
                r + gamma * future
            })
            .collect()
    }
}

/// A backup's choice per observation: `(observation, vector to follow)`, sorted.
type Choices = Vec<(u32, usize)>;

/// A round's vectors (flat), their first actions and their plan nodes.
type Layer = (Vec<f64>, Vec<u32>, Vec<u32>);

/// `Σ w·α(s)` over `(state index, weight)` pairs, in their order.
#[inline]
pub(super) fn dot(points: &[(u32, f64)], alpha: &[f64]) -> f64 {
    points.iter().map(|&(s, w)| w * alpha[s as usize]).sum()
}

/// Every action legal somewhere, in first-seen order over the states.
fn all_actions<A: Clone + Eq>(mdp: &MdpValue<A>, n: usize) -> Vec<A> {
    let mut all: Vec<A> = Vec::new();
    for i in 0..n {
        for (a, _) in mdp.actions_at(i) {
            if !all.contains(a) {
                all.push(a.clone());
            }
        }
    }
    all
}

/// `r_min / (1 − γ)` (`r_min · 1000` for γ = 1): no plan does worse.
fn worst_value<P: crate::pomdp::Pomdp>(problem: &P) -> f64 {
    let (rmin, _) = problem.reward_range();
    let g = problem.discount();
    if g >= 1.0 {
        rmin.min(0.0) * 1000.0
    } else {
        rmin.min(0.0) / (1.0 - g)
    }
}

/// The start belief as a sparse distribution over state indices.
fn start_belief<P: EnumerableStates>(
    problem: &P,
    start: &WeightedParticles<P::State>,
    n_states: usize,
) -> Result<Belief, PomdpError> {
    let mut mass = vec![0.0; n_states];
    for (s, w) in start.particles().iter().zip(start.weights()) {
        let i = problem
            .state_index(s)
            .filter(|&i| i < n_states)
            .ok_or_else(|| {
                PomdpError::InvalidConfig(format!(
                    "point-based bound: start state {s:?} has no index"
                ))
            })?;
        if *w > 0.0 && w.is_finite() {
            mass[i] += w;
        }
    }
    normalised(
        mass.into_iter()
            .enumerate()
            .filter(|(_, w)| *w > 0.0)
            .map(|(i, w)| (i as u32, w))
            .collect(),
    )
    .ok_or(PomdpError::EmptyBelief)
}

pub(super) fn normalised(mut b: Belief) -> Option<Belief> {
    let total: f64 = b.iter().map(|x| x.1).sum();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    b.iter_mut().for_each(|x| x.1 /= total);
    Some(b)
}

/// Beliefs met on random walks from `b0`: uniformly random legal actions, outcomes drawn from
/// the model, exact Bayes updates. A walk restarts at `b0` after `walk_steps` steps or when
/// its true state ends the episode.
fn collect_beliefs(
    model: &ObservationModel,
    b0: &Belief,
    config: &PerseusConfig,
    rng: &mut SimRng,
) -> Vec<Belief> {
    let mut out = vec![b0.clone()];
    let draw = |b: &Belief, rng: &mut SimRng| {
        let w: Vec<f64> = b.iter().map(|x| x.1).collect();
        b[rng.weighted_index(&w).unwrap_or(0)].0
    };
    let (mut b, mut s, mut steps) = (b0.clone(), draw(b0, rng), 0);
    let mut guard = 0;
    while out.len() < config.beliefs.max(1) && guard < config.beliefs.max(1) * 20 {
        guard += 1;
        let legal: Vec<usize> = (0..model.n_actions)
            .filter(|&a| model.slot(s as usize, a).is_some())
            .collect();
        let next = (!legal.is_empty() && steps < config.walk_steps).then(|| {
            let a = legal[rng.below(legal.len())];
            let outs = model.slot(s as usize, a).map_or(&[][..], |x| x.1);
            let w: Vec<f64> = outs.iter().map(|o| o.p).collect();
            (a, outs.get(rng.weighted_index(&w).unwrap_or(0)).copied())
        });
        match next {
            Some((a, Some(o))) if !o.terminal => match update(model, &b, a, o.obs) {
                Some(nb) => {
                    (b, s, steps) = (nb, o.next, steps + 1);
                    out.push(b.clone());
                }
                None => (b, s, steps) = (b0.clone(), draw(b0, rng), 0),
            },
            _ => (b, s, steps) = (b0.clone(), draw(b0, rng), 0),
        }
    }
    out
}

/// Bayes' rule: the belief after action `a` and observation `obs` from `b`, `None` if the
/// observation is impossible there.
fn update(model: &ObservationModel, b: &Belief, a: usize, obs: u32) -> Option<Belief> {
    let mut next: Vec<(u32, f64)> = Vec::new();
    for &(s, w) in b {
        let (_, outs) = model.slot(s as usize, a)?;
        next.extend(
            outs.iter()
                .filter(|o| !o.terminal && o.obs == obs)
                .map(|o| (o.next, w * o.p)),
        );
    }
    next.sort_unstable_by_key(|x| x.0);
    normalised(summed_by_state(next))
}

/// Sums the weights of equal states in `sorted` (sorted by state), in order.
pub(super) fn summed_by_state(sorted: impl IntoIterator<Item = (u32, f64)>) -> Belief {
    let mut merged: Belief = Vec::new();
    for (s, w) in sorted {
        match merged.last_mut() {
            Some(last) if last.0 == s => last.1 += w,
            _ => merged.push((s, w)),
        }
    }
    merged
}

/// DESPOT's default policy from point-based vectors ([`AlphaVectors`]): in closed form, the
/// value of the best vector's plan over a node's states, so no rollouts. A set with a state
/// the problem cannot index gets a random action (and DESPOT then simulates it).
#[derive(Clone, Debug)]
pub struct AlphaDefault<A> {
    vectors: Arc<AlphaVectors<A>>,
    scratch: Vec<u32>,
}

impl<A> AlphaDefault<A> {
    pub fn new(vectors: Arc<AlphaVectors<A>>) -> Self {
        Self {
            vectors,
            scratch: Vec::new(),
        }
    }
}

impl<P: EnumerableStates> DefaultPolicy<P> for AlphaDefault<P::Action> {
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
        self.vectors
            .node_value(problem, states, legal, &mut self.scratch)
    }

    fn tail_value(&mut self, problem: &P, states: &[P::State], legal: &[P::Action]) -> Option<f64> {
        self.closed_form(problem, states, legal, usize::MAX)
            .map(|(v, _)| v)
    }
}
