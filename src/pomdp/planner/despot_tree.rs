//! The DESPOT's tree: belief nodes with their scenarios and bounds, action nodes, backups.

use crate::pomdp::model::Pomdp;
use crate::pomdp::reward::Reward;
use crate::rng::SimRng;
use std::collections::HashMap;
use std::hash::Hash;

/// Scenario states that share a history (a node, or a group inside a rollout).
pub(crate) struct Group<S, O> {
    /// The observation that led here (`None` at the root).
    pub observation: Option<O>,
    pub depth: usize,
    pub scen: Vec<u32>,
    pub states: Vec<S>,
}

/// The determinised stream of the scenario with seed `seed` at depth `depth`: the same
/// draws whichever action is taken there.
#[inline]
pub(crate) fn stream(seed: u64, depth: usize) -> SimRng {
    SimRng::seed_from_u64(seed ^ (depth as u64 + 1).wrapping_mul(0xA076_1D64_78BD_642F))
}

/// Groups scenario steps that did not end the episode by observation, in first-seen order
/// (so the result never depends on a hash order), each group's scenarios in the order they
/// were pushed. Steps are pushed one at a time as they are simulated, and the groups are
/// allocated at their exact size by [`Self::finish`]: a node's scenarios are stepped for
/// every action of every expansion, and the copies and regrowth of a collect-then-split
/// pass were a fifth of DESPOT's time. Observations are looked up linearly up to 16 groups,
/// hashed beyond. Reusable: `finish` leaves it empty.
pub(crate) struct Partitioner<S, O> {
    observations: Vec<O>,
    counts: Vec<u32>,
    index: HashMap<O, u32>,
    /// (scenario, group, next state) in push order.
    pending: Vec<(u32, u32, S)>,
}

impl<S, O: Clone + Eq + Hash> Default for Partitioner<S, O> {
    fn default() -> Self {
        Self {
            observations: Vec::new(),
            counts: Vec::new(),
            index: HashMap::new(),
            pending: Vec::new(),
        }
    }
}

impl<S, O: Clone + Eq + Hash> Partitioner<S, O> {
    /// Records scenario `sc`'s step unless it was terminal (its reward is the caller's).
    #[inline]
    pub fn push(&mut self, sc: u32, next_state: S, observation: O, terminal: bool) {
        if terminal {
            return;
        }
        let group = self.group_of(observation);
        self.counts[group as usize] += 1;
        self.pending.push((sc, group, next_state));
    }

    fn group_of(&mut self, observation: O) -> u32 {
        let found = if self.observations.len() <= 16 {
            self.observations.iter().position(|o| *o == observation)
        } else {
            if self.index.is_empty() {
                for (i, o) in self.observations.iter().enumerate() {
                    self.index.insert(o.clone(), i as u32);
                }
            }
            self.index.get(&observation).map(|&i| i as usize)
        };
        if let Some(i) = found {
            return i as u32;
        }
        let i = self.observations.len() as u32;
        if !self.index.is_empty() {
            self.index.insert(observation.clone(), i);
        }
        self.observations.push(observation);
        self.counts.push(0);
        i
    }

    /// The groups at `depth`, in first-seen order; empties the partitioner.
    pub fn finish(&mut self, depth: usize) -> Vec<Group<S, O>> {
        if self.observations.len() == 1 {
            // The common case (an action whose observation tells nothing): one group,
            // built by two straight copies.
            let group = Group {
                observation: self.observations.pop(),
                depth,
                scen: self.pending.iter().map(|p| p.0).collect(),
                states: self.pending.drain(..).map(|p| p.2).collect(),
            };
            self.counts.clear();
            self.index.clear();
            return vec![group];
        }
        let mut groups: Vec<Group<S, O>> = self
            .observations
            .drain(..)
            .zip(&self.counts)
            .map(|(o, &n)| Group {
                observation: Some(o),
                depth,
                scen: Vec::with_capacity(n as usize),
                states: Vec::with_capacity(n as usize),
            })
            .collect();
        for (sc, g, s) in self.pending.drain(..) {
            let g = &mut groups[g as usize];
            g.scen.push(sc);
            g.states.push(s);
        }
        self.counts.clear();
        self.index.clear();
        groups
    }
}

