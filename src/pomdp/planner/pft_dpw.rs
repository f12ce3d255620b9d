//! PFT-DPW (Sunberg & Kochenderfer 2018): MCTS over particle beliefs with double progressive
//! widening. Every node holds a weighted particle belief, so belief rewards are exact per node.

use crate::pomdp::belief::{CumulativeSampler, WeightedParticles, systematic_indices};
use crate::pomdp::diagnostics::{ActionStats, Diagnostics, root_stats};
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::{Pomdp, component_count};
use crate::pomdp::planner::rollout::{RolloutPolicy, UniformRollout, rollout};
use crate::pomdp::planner::{Budget, auto_exploration, horizon_depth, push_return, ucb1};
use crate::pomdp::policy::{Decision, Policy};
use crate::pomdp::reward::{BeliefReward, Reward};
use crate::rng::SimRng;
use std::sync::Arc;
use std::time::Instant;

/// PFT-DPW settings. `Default`: 1000 simulations, 20 particles per node, observation
/// widening `k_o = 4, α_o = 0.5`, no action widening (all legal actions are children).
#[derive(Clone, Debug, PartialEq)]
pub struct PftDpwConfig {
    pub budget: Budget,
    /// UCB constant. `None`: [`auto_exploration`].
    pub exploration: Option<f64>,
    /// `None`: [`horizon_depth`]`(γ, horizon_epsilon)`.
    pub max_depth: Option<usize>,
    pub horizon_epsilon: f64,
    /// Particles `m` per non-root node (the root keeps the whole belief given to `decide`;
    /// its children are generated from an `m`-particle systematic resample of it).
    pub particles_per_node: usize,
    /// A new belief child is generated while `children ≤ k_o · N(b,a)^α_o`; otherwise an
    /// existing child is revisited in proportion to how often it was generated.
    pub k_observation: f64,
    pub alpha_observation: f64,
    /// `Some((k_a, α_a))`: add the next legal action (in the problem's order) while
    /// `tried ≤ k_a · N(b)^α_a`. `None`: all legal actions from the start.
    pub action_widening: Option<(f64, f64)>,
    /// Resample a child belief (systematic) when its ESS falls below this fraction of its size.
    pub resample_below_ess_fraction: f64,
    /// First-play values from the belief reward: an untried action is valued as the node's
    /// mean so far plus its belief reward, instead of being tried before any other. Hazard:
    /// an action whose belief reward is very negative may then never be simulated, which is
    /// the point for penalties that nothing later can make up for, and wrong otherwise.
    pub belief_reward_prior: bool,
    /// Build the root's children from the whole root belief (every particle, with its weight)
    /// instead of from an `m`-particle resample of it. The root's immediate rewards and
    /// child beliefs are then those of the agent's actual belief, e.g. Tiger's door at 97%
    /// certainty is worth its exact 6.7, not 10 or 4.5 depending on whether the one wrong
    /// particle of a 20-particle resample was drawn. Each new root child costs a step per root
    /// particle. Off by default.
    pub full_root_children: bool,
    /// Start each expanded action at [`RolloutPolicy::prior`]'s `(N_init, V_init)` (the rollout
    /// policy is first given the node's belief through `begin_search`, and `start` with its
    /// heaviest particle). Off by default; no effect for rollouts without priors.
    pub tree_priors: bool,
    /// UCB constant at the root only (`None`: `exploration`'s); see
    /// [`PomcpConfig::root_exploration`](crate::pomdp::planner::pomcp::PomcpConfig::root_exploration).
    pub root_exploration: Option<f64>,
    /// How the root's simulations are shared among its actions; see [`RootAllocation`].
    pub root_allocation: RootAllocation,
    /// With `action_widening`: add actions in the order of their belief reward (highest
    /// first; equal ones in the problem's order) instead of the problem's order. Without it,
    /// the first listed action is always simulated first at every new node, whatever its
    /// belief reward, and its return enters the node's mean: the order of the legal actions
    /// then changes values (issue 12: a penalty on the first listed of two answers entered
    /// the value of the actions that led to the question, whenever that answer was the
    /// penalised one).
    pub widen_in_belief_reward_order: bool,
    /// Grow this many independent trees (each with an equal share of a simulation budget, on
    /// its own random stream) and decide on their mean values; the root statistics' standard
    /// errors then come from the spread between trees. 1: one tree.
    pub independent_trees: u32,
    /// Count belief rewards in rollouts too, on the rollout state's one-particle belief, and
    /// let them steer the rollout (see [`rollout`]'s hazard). Without it they count only in
    /// the tree, so their weight relative to the state rewards grows with the tree's depth,
    /// that is with the budget.
    pub belief_reward_in_rollouts: bool,
    /// What a simulation backs up past a belief node it went through; see [`Backup`].
    pub backup: Backup,
}

