//! AR-DESPOT (Ye, Somani, Hsu & Lee 2017, "DESPOT: Online POMDP Planning with
//! Regularization", JAIR 58): anytime regularised search over a determinised sparse tree.
//!
//! Each decision samples `K` scenarios from the belief: a start state and a random stream.
//! A scenario's draw at depth `d` is the same whichever action is taken there, so the tree
//! (the DESPOT) holds only the histories the scenarios produce, and all actions of a node
//! are compared on common random numbers. Every belief node `b` (its scenarios `Φ_b`, depth
//! `Δ(b)`) carries bounds on its regularised weighted discounted utility, in root units:
//! * lower `ℓ(b)`, initialised to `ℓ0(b)`: the default policy's value over `Φ_b`
//!   ([`DefaultPolicy`]), weighted by `|Φ_b|/K · γ^Δ(b)`;
//! * upper `μ(b)`, initialised to `max(ℓ0(b), |Φ_b|/K · γ^Δ(b) · U0(b) − λ)` with `U0` the
//!   mean [`UpperBound`] of the node's states.
//!
//! A trial descends by the action of highest upper bound and the child of largest weighted
//! excess uncertainty `E(b) = μ(b) − ℓ(b) − ξ · |Φ_b|/K · (μ(b0) − ℓ(b0))`, expanding leaves,
//! until `E ≤ 0` or the depth limit; the path is then backed up:
//! `μ(b) = max(ℓ0(b), max_a ρ(b,a) + Σ_z μ(b'))`, likewise `ℓ`, with
//! `ρ(b,a) = Σ_{φ∈Φ_b} γ^Δ(b) R(s_φ, a)/K − λ`. Trials run until the [`Budget`] (a number
//! of trials, or wall time) is spent or the root's gap closes. The action returned is the
//! root action of highest lower bound (the default policy's first action if that is better).
//!
//! λ (`lambda`) charges every policy node, which favours small policies (regularisation,
//! the paper's guard against overfitting the K scenarios); 0 gives plain anytime DESPOT.
//! A lazy default policy ([`DefaultPolicy::is_lazy`]) starts every new node from its closed
//! form (the best blind policy) and is simulated only for the nodes trials descend into.
//!
//! Not implemented: the paper's explicit pruning of blocked nodes (`Prune`) — with λ > 0
//! its effect on the chosen action is obtained by the `max(ℓ0, …)` in the backups, at the
//! cost of some trials spent below blocked nodes.
//!
//! Belief rewards ([`BeliefReward`]): at the root exact on the belief given to `decide`;
//! below, on the node's scenario states (equally weighted, the DESPOT's own belief), both
//! evaluated once per (node, action) at expansion. Rollouts of the default policy and the
//! upper bounds do not include them unless the term gives a
//! [`BeliefReward::reward_range`], whose bounds are then added per remaining step to the
//! lower and upper bound (keeping them bounds).
//!
//! Diagnostics per root action: `visits` are trials that went through the action, `value`
//! and `components` are the lower bound's policy value (unregularised), split by reward
//! component.
//!
//! Determinism: scenarios, streams and default-policy draws all come from the `rng` given to
//! `decide`; with [`Budget::Simulations`] (trials) the same seed gives the same decision.

use crate::pomdp::belief::{CumulativeSampler, WeightedParticles};
use crate::pomdp::diagnostics::{ActionStats, Diagnostics};
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::{Pomdp, component_count};
use crate::pomdp::planner::bounds::{DefaultPolicy, RandomDefault, TrivialUpper, UpperBound};
use crate::pomdp::planner::despot_tree::{Group, Partitioner, QNode, Tree, VNode, stream};
use crate::pomdp::planner::{Budget, horizon_depth};
use crate::pomdp::policy::{Decision, Policy};
use crate::pomdp::reward::{BeliefReward, Reward};
use crate::rng::SimRng;
use std::sync::Arc;
use std::time::Instant;

/// DESPOT settings. `Default`: 500 scenarios, 1000 trials, ξ = 0.95, λ = 0, depth from
/// `horizon_epsilon`.
#[derive(Clone, Debug, PartialEq)]
pub struct DespotConfig {
    /// Trials ([`Budget::Simulations`]) or wall time per decision.
    pub budget: Budget,
    /// `K`, the number of sampled scenarios.
    pub scenarios: usize,
    /// Depth `D` of the tree and of default-policy rollouts. `None`:
    /// [`horizon_depth`]`(γ, horizon_epsilon)`.
    pub max_depth: Option<usize>,
    pub horizon_epsilon: f64,
    /// ξ in (0, 1]: the target gap at a node relative to the root's.
    pub xi: f64,
    /// λ ≥ 0: regularisation per policy node.
    pub lambda: f64,
    /// Stop a decision early once the root's gap `μ(b0) − ℓ(b0)` is below this.
    pub gap_tolerance: f64,
    /// Simulate the default policy for at most this many steps below a new node, then value
    /// the rest by [`DefaultPolicy::tail_value`] (still a lower bound). `None`: to the depth
    /// limit. Simulated lower bounds cost `|Φ_b| × steps` per new node, so this is what makes
    /// them affordable on problems whose trials go deep.
    pub default_steps: Option<usize>,
}

