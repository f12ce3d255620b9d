//! The DESPOT's tree: belief nodes with their scenarios and bounds, action nodes, backups.

use crate::pomdp::model::{Pomdp, Step};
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

/// Groups steps that did not end the episode by observation, in first-seen order (so the
/// result never depends on a hash order). Linear lookup up to 16 groups, hashed beyond.
pub(crate) fn partition<S, O: Clone + Eq + Hash>(
    steps: Vec<(u32, Step<S, O>)>,
    depth: usize,
) -> Vec<Group<S, O>> {
    let mut groups: Vec<Group<S, O>> = Vec::new();
    let mut index: HashMap<O, usize> = HashMap::new();
    for (sc, st) in steps {
        if st.terminal {
            continue;
        }
        let found = if groups.len() <= 16 {
            groups
                .iter()
                .position(|g| g.observation.as_ref() == Some(&st.observation))
        } else {
            if index.is_empty() {
                for (i, g) in groups.iter().enumerate() {
                    if let Some(o) = &g.observation {
                        index.insert(o.clone(), i);
                    }
                }
            }
            index.get(&st.observation).copied()
        };
        match found {
            Some(i) => {
                groups[i].scen.push(sc);
                groups[i].states.push(st.next_state);
            }
            None => {
                if !index.is_empty() {
                    index.insert(st.observation.clone(), groups.len());
                }
                groups.push(Group {
                    observation: Some(st.observation),
                    depth,
                    scen: vec![sc],
                    states: vec![st.next_state],
                });
            }
        }
    }
    groups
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