/// What a simulation backs up into an action's value past the next belief node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backup {
    /// The simulation's own sampled return (UCT's Monte Carlo backup). Hazard: the return
    /// includes every exploratory try below, so a state with many decisions left is worth
    /// less than one with few, by the cost of exploring there: an action that shortens what
    /// remains (ending the episode, or a long action running to the time limit) looks
    /// better than waiting, only for being searched less.
    Mean,
    /// The best current estimate at the next belief node: its best action's mean value, once
    /// that node has been visited `min_visits` times (MaxUCT, Keller & Helmert 2013);
    /// the sampled return before. Exploration below a node then no longer lowers its value.
    /// Hazard: a max over noisy estimates is biased upwards where rivals have few visits.
    Max { min_visits: u32 },
}

impl Default for PftDpwConfig {
    fn default() -> Self {
        Self {
            budget: Budget::Simulations(1000),
            exploration: None,
            max_depth: None,
            horizon_epsilon: 0.01,
            particles_per_node: 20,
            k_observation: 4.0,
            alpha_observation: 0.5,
            action_widening: None,
            resample_below_ess_fraction: 0.5,
            belief_reward_prior: false,
            full_root_children: false,
            tree_priors: false,
            root_exploration: None,
            root_allocation: RootAllocation::Ucb,
            widen_in_belief_reward_order: false,
            independent_trees: 1,
            belief_reward_in_rollouts: false,
            backup: Backup::Mean,
        }
    }
}

/// How the root's simulations are shared among its actions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootAllocation {
    /// UCB at the root as at every node. Hazard: UCB spends on the arm that looks best, so
    /// after 10,000 simulations the chosen arm may hold 99.9% of them and the others have
    /// values from a few shallow tries: the decision then compares a deep estimate with
    /// shallow ones, and which of two equally good actions wins depends on which one was
    /// lucky early (the rich get richer).
    Ucb,
    /// Sequential halving (Karnin, Koren & Somekh 2013, as in Gumbel MuZero): every legal
    /// root action gets an equal share of each round, the better half by mean value goes on,
    /// until one is left; ⌈log₂ K⌉ rounds with equal budgets. Every arm is estimated with
    /// the same amount of search as its rivals in the round that eliminates it, so the
    /// decision reflects values, not allocation luck, and no listing order decides it. The
    /// root is never widened. Needs a simulation budget (falls back to `Ucb` under a wall
    /// time budget).
    SequentialHalving,
}

impl PftDpwConfig {
    pub fn with_simulations(n: u64) -> Self {
        Self {
            budget: Budget::Simulations(n),
            ..Self::default()
        }
    }
}

struct BNode<S> {
    belief: WeightedParticles<S>,
    sampler: Option<CumulativeSampler>,
    visits: u32,
    first: u32,
    /// Action nodes allocated (all legal actions).
    n_total: u32,
    /// Action nodes selectable so far (action widening); `n_total` without widening.
    n: u32,
    expanded: bool,
    terminal: bool,
    depth: u32,
}

struct Child<O> {
    obs: O,
    node: u32,
    /// Weighted mean state reward of the transition (b, a) → child.
    reward: Reward,
    /// Fraction of the weight still alive (not terminal) after the transition.
    live: f64,
    count: u32,
}

struct ANode<A, O> {
    action: A,
    visits: u32,
    q: f64,
    /// Sum of squared deviations of the returns from `q` (Welford).
    m2: f64,
    parts: Reward,
    /// Belief reward of this action in the parent belief; `None` until first tried.
    rho: Option<Reward>,
    children: Vec<Child<O>>,
    child_count: u32,
}