impl Default for DespotConfig {
    fn default() -> Self {
        Self {
            budget: Budget::Simulations(1000),
            scenarios: 500,
            max_depth: None,
            horizon_epsilon: 0.01,
            xi: 0.95,
            lambda: 0.0,
            gap_tolerance: 1e-6,
            default_steps: None,
        }
    }
}

impl DespotConfig {
    pub fn with_trials(n: u64) -> Self {
        Self {
            budget: Budget::Simulations(n),
            ..Self::default()
        }
    }
}

/// The AR-DESPOT planner (see the module docs). `L` gives the lower bound, `U` the upper.
pub struct Despot<P: Pomdp, L = RandomDefault, U = TrivialUpper> {
    pub(crate) problem: P,
    pub(crate) config: DespotConfig,
    pub(crate) lower: L,
    pub(crate) upper: U,
    pub(crate) belief_reward: Option<Arc<dyn BeliefReward<P::State, P::Action>>>,
    pub(crate) tree: Tree<P>,
    pub(crate) seeds: Vec<u64>,
    pub(crate) n_comp: usize,
    pub(crate) depth_limit: usize,
    pub(crate) gamma: f64,
    /// Per remaining step: belief-reward bounds added to the bounds ((0, 0) without).
    pub(crate) br_range: (f64, f64),
    /// Reused by [`Self::expand`] so its buffers are allocated once per planner.
    partitioner: Partitioner<P::State, P::Observation>,
}

impl<P: Pomdp> Despot<P, RandomDefault, TrivialUpper> {
    /// DESPOT with random default policy and the trivial upper bound.
    pub fn new(problem: P, config: DespotConfig) -> Result<Self, PomdpError> {
        Self::with_bounds(problem, config, RandomDefault, TrivialUpper)
    }
}

impl<P: Pomdp, L: DefaultPolicy<P>, U: UpperBound<P>> Despot<P, L, U> {
    /// DESPOT with the given bounds. Errors on an invalid configuration.
    pub fn with_bounds(
        problem: P,
        config: DespotConfig,
        lower: L,
        upper: U,
    ) -> Result<Self, PomdpError> {
        config.budget.validate()?;
        let bad = |m: &str| Err(PomdpError::InvalidConfig(m.into()));
        if config.scenarios == 0 {
            return bad("DESPOT scenarios 0");
        }
        if !(config.xi > 0.0 && config.xi <= 1.0) {
            return bad("DESPOT xi not in (0, 1]");
        }
        if !(config.lambda >= 0.0 && config.lambda.is_finite()) {
            return bad("DESPOT lambda negative");
        }
        if config.max_depth == Some(0) {
            return bad("max_depth 0");
        }
        let gamma = problem.discount();
        if !(gamma > 0.0 && gamma <= 1.0) {
            return bad("discount not in (0, 1]");
        }
        Ok(Self {
            n_comp: component_count(&problem),
            problem,
            config,
            lower,
            upper,
            belief_reward: None,
            tree: Tree::default(),
            seeds: Vec::new(),
            depth_limit: 1,
            gamma,
            br_range: (0.0, 0.0),
            partitioner: Partitioner::default(),
        })
    }

    /// Adds a belief-dependent reward (see the module docs for how DESPOT evaluates it).
    pub fn with_belief_reward(mut self, br: Arc<dyn BeliefReward<P::State, P::Action>>) -> Self {
        self.br_range = br.reward_range().unwrap_or((0.0, 0.0));
        self.belief_reward = Some(br);
        self
    }

    pub fn config(&self) -> &DespotConfig {
        &self.config
    }

    /// Changes the budget for later decisions.
    pub fn set_budget(&mut self, budget: Budget) -> Result<(), PomdpError> {
        budget.validate()?;
        self.config.budget = budget;
        Ok(())
    }

