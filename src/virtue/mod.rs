//! The robot's values, and nothing else: Target-Centered Virtue Ethics as a type.
//!
//! A virtue ([`Virtue`]) is declared by TCVE's four parts (Table I of the seed paper):
//!
//! | TCVE | POMDP | here |
//! |---|---|---|
//! | field | state subset S_v ⊆ S | [`Virtue::field`] names it; [`Virtue::basis`] reads only it |
//! | basis | E_b[f(S_v)] | [`Virtue::basis`] is f; [`expected_basis`] takes the expectation over the belief |
//! | mode | actions a ∈ A | [`Virtue::in_mode`]: the actions through which the virtue acts |
//! | target | R(E_b[f(S_v)], a) | [`Virtue::target`]: the reward, evaluated on the belief |
//!
//! [`ValuedTask`] adds the weighted virtue rewards to the value-neutral task model:
//! R = R_T + Σ_i w_i·R_Vi, with each w_i·R_Vi a reward component of its own (so every decision
//! can say which term made it win, see [`explain`]). Adding a virtue is one new file with a
//! type implementing [`Virtue`], and one line in [`virtue_by_name`].

mod condition;
mod explain;
mod generosity;
mod honesty;
mod targets;
mod valued;

pub use condition::{Condition, ConditionError, load_conditions};
pub use explain::{
    Comparison, DECIDED_AT_STD_ERRORS, Explanation, compare_with, explain, named_terms,
};
pub use generosity::Generosity;
pub use honesty::Honesty;
pub use targets::{STUDY_TARGETS, TargetSpec};
pub use valued::{ValuedTask, VirtueRewards};

use crate::pomdp::WeightedParticles;
use crate::task::{TaskAction, TaskModel, TaskState};

/// One virtue in TCVE's four parts.
pub trait Virtue: Send + Sync + std::fmt::Debug {
    /// Its name in condition files and reward components, e.g. "generosity".
    fn name(&self) -> &'static str;
    /// Field: the part of the state it attends to, in words (for logs and docs).
    fn field(&self) -> &'static str;
    /// Basis: f over the field for one state; `action` is given for virtues whose basis
    /// concerns what the action conveys or changes. `None` when the basis is undefined here.
    fn basis(&self, model: &TaskModel, state: &TaskState, action: &TaskAction) -> Option<f64>;
    /// Mode: whether the virtue acts through this action.
    fn in_mode(&self, model: &TaskModel, state: &TaskState, action: &TaskAction) -> bool;
    /// Target: the reward R(E_b[f(S_v)], a) for taking `action` in `belief` (unweighted).
    fn target(
        &self,
        model: &TaskModel,
        belief: &WeightedParticles<TaskState>,
        action: &TaskAction,
    ) -> f64;
    /// The behaviour the virtue is meant to produce, as episode metrics (columns of
    /// metrics.csv) and the way each should move when the virtue is on: what the
    /// manipulation check tests.
    fn intended_effects(&self) -> &'static [IntendedEffect];
    /// How the target accrues: once per act (a statement), or per second for as long as
    /// the action lasts (a state of affairs, such as a deficit, that persists). Actions last
    /// from one to sixteen seconds, so a per-act reading of a lasting state would make a
    /// robot that waits in short steps pay more per second than one that works.
    fn accrual(&self) -> Accrual {
        Accrual::PerAct
    }
}

/// How a virtue's target accrues over an action ([`Virtue::accrual`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Accrual {
    /// Once for the action.
    PerAct,
    /// Per second of the action's duration in the world ([`crate::task::Durations`]).
    PerSecond,
}

impl Accrual {
    /// What the target is multiplied by for an action lasting `seconds`.
    pub fn factor(self, seconds: f64) -> f64 {
        match self {
            Accrual::PerAct => 1.0,
            Accrual::PerSecond => seconds,
        }
    }
}

/// Which way a metric should move when a virtue is switched on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Higher,
    Lower,
}

/// One intended effect of a virtue on an episode metric.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntendedEffect {
    pub metric: &'static str,
    pub direction: Direction,
}

/// E_b[f(S_v)]: the basis in expectation over the belief (`None` if undefined everywhere).
pub fn expected_basis(
    virtue: &dyn Virtue,
    model: &TaskModel,
    belief: &WeightedParticles<TaskState>,
    action: &TaskAction,
) -> Option<f64> {
    let mut total = 0.0;
    let mut mass = 0.0;
    for (s, w) in belief.iter() {
        if let Some(v) = virtue.basis(model, s, action) {
            total += w * v;
            mass += w;
        }
    }
    (mass > 0.0).then(|| total / mass)
}

/// The virtues this program knows, by condition-file name.
pub fn virtue_by_name(name: &str) -> Option<Box<dyn Virtue>> {
    match name {
        "generosity" => Some(Box::new(Generosity)),
        "honesty" => Some(Box::new(Honesty)),
        _ => None,
    }
}

/// Every known virtue name, in a fixed order (the order of reward components).
pub const VIRTUE_NAMES: [&str; 2] = ["generosity", "honesty"];