/// The PFT-DPW planner. Builds a fresh tree every decision (no tree reuse: child beliefs
/// are the planner's own small samples, not the filter's posterior).
///
/// Hazards: without `observation_likelihood`, child beliefs weight particles by whether they
/// produced exactly the sampled observation (0/1), which collapses quickly with many
/// observations. A child in which every particle terminated (or none explains the
/// observation) is a leaf worth 0. Legal actions come from the node's first particle of
/// positive weight. The returned action is the root action of highest mean value.
pub struct Pftdpw<P: Pomdp, R = UniformRollout> {
    problem: P,
    config: PftDpwConfig,
    rollout: R,
    belief_reward: Option<Arc<dyn BeliefReward<P::State, P::Action>>>,
    b: Vec<BNode<P::State>>,
    a: Vec<ANode<P::Action, P::Observation>>,
    n_comp: usize,
    buf: Vec<P::Action>,
    scratch_idx: Vec<usize>,
    c: f64,
    c_root: f64,
    max_depth: usize,
    gamma: f64,
    /// The root action every simulation starts with (sequential halving), if any.
    forced_root: Option<u32>,
}

impl<P: Pomdp> Pftdpw<P, UniformRollout> {
    /// PFT-DPW with uniformly random rollouts.
    pub fn new(problem: P, config: PftDpwConfig) -> Result<Self, PomdpError> {
        Self::with_rollout(problem, config, UniformRollout)
    }
}

impl<P: Pomdp, R: RolloutPolicy<P::State, P::Action, P::Observation>> Pftdpw<P, R> {
    /// PFT-DPW with a custom rollout policy. Errors on an invalid configuration.
    pub fn with_rollout(problem: P, config: PftDpwConfig, rollout: R) -> Result<Self, PomdpError> {
        config.budget.validate()?;
        let bad = |m: String| Err(PomdpError::InvalidConfig(m));
        if let Some(c) = config.exploration
            && !(c.is_finite() && c >= 0.0)
        {
            return bad(format!("exploration constant {c}"));
        }
        if let Some(c) = config.root_exploration
            && !(c.is_finite() && c >= 0.0)
        {
            return bad(format!("root exploration constant {c}"));
        }
        if config.particles_per_node == 0 {
            return bad("particles_per_node 0".into());
        }
        if !(config.k_observation > 0.0 && config.alpha_observation >= 0.0) {
            return bad("observation widening needs k_o > 0 and α_o ≥ 0".into());
        }
        if let Some((k, al)) = config.action_widening
            && !(k > 0.0 && al >= 0.0)
        {
            return bad("action widening needs k_a > 0 and α_a ≥ 0".into());
        }
        if config.max_depth == Some(0) {
            return bad("max_depth 0".into());
        }
        let gamma = problem.discount();
        if !(gamma > 0.0 && gamma <= 1.0) {
            return bad(format!("discount {gamma} not in (0, 1]"));
        }
        Ok(Self {
            n_comp: component_count(&problem),
            problem,
            config,
            rollout,
            belief_reward: None,
            b: Vec::new(),
            a: Vec::new(),
            buf: Vec::new(),
            scratch_idx: Vec::new(),
            c: 1.0,
            c_root: 1.0,
            max_depth: 1,
            gamma,
            forced_root: None,
        })
    }

    /// Adds a belief-dependent reward, evaluated exactly on each node's particle belief.
    pub fn with_belief_reward(mut self, br: Arc<dyn BeliefReward<P::State, P::Action>>) -> Self {
        self.belief_reward = Some(br);
        self
    }

    pub fn problem(&self) -> &P {
        &self.problem
    }

    pub fn config(&self) -> &PftDpwConfig {
        &self.config
    }

    /// Changes the budget for later decisions.
    pub fn set_budget(&mut self, budget: Budget) -> Result<(), PomdpError> {
        budget.validate()?;
        self.config.budget = budget;
        Ok(())
    }

    fn new_node(&mut self, belief: WeightedParticles<P::State>, depth: u32, terminal: bool) -> u32 {
        let sampler = CumulativeSampler::new(belief.weights());
        let terminal = terminal || sampler.is_none();
        self.b.push(BNode {
            belief,
            sampler,
            visits: 0,
            first: 0,
            n_total: 0,
            n: 0,
            expanded: false,
            terminal,
            depth,
        });
        (self.b.len() - 1) as u32
    }

