//! POMCP (Silver & Veness 2010): PO-UCT over action–observation histories, states sampled
//! from the root belief, values estimated by rollouts.

use crate::pomdp::belief::{CumulativeSampler, WeightedParticles};
use crate::pomdp::diagnostics::{Diagnostics, root_stats};
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::{Pomdp, component_count};
use crate::pomdp::planner::rollout::{RolloutPolicy, UniformRollout, rollout};
use crate::pomdp::planner::{Budget, auto_exploration, horizon_depth, push_return, ucb1};
use crate::pomdp::policy::{Decision, Policy};
use crate::pomdp::reward::{BeliefReward, Reward};
use crate::rng::SimRng;
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// POMCP settings. `Default` gives 1000 simulations, automatic exploration constant and
/// depth, and tree reuse.
#[derive(Clone, Debug, PartialEq)]
pub struct PomcpConfig {
    pub budget: Budget,
    /// UCB constant `c` in `Q + c·sqrt(ln N(h) / N(ha))`. `None`: [`auto_exploration`]
    /// (reward range span).
    pub exploration: Option<f64>,
    /// Depth (tree + rollout) of a simulation. `None`: [`horizon_depth`]`(γ, horizon_epsilon)`.
    pub max_depth: Option<usize>,
    /// Used when `max_depth` is `None`: simulate until `γ^d < horizon_epsilon`.
    pub horizon_epsilon: f64,
    /// Keep the subtree of the taken action and received observation between decisions
    /// (its statistics; root states are always drawn from the belief given to `decide`).
    pub tree_reuse: bool,
    /// Cap on the states stored per node for belief rewards (only stored when a belief
    /// reward is set).
    pub max_node_particles: usize,
    /// UCB constant at the root only. `None`: the same as `exploration`. The root's
    /// statistics choose the action (simple regret matters there, cumulative regret below;
    /// Tolpin & Shimony 2012), so a larger root constant spreads simulations over the root
    /// actions and keeps a close runner-up from being starved on a few unlucky returns.
    /// Hazard: too large wastes simulations on clearly bad root actions.
    pub root_exploration: Option<f64>,
    /// Pick the root action first, then draw its state from the belief along a per-action
    /// low-discrepancy (golden-ratio) sequence instead of independently. Each action's
    /// states are then a stratified sample of the belief (unbiased: every draw is still
    /// distributed as the belief), which removes most of the root-sampling noise from its
    /// value, e.g. the ±100 of a door opened at 97% certainty. Costs nothing.
    pub stratified_root: bool,
}

impl Default for PomcpConfig {
    fn default() -> Self {
        Self {
            budget: Budget::Simulations(1000),
            exploration: None,
            max_depth: None,
            horizon_epsilon: 0.01,
            tree_reuse: true,
            max_node_particles: 4096,
            root_exploration: None,
            stratified_root: true,
        }
    }
}

impl PomcpConfig {
    pub fn with_simulations(n: u64) -> Self {
        Self {
            budget: Budget::Simulations(n),
            ..Self::default()
        }
    }
}

struct VNode<S> {
    visits: u32,
    first: u32,
    n: u32,
    expanded: bool,
    depth: u32,
    particles: Vec<S>,
}

struct QNode<A, O> {
    action: A,
    visits: u32,
    q: f64,
    /// Sum of squared deviations of the returns from `q` (Welford).
    m2: f64,
    parts: Reward,
    children: Vec<(O, u32)>,
    rho: Reward,
    /// Bag size when `rho` was last evaluated; 0: never; `usize::MAX`: frozen (root).
    rho_at: usize,
}

/// Children per action node above which observation lookup goes through a hash map.
const LINEAR_LOOKUP: usize = 16;

struct Tree<P: Pomdp> {
    v: Vec<VNode<P::State>>,
    q: Vec<QNode<P::Action, P::Observation>>,
    index: HashMap<(u32, P::Observation), u32>,
}

impl<P: Pomdp> Tree<P> {
    fn new() -> Self {
        Self {
            v: Vec::new(),
            q: Vec::new(),
            index: HashMap::new(),
        }
    }

    fn clear(&mut self) {
        self.v.clear();
        self.q.clear();
        self.index.clear();
    }