    /// `Σ_{t<n} γ^t`.
    fn discount_sum(&self, n: usize) -> f64 {
        if self.gamma >= 1.0 {
            return n as f64;
        }
        (1.0 - crate::math::powi(self.gamma, n.min(i32::MAX as usize) as i32)) / (1.0 - self.gamma)
    }

    /// The default policy's value from `states` at `depth` (weighted, root units) and its
    /// first action, if the lower bound gives it in closed form.
    fn closed_form_value(
        &mut self,
        states: &[P::State],
        depth: usize,
    ) -> Option<(Reward, Option<usize>)> {
        if depth >= self.depth_limit || states.is_empty() {
            return None;
        }
        let mut legal = Vec::new();
        self.problem.legal_actions(&states[0], &mut legal);
        if legal.is_empty() {
            return None;
        }
        let left = self.depth_limit - depth;
        let (v, j) = self
            .lower
            .closed_form(&self.problem, states, &legal, left)?;
        let w = crate::math::powi(self.gamma, depth as i32) / self.seeds.len() as f64;
        let total = Reward::zero(self.n_comp).with(0, v * w * states.len() as f64);
        Some((total, Some(j)))
    }

    /// Value of the default policy from `group` (weighted, root units), its first action,
    /// by simulating it ([`Self::new_node`] tries [`Self::closed_form_value`] first).
    fn simulated_default_value(
        &mut self,
        group: Group<P::State, P::Observation>,
        rng: &mut SimRng,
    ) -> (Reward, Option<usize>) {
        let k = self.seeds.len() as f64;
        let mut total = Reward::zero(self.n_comp);
        let mut first = None;
        let mut legal = Vec::new();
        let cut = self
            .config
            .default_steps
            .map_or(usize::MAX, |n| group.depth.saturating_add(n));
        let mut groups = Partitioner::default();
        let mut stack = vec![group];
        while let Some(g) = stack.pop() {
            if g.depth >= self.depth_limit || g.states.is_empty() {
                continue;
            }
            legal.clear();
            self.problem.legal_actions(&g.states[0], &mut legal);
            if legal.is_empty() {
                continue;
            }
            if g.depth >= cut {
                let w = crate::math::powi(self.gamma, g.depth as i32) / k;
                let v = self
                    .lower
                    .tail_value(&self.problem, &g.states, &legal)
                    .unwrap_or_else(|| {
                        self.problem.reward_range().0
                            * self.discount_sum(self.depth_limit - g.depth)
                    });
                total.add_scaled(&Reward::scalar(v * g.states.len() as f64), w);
                continue;
            }
            let a = self.lower.action(&self.problem, &g.states, &legal, rng);
            if first.is_none() {
                first = legal.iter().position(|b| *b == a);
            }
            let w = crate::math::powi(self.gamma, g.depth as i32) / k;
            for (s, &sc) in g.states.iter().zip(&g.scen) {
                let st = self
                    .problem
                    .step(s, &a, &mut stream(self.seeds[sc as usize], g.depth));
                total.add_scaled(&st.reward, w);
                groups.push(sc, st.next_state, st.observation, st.terminal);
            }
            stack.extend(groups.finish(g.depth + 1));
        }
        (total, first)
    }

    /// Creates a belief node for `group` below action node `parent` with its initial bounds.
    pub(crate) fn new_node(
        &mut self,
        group: Group<P::State, P::Observation>,
        parent: u32,
        rng: &mut SimRng,
    ) -> u32 {
        let depth = group.depth;
        let left = self.depth_limit.saturating_sub(depth);
        let weight = self.node_weight(group.states.len(), depth);
        let u_mean = if group.states.is_empty() {
            0.0
        } else {
            self.upper.upper_mean(&self.problem, &group.states, left)
        };
        let br_steps = self.discount_sum(left);
        // The closed form reads the group in place; only a simulated default policy needs
        // its own copy of the scenarios.
        let (node, states, (mut l0, default_first)) =
            match self.closed_form_value(&group.states, depth) {
                Some(v) => {
                    let mut node = VNode::new(depth, parent, group.scen);
                    // A lazy default's closed form is only the start: `refine` simulates it.
                    node.refined = !self.lower.is_lazy();
                    (node, group.states, v)
                }
                None => {
                    let node = VNode::new(depth, parent, group.scen.clone());
                    let states = group.states.clone();
                    (node, states, self.simulated_default_value(group, rng))
                }
            };
        self.add_belief_floor(&mut l0, weight, depth);
        let u0 = weight * (u_mean + self.br_range.1 * br_steps) - self.config.lambda;
        let id = self.tree.push_v(node, states);
        let v = &mut self.tree.v[id as usize];
        v.l0 = l0.total();
        v.l0_parts = l0;
        v.lower = v.l0;
        v.lower_parts = l0;
        v.upper = if left == 0 { v.l0 } else { u0.max(v.l0) };
        v.default_first = default_first;
        id
    }