    fn expand(&mut self, node: u32) {
        let bn = &self.b[node as usize];
        // The representative is the heaviest particle: the first with any weight may be one
        // the observation all but ruled out, whose legal actions can differ.
        let i = bn
            .belief
            .weights()
            .iter()
            .enumerate()
            .filter(|(_, w)| w.is_finite() && **w > 0.0)
            .max_by(|a, b| a.1.total_cmp(b.1).then(b.0.cmp(&a.0)))
            .map(|(i, _)| i)
            .unwrap_or(0);
        self.buf.clear();
        let rep = bn.belief.particles().get(i);
        if let Some(s) = rep {
            self.problem.legal_actions(s, &mut self.buf);
        }
        let priors = self.config.tree_priors && rep.is_some();
        if priors && let Some(s) = rep {
            self.rollout.begin_search(&bn.belief);
            self.rollout.start(s);
        }
        let first = self.a.len() as u32;
        let mut prior_visits = 0u32;
        let mut actions = std::mem::take(&mut self.buf);
        for a in actions.drain(..) {
            let (visits, q) = match (priors, self.b[node as usize].belief.particles().get(i)) {
                (true, Some(s)) => match self.rollout.prior(s, &a) {
                    Some((n, v)) if n > 0 && v.is_finite() => (n, v),
                    _ => (0, 0.0),
                },
                _ => (0, 0.0),
            };
            prior_visits += visits;
            let mut parts = Reward::zero(self.n_comp);
            if visits > 0 {
                parts = parts.with(0, q);
            }
            self.a.push(ANode {
                action: a,
                visits,
                q,
                m2: 0.0,
                parts,
                rho: None,
                children: Vec::new(),
                child_count: 0,
            });
        }
        self.buf = actions;
        let total = self.a.len() as u32 - first;
        let full_root =
            node == 0 && self.config.root_allocation == RootAllocation::SequentialHalving;
        if self.config.widen_in_belief_reward_order && !full_root {
            self.order_by_belief_reward(node, first);
        }
        let bn = &mut self.b[node as usize];
        bn.visits += prior_visits;
        bn.first = first;
        bn.n_total = total;
        bn.n = if self.config.action_widening.is_some() && !full_root {
            total.min(1)
        } else {
            total
        };
        bn.expanded = true;
    }

    /// Evaluates the belief reward of the action nodes `first..` of `node` and sorts them by
    /// it, highest first (stable: equal rewards keep the problem's order).
    fn order_by_belief_reward(&mut self, node: u32, first: u32) {
        let Some(br) = &self.belief_reward else {
            return;
        };
        let belief = &self.b[node as usize].belief;
        for an in &mut self.a[first as usize..] {
            an.rho = Some(br.belief_reward(belief, &an.action));
        }
        let total =
            |an: &ANode<P::Action, P::Observation>| an.rho.map(|r| r.total()).unwrap_or(0.0);
        self.a[first as usize..].sort_by(|x, y| total(y).total_cmp(&total(x)));
    }

    fn select(&mut self, node: u32) -> u32 {
        if node == 0
            && let Some(ai) = self.forced_root
        {
            return ai;
        }
        let bn = &mut self.b[node as usize];
        if let Some((k, al)) = self.config.action_widening
            && bn.n < bn.n_total
            && (bn.n as f64) <= k * crate::math::pow(bn.visits as f64, al)
        {
            bn.n += 1;
        }
        let (first, n, visits) = (bn.first, bn.n, bn.visits);
        let c = if node == 0 { self.c_root } else { self.c };
        if !self.config.belief_reward_prior {
            return ucb1(first, n, visits, c, |ai| {
                let an = &self.a[ai as usize];
                (an.visits, an.q)
            });
        }
        let logn = crate::math::ln(visits.max(1) as f64);
        // First-play values: an untried action counts as tried once, worth the node's mean
        // value so far plus its own belief reward. Actions whose belief reward alone rules them
        // out are then not simulated merely to be tried once (their penalty would otherwise
        // enter the node's mean and make every such situation look bad to its parent).
        let zero = Reward::zero(self.n_comp);
        for ai in first..first + n {
            if self.a[ai as usize].rho.is_none() {
                let rho = match &self.belief_reward {
                    Some(br) => {
                        br.belief_reward(&self.b[node as usize].belief, &self.a[ai as usize].action)
                    }
                    None => zero,
                };
                self.a[ai as usize].rho = Some(rho);
            }
        }
        let (mut sum, mut count) = (0.0, 0u64);
        for ai in first..first + n {
            let an = &self.a[ai as usize];
            sum += an.q * an.visits as f64;
            count += an.visits as u64;
        }
        let mean = if count > 0 { sum / count as f64 } else { 0.0 };
        let mut best = first;
        let mut best_u = f64::NEG_INFINITY;
        for ai in first..first + n {
            let an = &self.a[ai as usize];
            let (q, tries) = if an.visits == 0 {
                (mean + an.rho.map(|r| r.total()).unwrap_or(0.0), 1.0)
            } else {
                (an.q, an.visits as f64)
            };
            let u = q + c * (logn / tries).sqrt();
            if u > best_u {
                best_u = u;
                best = ai;
            }
        }
        best
    }