    fn new_node(&mut self, depth: u32) -> u32 {
        self.v.push(VNode {
            visits: 0,
            first: 0,
            n: 0,
            expanded: false,
            depth,
            particles: Vec::new(),
        });
        (self.v.len() - 1) as u32
    }

    fn child(&self, qi: u32, o: &P::Observation) -> Option<u32> {
        let ch = &self.q[qi as usize].children;
        if ch.len() <= LINEAR_LOOKUP {
            ch.iter().find(|(co, _)| co == o).map(|(_, c)| *c)
        } else {
            self.index.get(&(qi, o.clone())).copied()
        }
    }

    fn add_child(&mut self, qi: u32, o: P::Observation, c: u32) {
        let ch = &mut self.q[qi as usize].children;
        ch.push((o, c));
        if ch.len() == LINEAR_LOOKUP + 1 {
            for (co, cc) in ch.iter() {
                self.index.insert((qi, co.clone()), *cc);
            }
        } else if ch.len() > LINEAR_LOOKUP + 1
            && let Some((co, cc)) = ch.last()
        {
            self.index.insert((qi, co.clone()), *cc);
        }
    }

    /// Keeps only the subtree under `root`, renumbered with `root` as node 0.
    fn keep_subtree(&mut self, root: u32) {
        let old_v = std::mem::take(&mut self.v);
        let old_q = std::mem::take(&mut self.q);
        self.index.clear();
        let mut order = vec![root];
        let mut i = 0;
        while i < order.len() {
            let vn = &old_v[order[i] as usize];
            if vn.expanded {
                for qi in vn.first..vn.first + vn.n {
                    order.extend(old_q[qi as usize].children.iter().map(|(_, c)| *c));
                }
            }
            i += 1;
        }
        let mut remap = vec![u32::MAX; old_v.len()];
        for (new, old) in order.iter().enumerate() {
            remap[*old as usize] = new as u32;
        }
        let base_depth = old_v[root as usize].depth;
        let mut old_v: Vec<Option<VNode<P::State>>> = old_v.into_iter().map(Some).collect();
        let mut old_q: Vec<Option<QNode<P::Action, P::Observation>>> =
            old_q.into_iter().map(Some).collect();
        for old in &order {
            let Some(mut vn) = old_v[*old as usize].take() else {
                continue;
            };
            let (first, n) = (vn.first, vn.n);
            vn.first = self.q.len() as u32;
            vn.depth -= base_depth;
            for qi in first..first + n {
                if let Some(mut qn) = old_q[qi as usize].take() {
                    for (_, c) in &mut qn.children {
                        *c = remap[*c as usize];
                    }
                    let new_qi = self.q.len() as u32;
                    if qn.children.len() > LINEAR_LOOKUP {
                        for (co, cc) in &qn.children {
                            self.index.insert((new_qi, co.clone()), *cc);
                        }
                    }
                    self.q.push(qn);
                }
            }
            self.v.push(vn);
        }
    }
}

/// The POMCP planner. Owns its problem (clone it, or implement [`Pomdp`] for a cheap handle).
///
/// Hazards: with [`Budget::WallTime`] decisions are not reproducible. Legal actions of a
/// node are those of the first state that reached it (see [`Pomdp::legal_actions`]). The
/// returned action is the root action of highest mean value among those visited.
///
/// Rollout-policy hooks (see [`RolloutPolicy`]): `begin_search` sees the root belief each
/// decision; with `follows_tree` the policy is started once per simulation at the root and
/// observes every tree step, so leaf rollouts and `prior`s continue from the simulated
/// history; `prior` gives an expanded action `(N_init, V_init)` (counted in its visits, so in
/// [`ActionStats::visits`] too; `V_init` is booked on the first reward component). An action
/// with a prior is not forced to be tried once, which is what keeps Tiger's exploratory door
/// openings out of the mean backups.
pub struct Pomcp<P: Pomdp, R = UniformRollout> {
    problem: P,
    config: PomcpConfig,
    rollout: R,
    belief_reward: Option<Arc<dyn BeliefReward<P::State, P::Action>>>,
    tree: Tree<P>,
    next_root: Option<u32>,
    has_tree: bool,
    n_comp: usize,
    buf: Vec<P::Action>,
    /// Per root action: stratified draws so far and the sequence's random offset.
    root_draws: Vec<(u64, f64)>,
    // Per-decision constants.
    c: f64,
    c_root: f64,
    max_depth: usize,
    gamma: f64,
    /// `rollout.follows_tree()`, read once per decision.
    follows: bool,
}