/// A belief node. Bounds are weighted (`|Φ_b|/K · γ^Δ(b)`) and regularised, in root units.
pub(crate) struct VNode {
    pub depth: usize,
    /// Parent action node (`u32::MAX` at the root).
    pub parent: u32,
    pub scen: Vec<u32>,
    pub first: u32,
    pub n: u32,
    pub expanded: bool,
    /// The default policy's value `ℓ0(b)`, and split by component.
    pub l0: f64,
    pub l0_parts: Reward,
    pub lower: f64,
    /// Components of the policy that attains `lower` (unregularised).
    pub lower_parts: Reward,
    pub upper: f64,
    /// Index among this node's actions of the default policy's first action.
    pub default_first: Option<usize>,
    /// `ℓ0` is final: the default policy was simulated, or it is not lazy
    /// ([`DefaultPolicy::is_lazy`](super::bounds::DefaultPolicy::is_lazy)).
    pub refined: bool,
}

impl VNode {
    pub fn new(depth: usize, parent: u32, scen: Vec<u32>) -> Self {
        Self {
            depth,
            parent,
            scen,
            first: 0,
            n: 0,
            expanded: false,
            l0: 0.0,
            l0_parts: Reward::default(),
            lower: 0.0,
            lower_parts: Reward::default(),
            upper: 0.0,
            default_first: None,
            refined: true,
        }
    }
}

/// An action node: its weighted step reward `ρ` (without λ) and its children.
pub(crate) struct QNode<A, O> {
    pub action: A,
    pub parent: u32,
    pub rho: Reward,
    pub children: Vec<(O, u32)>,
    pub lower: f64,
    pub lower_parts: Reward,
    pub upper: f64,
    /// Trials that chose this action.
    pub visits: u32,
}

impl<A, O> QNode<A, O> {
    pub fn new(action: A, parent: u32, rho: Reward) -> Self {
        Self {
            action,
            parent,
            rho,
            children: Vec::new(),
            lower: 0.0,
            lower_parts: rho,
            upper: 0.0,
            visits: 0,
        }
    }
}

pub(crate) struct Tree<P: Pomdp> {
    pub v: Vec<VNode>,
    /// States of belief node `i`, parallel to `v[i].scen`.
    pub states: Vec<Vec<P::State>>,
    pub q: Vec<QNode<P::Action, P::Observation>>,
}

impl<P: Pomdp> Default for Tree<P> {
    fn default() -> Self {
        Self {
            v: Vec::new(),
            states: Vec::new(),
            q: Vec::new(),
        }
    }
}

impl<P: Pomdp> Tree<P> {
    pub fn push_v(&mut self, node: VNode, states: Vec<P::State>) -> u32 {
        self.v.push(node);
        self.states.push(states);
        self.v.len() as u32 - 1
    }

    /// `ρ(b,a) − λ + Σ_z` children's bounds.
    pub fn refresh_q(&mut self, qi: u32, lambda: f64) {
        let q = &self.q[qi as usize];
        let base = q.rho.total() - lambda;
        let (mut lo, mut up, mut parts) = (base, base, q.rho);
        for (_, c) in &q.children {
            let v = &self.v[*c as usize];
            lo += v.lower;
            up += v.upper;
            parts.add_scaled(&v.lower_parts, 1.0);
        }
        let q = &mut self.q[qi as usize];
        q.lower = lo;
        q.upper = up;
        q.lower_parts = parts;
    }

    /// `max(ℓ0, max_a ·)` for both bounds of an expanded node.
    fn refresh_v(&mut self, id: u32) {
        let v = &self.v[id as usize];
        if !v.expanded || v.n == 0 {
            return;
        }
        let (mut lo, mut parts, mut up) = (v.l0, v.l0_parts, v.l0);
        for qi in v.first..v.first + v.n {
            let q = &self.q[qi as usize];
            if q.lower > lo {
                lo = q.lower;
                parts = q.lower_parts;
            }
            up = up.max(q.upper);
        }
        let v = &mut self.v[id as usize];
        v.lower = lo;
        v.lower_parts = parts;
        v.upper = up;
    }

