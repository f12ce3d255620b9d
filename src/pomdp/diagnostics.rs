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
            tree_values: Vec::new(),
            tree_components: Vec::new(),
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
    /// With several independent trees: this action's mean in each tree, in tree order
    /// (empty otherwise). Two actions' values from the same tree are paired (a tree may
    /// compare its arms on common random numbers), so the spread of their per-tree
    /// differences is the error of their difference; see [`ActionStats::difference_std_error`].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub tree_values: Vec<f64>,
    /// Like `tree_values`, per reward component: `tree_components[tree][component]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub tree_components: Vec<Vec<f64>>,
}

impl<A> ActionStats<A> {
    /// Standard error of `self.value − other.value`. Paired over the trees when both carry
    /// per-tree values from the same trees (sd of the per-tree differences / √trees);
    /// otherwise from the two standard errors as if independent. `None` without them.
    pub fn difference_std_error(&self, other: &ActionStats<A>) -> Option<f64> {
        paired_std_error(&self.tree_values, &other.tree_values).or_else(|| {
            let (a, b) = (self.std_error?, other.std_error?);
            Some((a * a + b * b).sqrt())
        })
    }

    /// Standard error of the difference in reward component `i`, paired over the trees;
    /// `None` without per-tree components (a single tree has no spread to measure).
    pub fn component_difference_std_error(&self, other: &ActionStats<A>, i: usize) -> Option<f64> {
        let pick =
            |t: &[Vec<f64>]| -> Option<Vec<f64>> { t.iter().map(|c| c.get(i).copied()).collect() };
        paired_std_error(
            &pick(&self.tree_components)?,
            &pick(&other.tree_components)?,
        )
    }
}

/// sd(x − y) / √n over paired samples; `None` below two pairs or with unequal lengths.
fn paired_std_error(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() < 2 || x.len() != y.len() {
        return None;
    }
    let d: Vec<f64> = x.iter().zip(y).map(|(a, b)| a - b).collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0);
    Some((var / n).sqrt())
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