    /// G_PF(m): propagates (a resample of) the node's belief through `ai`'s action, with the
    /// observation generated by one of its particles. Returns the child index in `ai`.
    fn generate(&mut self, node: u32, ai: u32, rng: &mut SimRng) -> Option<usize> {
        let bn = &self.b[node as usize];
        let m = if node == 0 && self.config.full_root_children {
            bn.belief.len()
        } else {
            self.config.particles_per_node
        };
        let sampler = bn.sampler.as_ref()?;
        // Indices (and prior weights) of the particles to propagate.
        let uniform = bn.belief.len() > m;
        self.scratch_idx.clear();
        if uniform {
            self.scratch_idx
                .extend(systematic_indices(bn.belief.weights(), m, rng)?);
        } else {
            self.scratch_idx.extend(0..bn.belief.len());
        }
        let gen_pos = if uniform {
            rng.below(self.scratch_idx.len())
        } else {
            let j = sampler.draw(rng);
            self.scratch_idx.iter().position(|i| *i == j).unwrap_or(0)
        };
        let action = &self.a[ai as usize].action;
        let gen_state = &bn.belief.particles()[self.scratch_idx[gen_pos]];
        let generated = self.problem.step(gen_state, action, rng);
        // Seen this observation already: revisit that child.
        if let Some(ci) = self.a[ai as usize]
            .children
            .iter()
            .position(|c| c.obs == generated.observation)
        {
            return Some(ci);
        }
        let o = generated.observation.clone();
        let mut child = WeightedParticles::default();
        let mut r = Reward::zero(self.n_comp);
        let (mut total_w, mut term_w) = (0.0, 0.0);
        let mut generated = Some(generated);
        for (pos, &i) in self.scratch_idx.iter().enumerate() {
            let w = if uniform { 1.0 } else { bn.belief.weights()[i] };
            if !(w > 0.0 && w.is_finite()) {
                continue;
            }
            let s = &bn.belief.particles()[i];
            let st = if pos == gen_pos {
                match generated.take() {
                    Some(g) => g,
                    None => self.problem.step(s, action, rng),
                }
            } else {
                self.problem.step(s, action, rng)
            };
            r.add_scaled(&st.reward, w);
            total_w += w;
            if st.terminal {
                term_w += w;
                continue;
            }
            let z = match self
                .problem
                .observation_likelihood(s, action, &st.next_state, &o)
            {
                Some(z) => z,
                None => f64::from(u8::from(st.observation == o)),
            };
            let z = if z.is_finite() && z > 0.0 { z } else { 0.0 };
            child.push(st.next_state, w * z);
        }
        if !(total_w > 0.0) {
            return None;
        }
        let r = r.scaled(1.0 / total_w);
        let live = (total_w - term_w) / total_w;
        let threshold = self.config.resample_below_ess_fraction * child.len() as f64;
        if child.has_mass() && child.ess() < threshold {
            if let Ok(rs) = child.resample(child.len(), rng) {
                child = rs;
            }
        } else {
            child.normalise();
        }
        let depth = bn.depth + 1;
        let terminal = live <= 0.0;
        let node_id = self.new_node(child, depth, terminal);
        let an = &mut self.a[ai as usize];
        an.children.push(Child {
            obs: o,
            node: node_id,
            reward: r,
            live,
            count: 0,
        });
        Some(an.children.len() - 1)
    }