    /// `|Φ_b|/K · γ^Δ(b)` for a node of `n` scenarios at `depth`.
    fn node_weight(&self, n: usize, depth: usize) -> f64 {
        n as f64 / self.seeds.len() as f64 * crate::math::powi(self.gamma, depth as i32)
    }

    /// Adds the belief reward's lower range over the remaining steps to a default policy's
    /// value `l0` (weighted by the node's `weight`), so that it stays a lower bound.
    fn add_belief_floor(&self, l0: &mut Reward, weight: f64, depth: usize) {
        let br_steps = self.discount_sum(self.depth_limit.saturating_sub(depth));
        l0.add_scaled(&Reward::scalar(self.br_range.0 * br_steps), weight);
    }

    /// Lazy default policy ([`DefaultPolicy::is_lazy`]): the first time a trial reaches
    /// node `id`, simulates the policy from its scenarios and raises `ℓ0` (and the bounds
    /// resting on it) where that value is higher. The path's backup carries it up.
    fn refine(&mut self, id: u32, rng: &mut SimRng) {
        let v = &mut self.tree.v[id as usize];
        if v.refined {
            return;
        }
        v.refined = true;
        let (depth, n) = (v.depth, v.scen.len());
        let group = Group {
            observation: None,
            depth,
            scen: v.scen.clone(),
            states: self.tree.states[id as usize].clone(),
        };
        let (mut l0, first) = self.simulated_default_value(group, rng);
        self.add_belief_floor(&mut l0, self.node_weight(n, depth), depth);
        let v = &mut self.tree.v[id as usize];
        if l0.total() <= v.l0 {
            return;
        }
        v.l0 = l0.total();
        v.l0_parts = l0;
        v.default_first = first;
        if v.l0 > v.lower {
            v.lower = v.l0;
            v.lower_parts = l0;
        }
        v.upper = v.upper.max(v.l0);
    }

    /// Expands belief node `id`: every legal action, its scenarios stepped, children grouped
    /// by observation. `root_belief` (at the root only) is used for the belief reward.
    pub(crate) fn expand(
        &mut self,
        id: u32,
        root_belief: Option<&WeightedParticles<P::State>>,
        rng: &mut SimRng,
    ) {
        let k = self.seeds.len() as f64;
        let depth = self.tree.v[id as usize].depth;
        let mut legal = Vec::new();
        self.problem
            .legal_actions(&self.tree.states[id as usize][0], &mut legal);
        let first = self.tree.q.len() as u32;
        let w = crate::math::powi(self.gamma, depth as i32) / k;
        let weight = self.tree.states[id as usize].len() as f64 * w;
        let mut groups = std::mem::take(&mut self.partitioner);
        for a in legal {
            let mut rho = Reward::zero(self.n_comp);
            let node = &self.tree.v[id as usize];
            for (s, &sc) in self.tree.states[id as usize].iter().zip(&node.scen) {
                let st = self
                    .problem
                    .step(s, &a, &mut stream(self.seeds[sc as usize], depth));
                rho.add_scaled(&st.reward, w);
                groups.push(sc, st.next_state, st.observation, st.terminal);
            }
            if let Some(br) = self.belief_reward.clone() {
                let r = match root_belief {
                    Some(b) => br.belief_reward(b, &a),
                    None => br.belief_reward(
                        &WeightedParticles::uniform(self.tree.states[id as usize].clone()),
                        &a,
                    ),
                };
                rho.add_scaled(&r, weight);
            }
            let qi = self.tree.q.len() as u32;
            self.tree.q.push(QNode::new(a, id, rho));
            for g in groups.finish(depth + 1) {
                // `finish` always records the observation.
                let Some(obs) = g.observation.clone() else {
                    continue;
                };
                let c = self.new_node(g, qi, rng);
                self.tree.q[qi as usize].children.push((obs, c));
            }
            let lambda = self.config.lambda;
            self.tree.refresh_q(qi, lambda);
        }
        self.partitioner = groups;
        let v = &mut self.tree.v[id as usize];
        v.first = first;
        v.n = self.tree.q.len() as u32 - first;
        v.expanded = true;
    }

