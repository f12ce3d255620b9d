//! What a decision reports about itself: serialisable for logs.

use serde::{Serialize, Serializer};
use std::fmt::Debug;

/// Statistics of the root actions, in order, and the index of the best visited one (the
/// first of equals; 0 if none was visited). Shared by the planners so they report alike.
pub(crate) fn root_stats<'a, A: Clone + 'a>(
    actions: impl Iterator<Item = (&'a A, u32, f64, f64, &'a crate::pomdp::reward::Reward)>,
    n_comp: usize,
) -> (usize, Vec<ActionStats<A>>) {
    let mut chosen = 0usize;
    let mut best = f64::NEG_INFINITY;
    let mut out = Vec::new();
    for (i, (action, visits, value, m2, parts)) in actions.enumerate() {
        if visits > 0 && value > best {
            best = value;
            chosen = i;
        }
        out.push(ActionStats {
            action: action.clone(),
            visits,
            value,
            std_error: crate::pomdp::planner::std_error(visits, m2),
            components: parts.components()[..n_comp.min(parts.len())].to_vec(),
        });
    }
    (chosen, out)
}

fn debug_string<A: Debug, S: Serializer>(a: &A, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(&format!("{a:?}"))
}

/// Statistics of one root action. `action` serialises as its `Debug` text.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(bound(serialize = "A: Debug"))]
pub struct ActionStats<A> {
    #[serde(serialize_with = "debug_string")]
    pub action: A,
    /// Simulations that tried this action at the root.
    pub visits: u32,
    /// Estimated discounted return Q(b, a) (mean over visits; 0 if never visited).
    pub value: f64,
    /// Standard error of `value` from the spread of the returns seen (`None` below two
    /// visits; see [`std_error`](crate::pomdp::planner::std_error)).
    pub std_error: Option<f64>,
    /// `value` split by reward component (same order as `Diagnostics::component_names`);
    /// sums to `value` up to rounding.
    pub components: Vec<f64>,
}

/// Diagnostics of one planning call.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(bound(serialize = "A: Debug"))]
pub struct Diagnostics<A> {
    /// "pomcp", "pft-dpw", "playback", ...
    pub planner: String,
    pub component_names: Vec<String>,
    /// Root actions in the order the problem listed them.
    pub actions: Vec<ActionStats<A>>,
    /// Index into `actions` of the chosen action.
    pub chosen: usize,
    /// Simulations run in this call.
    pub simulations: u64,
    /// Belief nodes in the tree after planning (reused ones included).
    pub tree_nodes: usize,
    /// Belief nodes carried over from the previous call by tree reuse.
    pub reused_nodes: usize,
    /// Deepest belief node below the root (root = 0).
    pub max_depth: usize,
    /// Exploration constant used.
    pub exploration: f64,
    pub wall_time_ms: f64,
}

impl<A> Diagnostics<A> {
    /// Stats of the chosen action, if any.
    pub fn chosen_stats(&self) -> Option<&ActionStats<A>> {
        self.actions.get(self.chosen)
    }

    /// Value of component `name` for each root action (in `actions` order), or `None` if the
    /// problem has no component of that name.
    pub fn component_values(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.component_names.iter().position(|n| n == name)?;
        Some(
            self.actions
                .iter()
                .map(|a| a.components.get(i).copied().unwrap_or(0.0))
                .collect(),
        )
    }
}