    fn simulate(&mut self, node: u32, depth: usize, rng: &mut SimRng) -> Reward {
        let zero = Reward::zero(self.n_comp);
        if depth >= self.max_depth || self.b[node as usize].terminal {
            return zero;
        }
        if !self.b[node as usize].expanded {
            self.expand(node);
        }
        if self.b[node as usize].n_total == 0 {
            return zero;
        }
        let ai = self.select(node);
        if self.a[ai as usize].rho.is_none() {
            let rho = match &self.belief_reward {
                Some(br) => {
                    br.belief_reward(&self.b[node as usize].belief, &self.a[ai as usize].action)
                }
                None => zero,
            };
            self.a[ai as usize].rho = Some(rho);
        }
        let an = &self.a[ai as usize];
        let n_children = an.children.len();
        let widen = n_children == 0
            || (n_children as f64)
                <= self.config.k_observation
                    * crate::math::pow(an.visits as f64, self.config.alpha_observation);
        let before = self.b.len();
        let ci = if widen {
            self.generate(node, ai, rng)
        } else {
            let counts: Vec<f64> = an.children.iter().map(|c| c.count as f64).collect();
            rng.weighted_index(&counts)
        };
        let mut ret = self.a[ai as usize].rho.unwrap_or(zero);
        if let Some(ci) = ci {
            let created = self.b.len() > before;
            let child = &mut self.a[ai as usize].children[ci];
            child.count += 1;
            self.a[ai as usize].child_count += 1;
            let child = &self.a[ai as usize].children[ci];
            let (cnode, live, reward) = (child.node, child.live, child.reward);
            ret.add_scaled(&reward, 1.0);
            let future = if self.b[cnode as usize].terminal {
                zero
            } else if created {
                let bn = &self.b[cnode as usize];
                match bn.sampler.as_ref() {
                    Some(sm) => {
                        let s = bn.belief.particles()[sm.draw(rng)].clone();
                        // The leaf's own belief seeds belief-aware rollout policies.
                        self.rollout.begin_search(&bn.belief);
                        let br = self
                            .belief_reward
                            .as_deref()
                            .filter(|_| self.config.belief_reward_in_rollouts);
                        rollout(
                            &self.problem,
                            &mut self.rollout,
                            br,
                            &s,
                            depth + 1,
                            self.max_depth,
                            self.n_comp,
                            &mut self.buf,
                            rng,
                            true,
                        )
                    }
                    None => zero,
                }
            } else {
                let sampled = self.simulate(cnode, depth + 1, rng);
                match self.config.backup {
                    Backup::Mean => sampled,
                    Backup::Max { min_visits } => {
                        self.best_estimate(cnode, min_visits).unwrap_or(sampled)
                    }
                }
            };
            ret.add_scaled(&future, self.gamma * live);
        }
        self.b[node as usize].visits += 1;
        let an = &mut self.a[ai as usize];
        an.visits += 1;
        let step = 1.0 / an.visits as f64;
        push_return(an.visits, &mut an.q, &mut an.m2, ret.total());
        an.parts.move_towards(&ret, step);
        ret
    }

    /// The value split by component of `node`'s best tried action (by mean total value;
    /// ties: the first), once the node has `min_visits` visits.
    fn best_estimate(&self, node: u32, min_visits: u32) -> Option<Reward> {
        let b = &self.b[node as usize];
        if b.visits < min_visits.max(1) {
            return None;
        }
        (b.first..b.first + b.n)
            .map(|ai| &self.a[ai as usize])
            .filter(|a| a.visits > 0)
            .fold(
                None::<&ANode<P::Action, P::Observation>>,
                |best, a| match best {
                    Some(b) if b.q >= a.q => Some(b),
                    _ => Some(a),
                },
            )
            .map(|a| a.parts)
    }