    /// One trial: descend from the root, expanding leaves, then back up. Returns the leaf.
    fn trial(&mut self, rng: &mut SimRng) -> u32 {
        let root_gap = self.tree.v[0].upper - self.tree.v[0].lower;
        let xi_gap = self.config.xi * root_gap;
        let mut cur = 0u32;
        loop {
            let v = &self.tree.v[cur as usize];
            if v.depth >= self.depth_limit {
                break;
            }
            if !v.expanded {
                self.expand(cur, None, rng);
            }
            let Some(qi) = self.tree.best_upper_action(cur) else {
                break;
            };
            self.tree.q[qi as usize].visits += 1;
            let Some(next) = self.tree.best_weu_child(qi, xi_gap, self.seeds.len()) else {
                break;
            };
            cur = next;
            self.refine(cur, rng);
            if self.tree.weu(cur, xi_gap, self.seeds.len()) <= 0.0 {
                break;
            }
        }
        self.tree.backup(cur, self.config.lambda);
        cur
    }

    /// Plans from `belief` (see the module docs).
    ///
    /// Errors: [`PomdpError::EmptyBelief`] without mass, [`PomdpError::NoLegalActions`] if
    /// the first scenario's state has none.
    pub fn plan(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let start = Instant::now();
        let k = self.config.scenarios;
        // Independent draws, not systematic resampling: on a belief whose particles come in
        // a periodic order, evenly spaced pointers alias (a uniform 3-door belief listed
        // 0, 1, 2, 0, … gave K/2 scenarios on two doors and none on the third).
        let sampler = CumulativeSampler::new(belief.weights()).ok_or(PomdpError::EmptyBelief)?;
        let roots: Vec<P::State> = (0..k)
            .map(|_| belief.particles()[sampler.draw(rng)].clone())
            .collect();
        self.depth_limit = self
            .config
            .max_depth
            .unwrap_or_else(|| horizon_depth(self.gamma, self.config.horizon_epsilon));
        self.seeds = (0..k).map(|_| rng.next_u64()).collect();
        self.tree = Tree::default();
        let group = Group {
            observation: None,
            depth: 0,
            scen: (0..k as u32).collect(),
            states: roots,
        };
        let mut legal = Vec::new();
        self.problem.legal_actions(&group.states[0], &mut legal);
        if legal.is_empty() {
            return Err(PomdpError::NoLegalActions);
        }
        self.new_node(group, u32::MAX, rng);
        self.refine(0, rng);
        self.expand(0, Some(belief), rng);
        self.tree.backup(0, self.config.lambda);
        let mut trials = 0u64;
        // Trials are costly (each may expand dozens of nodes), so wall time is checked after
        // every trial, not every 16 as in the UCT planners.
        let budget = self.config.budget;
        let spent = |trials: u64| match budget {
            Budget::WallTime(d) => trials > 0 && start.elapsed() >= d,
            b => b.exhausted(trials, start),
        };
        while !spent(trials) {
            let root = &self.tree.v[0];
            if root.upper - root.lower <= self.config.gap_tolerance {
                break;
            }
            self.trial(rng);
            trials += 1;
        }
        Ok(self.decision(trials, start))
    }

    fn decision(&self, trials: u64, start: Instant) -> Decision<P::Action> {
        let root = &self.tree.v[0];
        let mut actions = Vec::with_capacity(root.n as usize);
        let mut chosen = 0;
        let mut best = f64::NEG_INFINITY;
        for (i, qi) in (root.first..root.first + root.n).enumerate() {
            let q = &self.tree.q[qi as usize];
            if q.lower > best {
                best = q.lower;
                chosen = i;
            }
            actions.push(ActionStats {
                action: q.action.clone(),
                visits: q.visits,
                value: q.lower_parts.total(),
                std_error: None,
                components: q.lower_parts.components()[..self.n_comp].to_vec(),
                tree_values: Vec::new(),
                tree_components: Vec::new(),
            });
        }
        if root.l0 > best
            && let Some(d) = root.default_first
        {
            chosen = d;
        }
        let diagnostics = Diagnostics {
            planner: "despot".into(),
            component_names: self
                .problem
                .reward_component_names()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            chosen,
            simulations: trials,
            tree_nodes: self.tree.v.len(),
            reused_nodes: 0,
            max_depth: self.tree.v.iter().map(|v| v.depth).max().unwrap_or(0),
            exploration: self.config.xi,
            wall_time_ms: start.elapsed().as_secs_f64() * 1e3,
            actions,
        };
        Decision {
            action: diagnostics.actions[chosen].action.clone(),
            diagnostics: Some(diagnostics),
        }
    }
}

impl<P: Pomdp, L: DefaultPolicy<P>, U: UpperBound<P>> Policy<P> for Despot<P, L, U> {
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        self.plan(belief, rng)
    }

    fn name(&self) -> String {
        "despot".into()
    }
}