impl<P: Pomdp> Pomcp<P, UniformRollout> {
    /// POMCP with uniformly random rollouts.
    pub fn new(problem: P, config: PomcpConfig) -> Result<Self, PomdpError> {
        Self::with_rollout(problem, config, UniformRollout)
    }
}

impl<P: Pomdp, R: RolloutPolicy<P::State, P::Action, P::Observation>> Pomcp<P, R> {
    /// POMCP with a custom rollout policy. Errors on an invalid configuration.
    pub fn with_rollout(problem: P, config: PomcpConfig, rollout: R) -> Result<Self, PomdpError> {
        config.budget.validate()?;
        if let Some(c) = config.exploration
            && !(c.is_finite() && c >= 0.0)
        {
            return Err(PomdpError::InvalidConfig(format!(
                "exploration constant {c}"
            )));
        }
        if config.max_depth == Some(0) {
            return Err(PomdpError::InvalidConfig("max_depth 0".into()));
        }
        let n_comp = component_count(&problem);
        let gamma = problem.discount();
        if !(gamma > 0.0 && gamma <= 1.0) {
            return Err(PomdpError::InvalidConfig(format!(
                "discount {gamma} not in (0, 1]"
            )));
        }
        Ok(Self {
            problem,
            config,
            rollout,
            belief_reward: None,
            tree: Tree::new(),
            next_root: None,
            has_tree: false,
            n_comp,
            buf: Vec::new(),
            root_draws: Vec::new(),
            c: 1.0,
            c_root: 1.0,
            max_depth: 1,
            gamma,
            follows: false,
        })
    }

    /// Adds a belief-dependent reward term (see [`BeliefReward`] for how POMCP approximates it).
    pub fn with_belief_reward(mut self, br: Arc<dyn BeliefReward<P::State, P::Action>>) -> Self {
        self.belief_reward = Some(br);
        self
    }

    pub fn problem(&self) -> &P {
        &self.problem
    }

    pub fn config(&self) -> &PomcpConfig {
        &self.config
    }

    /// Changes the budget for later decisions.
    pub fn set_budget(&mut self, budget: Budget) -> Result<(), PomdpError> {
        budget.validate()?;
        self.config.budget = budget;
        Ok(())
    }

    /// Belief nodes currently in the tree.
    pub fn tree_size(&self) -> usize {
        self.tree.v.len()
    }

    fn expand(&mut self, node: u32, s: &P::State) {
        self.buf.clear();
        self.problem.legal_actions(s, &mut self.buf);
        let first = self.tree.q.len() as u32;
        let mut prior_visits = 0u32;
        for a in self.buf.drain(..) {
            let (visits, q) = match self.rollout.prior(s, &a) {
                Some((n, v)) if n > 0 && v.is_finite() => (n, v),
                _ => (0, 0.0),
            };
            prior_visits += visits;
            // A prior value is booked on the first component so that components still sum
            // to the value.
            let mut parts = Reward::zero(self.n_comp);
            if visits > 0 {
                parts = parts.with(0, q);
            }
            self.tree.q.push(QNode {
                action: a,
                visits,
                q,
                m2: 0.0,
                parts,
                children: Vec::new(),
                rho: Reward::zero(self.n_comp),
                rho_at: 0,
            });
        }
        let v = &mut self.tree.v[node as usize];
        v.first = first;
        v.n = self.tree.q.len() as u32 - first;
        v.expanded = true;
        v.visits += prior_visits;
    }

    #[inline]
    fn select(&self, node: u32, c: f64) -> u32 {
        let v = &self.tree.v[node as usize];
        ucb1(v.first, v.n, v.visits, c, |qi| {
            let q = &self.tree.q[qi as usize];
            (q.visits, q.q)
        })
    }