    /// Sequential halving over the root actions `first..first + k` with `budget` simulations;
    /// returns the simulations run (all of `budget`; what equal shares leave over goes to the
    /// survivor) and
    /// the last survivor, which is the decision (an arm eliminated early may show a higher
    /// mean from less search; it lost on equal terms in its round).
    fn sequential_halving(
        &mut self,
        first: u32,
        k: u32,
        budget: u64,
        rng: &mut SimRng,
    ) -> (u64, u32) {
        let mut alive: Vec<u32> = (first..first + k).collect();
        let rounds = (u32::BITS - (k.max(2) - 1).leading_zeros()) as u64; // ⌈log₂ k⌉
        let mut left = budget;
        let mut sims = 0u64;
        for round in 0..rounds {
            let share = left / (rounds - round);
            let per_arm = (share / alive.len() as u64).max(1);
            for _ in 0..per_arm {
                // Common random numbers: the arms of a round are compared on the same
                // random draws (the root particle first of all), so their difference
                // reflects the actions rather than the luck of each arm's scenarios.
                let scenario = rng.next_u64();
                for &ai in &alive {
                    self.forced_root = Some(ai);
                    self.simulate(0, 0, &mut SimRng::seed_from_u64(scenario));
                    sims += 1;
                }
            }
            left = budget.saturating_sub(sims);
            // The better half goes on (stable: equal means keep the lower index).
            alive.sort_by(|&x, &y| {
                let (qx, qy) = (self.a[x as usize].q, self.a[y as usize].q);
                qy.total_cmp(&qx).then(x.cmp(&y))
            });
            alive.truncate(alive.len().div_ceil(2));
            alive.sort_unstable();
        }
        // What integer shares left over goes to the survivor (it no longer decides anything).
        let survivor = alive.first().copied().unwrap_or(first);
        self.forced_root = Some(survivor);
        while sims < budget {
            self.simulate(0, 0, rng);
            sims += 1;
        }
        self.forced_root = None;
        (sims, survivor)
    }

    /// Grows one tree from `belief` with `budget` and returns its root statistics.
    fn grow(
        &mut self,
        belief: &WeightedParticles<P::State>,
        budget: Budget,
        start: Instant,
        rng: &mut SimRng,
    ) -> Result<GrownTree<P::Action>, PomdpError> {
        self.b.clear();
        self.a.clear();
        let root = self.new_node(belief.clone(), 0, false);
        self.expand(root);
        let (first, n_total) = (self.b[0].first, self.b[0].n_total);
        if n_total == 0 {
            return Err(PomdpError::NoLegalActions);
        }
        let mut survivor = None;
        let simulations = match (self.config.root_allocation, budget) {
            (RootAllocation::SequentialHalving, Budget::Simulations(n)) => {
                let (sims, winner) = self.sequential_halving(first, n_total, n, rng);
                survivor = Some((winner - first) as usize);
                sims
            }
            _ => {
                let mut sims = 0u64;
                while !budget.exhausted(sims, start) {
                    self.simulate(root, 0, rng);
                    sims += 1;
                }
                sims
            }
        };
        Ok(GrownTree {
            actions: (first..first + n_total)
                .map(|ai| {
                    let an = &self.a[ai as usize];
                    (an.action.clone(), an.visits, an.q, an.m2, an.parts)
                })
                .collect(),
            survivor,
            simulations,
            nodes: self.b.len(),
            max_depth: self.b.iter().map(|b| b.depth as usize).max().unwrap_or(0),
        })
    }