    /// Backs the bounds up from belief node `id` to the root.
    pub fn backup(&mut self, mut id: u32, lambda: f64) {
        loop {
            self.refresh_v(id);
            let qi = self.v[id as usize].parent;
            if qi == u32::MAX {
                return;
            }
            self.refresh_q(qi, lambda);
            id = self.q[qi as usize].parent;
        }
    }

    /// Weighted excess uncertainty `μ − ℓ − ξ·ε(b0)·|Φ_b|/K` (`xi_gap = ξ·ε(b0)`).
    pub fn weu(&self, id: u32, xi_gap: f64, k: usize) -> f64 {
        let v = &self.v[id as usize];
        v.upper - v.lower - xi_gap * v.scen.len() as f64 / k as f64
    }

    /// The action of highest upper bound (first of equals).
    pub fn best_upper_action(&self, id: u32) -> Option<u32> {
        let v = &self.v[id as usize];
        let mut best: Option<(f64, u32)> = None;
        for qi in v.first..v.first + v.n {
            let u = self.q[qi as usize].upper;
            if best.is_none_or(|(b, _)| u > b) {
                best = Some((u, qi));
            }
        }
        best.map(|(_, qi)| qi)
    }

    /// The child of largest weighted excess uncertainty (first of equals).
    pub fn best_weu_child(&self, qi: u32, xi_gap: f64, k: usize) -> Option<u32> {
        let mut best: Option<(f64, u32)> = None;
        for (_, c) in &self.q[qi as usize].children {
            let e = self.weu(*c, xi_gap, k);
            if best.is_none_or(|(b, _)| e > b) {
                best = Some((e, *c));
            }
        }
        best.map(|(_, c)| c)
    }
}

#[cfg(test)]
mod tests {
    use super::Partitioner;

    /// Pushes `(scenario, observation, terminal)` and returns each group's observation and
    /// scenarios (states are the scenario numbers times 10).
    fn grouped(steps: &[(u32, u32, bool)]) -> Vec<(u32, Vec<u32>, Vec<u32>)> {
        let mut p = Partitioner::default();
        for &(sc, o, t) in steps {
            p.push(sc, sc * 10, o, t);
        }
        p.finish(3)
            .into_iter()
            .map(|g| {
                assert_eq!(g.depth, 3);
                assert_eq!(g.scen.capacity(), g.scen.len(), "exact allocation");
                (g.observation.unwrap(), g.scen, g.states)
            })
            .collect()
    }

    #[test]
    fn groups_come_in_first_seen_order_and_skip_terminal_steps() {
        let g = grouped(&[(0, 7, false), (1, 5, false), (2, 7, true), (3, 7, false)]);
        assert_eq!(
            g,
            vec![(7, vec![0, 3], vec![0, 30]), (5, vec![1], vec![10])]
        );
    }

    /// Past 16 groups lookups go through a hash map; the order must still be first-seen,
    /// and a reused partitioner must not remember the last call's observations.
    #[test]
    fn many_groups_keep_first_seen_order_and_reuse_starts_empty() {
        let steps: Vec<(u32, u32, bool)> = (0..60).map(|i| (i, 100 - (i % 30), false)).collect();
        let mut p = Partitioner::default();
        for &(sc, o, t) in &steps {
            p.push(sc, sc, o, t);
        }
        let first = p.finish(1);
        assert_eq!(first.len(), 30);
        for (i, g) in first.iter().enumerate() {
            assert_eq!(g.observation, Some(100 - i as u32));
            assert_eq!(g.scen, vec![i as u32, i as u32 + 30]);
        }
        // 20 groups again (hashed past 16), seen in another order than before.
        let order: Vec<u32> = (0..20).map(|i| 71 + (i * 7) % 20).collect();
        for (sc, &o) in order.iter().enumerate() {
            p.push(sc as u32, sc as u32, o, false);
            p.push(sc as u32 + 100, 0, o, false);
        }
        let again = p.finish(2);
        let obs: Vec<u32> = again.iter().map(|g| g.observation.unwrap()).collect();
        assert_eq!(obs, order);
        assert!(again.iter().all(|g| g.scen.len() == 2));
    }
}