    fn node_rho(&mut self, node: u32, qi: u32, s: &P::State) -> Reward {
        let Some(br) = self.belief_reward.as_ref() else {
            return Reward::zero(self.n_comp);
        };
        let qn = &self.tree.q[qi as usize];
        let bag = &self.tree.v[node as usize].particles;
        if qn.rho_at == usize::MAX || (qn.rho_at > 0 && bag.len() < 2 * qn.rho_at) {
            return qn.rho;
        }
        let belief = if bag.is_empty() {
            WeightedParticles::uniform(vec![s.clone()])
        } else {
            WeightedParticles::uniform(bag.clone())
        };
        let rho = br.belief_reward(&belief, &qn.action);
        let qn = &mut self.tree.q[qi as usize];
        qn.rho = rho;
        qn.rho_at = belief.len();
        rho
    }

    fn simulate(&mut self, s: P::State, node: u32, depth: usize, rng: &mut SimRng) -> Reward {
        if depth >= self.max_depth {
            return Reward::zero(self.n_comp);
        }
        if !self.tree.v[node as usize].expanded {
            self.expand(node, &s);
        }
        if self.tree.v[node as usize].n == 0 {
            return Reward::zero(self.n_comp);
        }
        let qi = self.select(node, self.c);
        self.descend(s, node, qi, depth, rng)
    }

    /// One simulation step from `node` in state `s` through its action node `qi`.
    fn descend(
        &mut self,
        s: P::State,
        node: u32,
        qi: u32,
        depth: usize,
        rng: &mut SimRng,
    ) -> Reward {
        let st = self.problem.step(&s, &self.tree.q[qi as usize].action, rng);
        if self.follows && !st.terminal {
            self.rollout
                .observe(&self.tree.q[qi as usize].action, &st.observation);
        }
        let mut ret = st.reward;
        if self.belief_reward.is_some() {
            let rho = self.node_rho(node, qi, &s);
            ret.add_scaled(&rho, 1.0);
        }
        if !st.terminal {
            let store = self.belief_reward.is_some();
            let future = match self.tree.child(qi, &st.observation) {
                Some(c) => {
                    let bag = &mut self.tree.v[c as usize].particles;
                    if store && bag.len() < self.config.max_node_particles {
                        bag.push(st.next_state.clone());
                    }
                    self.simulate(st.next_state, c, depth + 1, rng)
                }
                None => {
                    let c = self.tree.new_node(depth as u32 + 1);
                    if store {
                        self.tree.v[c as usize]
                            .particles
                            .push(st.next_state.clone());
                    }
                    self.tree.add_child(qi, st.observation, c);
                    rollout(
                        &self.problem,
                        &mut self.rollout,
                        None,
                        &st.next_state,
                        depth + 1,
                        self.max_depth,
                        self.n_comp,
                        &mut self.buf,
                        rng,
                        !self.follows,
                    )
                }
            };
            ret.add_scaled(&future, self.gamma);
        }
        self.tree.v[node as usize].visits += 1;
        let qn = &mut self.tree.q[qi as usize];
        qn.visits += 1;
        let step = 1.0 / qn.visits as f64;
        push_return(qn.visits, &mut qn.q, &mut qn.m2, ret.total());
        qn.parts.move_towards(&ret, step);
        ret
    }