    /// Plans from `belief` (the root node holds all of it) and returns the best root action:
    /// with one tree, the sequential-halving survivor (or the highest mean under UCB); with
    /// [`PftDpwConfig::independent_trees`] > 1, the highest mean over the trees, whose
    /// standard errors then come from the spread between trees.
    ///
    /// Errors: [`PomdpError::EmptyBelief`] without mass, [`PomdpError::NoLegalActions`].
    pub fn plan(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let start = Instant::now();
        if !belief.has_mass() {
            return Err(PomdpError::EmptyBelief);
        }
        self.c = self
            .config
            .exploration
            .unwrap_or_else(|| auto_exploration(&self.problem, self.belief_reward.as_deref()));
        self.c_root = self.config.root_exploration.unwrap_or(self.c);
        self.max_depth = self
            .config
            .max_depth
            .unwrap_or_else(|| horizon_depth(self.gamma, self.config.horizon_epsilon));
        let trees = match self.config.budget {
            Budget::Simulations(n) => u64::from(self.config.independent_trees.max(1)).min(n.max(1)),
            Budget::WallTime(_) => 1,
        };
        let grown = if trees == 1 {
            vec![self.grow(belief, self.config.budget, start, rng)?]
        } else {
            let Budget::Simulations(n) = self.config.budget else {
                unreachable!("several trees only with a simulation budget")
            };
            let mut grown = Vec::with_capacity(trees as usize);
            for t in 0..trees {
                // Shares as even as integers allow, each tree on a stream of its own.
                let share = n / trees + u64::from(t < n % trees);
                let mut tree_rng = rng.fork(t);
                grown.push(self.grow(belief, Budget::Simulations(share), start, &mut tree_rng)?);
            }
            rng.next_u64();
            grown
        };
        let (chosen, actions) = combine_trees(&grown, self.n_comp);
        let diagnostics = Diagnostics {
            planner: "pft-dpw".into(),
            component_names: self
                .problem
                .reward_component_names()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            chosen,
            simulations: grown.iter().map(|g| g.simulations).sum(),
            tree_nodes: grown.iter().map(|g| g.nodes).sum(),
            reused_nodes: 0,
            max_depth: grown.iter().map(|g| g.max_depth).max().unwrap_or(0),
            exploration: self.c,
            wall_time_ms: start.elapsed().as_secs_f64() * 1e3,
            actions,
        };
        Ok(Decision {
            action: diagnostics.actions[chosen].action.clone(),
            diagnostics: Some(diagnostics),
        })
    }
}

/// One tree's root: per action (action, visits, mean, squared-deviation sum, components),
/// in the root's order, and the sequential-halving survivor if any.
struct GrownTree<A> {
    actions: Vec<(A, u32, f64, f64, Reward)>,
    survivor: Option<usize>,
    simulations: u64,
    nodes: usize,
    max_depth: usize,
}

/// The decision and root statistics of one or more independent trees over the same root
/// actions. One tree: its own statistics. Several: per action the mean of the trees' means
/// (and of their components), the visits summed, and the standard error from the spread of
/// the trees' means, which measures what the search itself varies (a single tree's return
/// spread misses it: returns in one tree share its subtree and are not independent).
fn combine_trees<A: Clone>(grown: &[GrownTree<A>], n_comp: usize) -> (usize, Vec<ActionStats<A>>) {
    if let [one] = grown {
        let (best_mean, actions) = root_stats(
            one.actions
                .iter()
                .map(|(a, visits, q, m2, parts)| (a, *visits, *q, *m2, parts)),
            n_comp,
        );
        return (one.survivor.unwrap_or(best_mean), actions);
    }
    let k = grown.first().map(|g| g.actions.len()).unwrap_or(0);
    let b = grown.len() as f64;
    let mut out = Vec::with_capacity(k);
    for i in 0..k {
        let rows: Vec<&(A, u32, f64, f64, Reward)> = grown.iter().map(|g| &g.actions[i]).collect();
        let mean = rows.iter().map(|r| r.2).sum::<f64>() / b;
        let var = rows
            .iter()
            .map(|r| (r.2 - mean) * (r.2 - mean))
            .sum::<f64>()
            / (b - 1.0);
        let mut parts = Reward::zero(n_comp);
        for r in &rows {
            parts.add_scaled(&r.4, 1.0 / b);
        }
        out.push(ActionStats {
            action: rows[0].0.clone(),
            visits: rows.iter().map(|r| r.1).sum(),
            value: mean,
            std_error: Some((var / b).sqrt()),
            components: parts.components()[..n_comp.min(parts.len())].to_vec(),
            tree_values: rows.iter().map(|r| r.2).collect(),
            tree_components: rows
                .iter()
                .map(|r| r.4.components()[..n_comp.min(r.4.len())].to_vec())
                .collect(),
        });
    }
    let chosen = (0..out.len())
        .max_by(|&x, &y| out[x].value.total_cmp(&out[y].value).then(y.cmp(&x)))
        .unwrap_or(0);
    (chosen, out)
}

impl<P: Pomdp, R: RolloutPolicy<P::State, P::Action, P::Observation>> Policy<P> for Pftdpw<P, R> {
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        self.plan(belief, rng)
    }

    fn reset(&mut self) {
        self.b.clear();
        self.a.clear();
    }

    fn name(&self) -> String {
        "pft-dpw".into()
    }
}