    /// Plans from `belief` and returns the best root action with diagnostics.
    ///
    /// Errors: [`PomdpError::EmptyBelief`] without mass, [`PomdpError::NoLegalActions`] if the
    /// sampled root state has none.
    pub fn plan(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        let start = Instant::now();
        let sampler = CumulativeSampler::new(belief.weights()).ok_or(PomdpError::EmptyBelief)?;
        self.c = self
            .config
            .exploration
            .unwrap_or_else(|| auto_exploration(&self.problem, self.belief_reward.as_deref()));
        self.c_root = self.config.root_exploration.unwrap_or(self.c);
        self.max_depth = self
            .config
            .max_depth
            .unwrap_or_else(|| horizon_depth(self.gamma, self.config.horizon_epsilon));

        match (
            self.config.tree_reuse && self.has_tree,
            self.next_root.take(),
        ) {
            (true, Some(r)) => self.tree.keep_subtree(r),
            _ => self.tree.clear(),
        }
        if self.tree.v.is_empty() {
            self.tree.new_node(0);
        }
        let reused = self.tree.v.len() - 1;
        self.tree.v[0].particles.clear();
        self.has_tree = true;
        self.rollout.begin_search(belief);
        self.follows = self.rollout.follows_tree();
        if !self.tree.v[0].expanded {
            let s = belief.particles()[sampler.draw(rng)].clone();
            if self.follows {
                self.rollout.start(&s);
            }
            self.expand(0, &s);
        }
        let (first, n) = (self.tree.v[0].first, self.tree.v[0].n);
        if n == 0 {
            self.has_tree = false;
            return Err(PomdpError::NoLegalActions);
        }
        if let Some(br) = self.belief_reward.clone() {
            for qi in first..first + n {
                let qn = &mut self.tree.q[qi as usize];
                qn.rho = br.belief_reward(belief, &qn.action);
                qn.rho_at = usize::MAX;
            }
        }

        self.root_draws.clear();
        for _ in 0..n {
            self.root_draws.push((0, rng.next_f64()));
        }
        // Golden-ratio conjugate: consecutive multiples mod 1 stay evenly spread.
        const WEYL: f64 = 0.618_033_988_749_894_9;
        let mut sims = 0u64;
        while !self.config.budget.exhausted(sims, start) {
            let qi = self.select(0, self.c_root);
            let i = if self.config.stratified_root {
                let (k, offset) = &mut self.root_draws[(qi - first) as usize];
                let u = (*offset + *k as f64 * WEYL).fract();
                *k += 1;
                sampler.index_at(u)
            } else {
                sampler.draw(rng)
            };
            let s = belief.particles()[i].clone();
            if self.follows {
                self.rollout.start(&s);
            }
            self.descend(s, 0, qi, 0, rng);
            sims += 1;
        }

        let (chosen, actions) = root_stats(
            (first..first + n).map(|qi| {
                let qn = &self.tree.q[qi as usize];
                (&qn.action, qn.visits, qn.q, qn.m2, &qn.parts)
            }),
            self.n_comp,
        );
        let diagnostics = Diagnostics {
            planner: "pomcp".into(),
            component_names: self
                .problem
                .reward_component_names()
                .iter()
                .map(|s| s.to_string())
                .collect(),
            chosen,
            simulations: sims,
            tree_nodes: self.tree.v.len(),
            reused_nodes: reused,
            max_depth: self
                .tree
                .v
                .iter()
                .map(|v| v.depth as usize)
                .max()
                .unwrap_or(0),
            exploration: self.c,
            wall_time_ms: start.elapsed().as_secs_f64() * 1e3,
            actions,
        };
        Ok(Decision {
            action: diagnostics.actions[chosen].action.clone(),
            diagnostics: Some(diagnostics),
        })
    }

    /// Moves the root to the node reached by `action` then `observation` (used by the next
    /// `plan` if tree reuse is on). An unseen branch discards the tree.
    pub fn advance(&mut self, action: &P::Action, observation: &P::Observation) {
        self.next_root = None;
        if !self.has_tree || self.tree.v.is_empty() {
            return;
        }
        let root = &self.tree.v[0];
        if !root.expanded {
            return;
        }
        for qi in root.first..root.first + root.n {
            if self.tree.q[qi as usize].action == *action {
                self.next_root = self.tree.child(qi, observation);
                return;
            }
        }
    }

    /// Drops the tree.
    pub fn clear(&mut self) {
        self.tree.clear();
        self.has_tree = false;
        self.next_root = None;
    }
}

impl<P: Pomdp, R: RolloutPolicy<P::State, P::Action, P::Observation>> Policy<P> for Pomcp<P, R> {
    fn decide(
        &mut self,
        belief: &WeightedParticles<P::State>,
        rng: &mut SimRng,
    ) -> Result<Decision<P::Action>, PomdpError> {
        self.plan(belief, rng)
    }

    fn update(&mut self, action: &P::Action, observation: &P::Observation) {
        self.advance(action, observation);
    }

    fn reset(&mut self) {
        self.clear();
    }

    fn name(&self) -> String {
        "pomcp".into()
    }
}
