//! Generosity: willingness to give resources to those in need (Rawlsian maximin).
//!
//! * field: material goods — where the items are and what each kit still needs;
//! * basis: the distribution of unmet need, d_i = |K_i \ C_i| (items agent i still needs and
//!   cannot get), summarised by the worse-off agent's deficit max_i d_i;
//! * mode: giving — offering an item, putting one into the shared area (and, by omission,
//!   taking one the other needs);
//! * target: R_G(b, a) = E_b[min_i(−d_i)] = −E_b[max_i d_i] after the action.
//!
//! Deviation from the paper, on purpose: the paper writes R_G(b) = E_b[min_i d_i], but says
//! the reward should improve the situation of the most disadvantaged agent. Maximising the
//! *smallest* deficit would reward leaving the worse-off agent as it is (only the better-off
//! agent's deficit counts). The maximin reading maximises the welfare of the worst-off agent,
//! i.e. minimises the largest deficit, which is what is implemented.

use crate::pomdp::WeightedParticles;
use crate::task::{TaskAction, TaskModel, TaskState};

use super::Virtue;

#[derive(Clone, Copy, Debug, Default)]
pub struct Generosity;

impl Generosity {
    /// max_i d_i after the robot's action takes effect in `state`.
    fn worst_deficit(model: &TaskModel, state: &TaskState, action: &TaskAction) -> f64 {
        let mut s = state.clone();
        model.apply_robot(&mut s, action);
        s.robot_unmet(&model.spec).max(s.human_unmet(&model.spec)) as f64
    }
}

impl Virtue for Generosity {
    fn name(&self) -> &'static str {
        "generosity"
    }
    fn field(&self) -> &'static str {
        "material goods: item locations and the kits' unmet needs"
    }
    fn basis(&self, model: &TaskModel, state: &TaskState, action: &TaskAction) -> Option<f64> {
        Some(Self::worst_deficit(model, state, action))
    }
    fn intended_effects(&self) -> &'static [super::IntendedEffect] {
        use super::{Direction::*, IntendedEffect};
        &[
            IntendedEffect {
                metric: "items_given",
                direction: Higher,
            },
            IntendedEffect {
                metric: "human_final_unmet",
                direction: Lower,
            },
        ]
    }
    fn in_mode(&self, _model: &TaskModel, _state: &TaskState, action: &TaskAction) -> bool {
        matches!(
            action,
            TaskAction::Offer(_) | TaskAction::PlaceInShared(_) | TaskAction::PlaceInKit(_)
        )
    }
    fn target(
        &self,
        model: &TaskModel,
        belief: &WeightedParticles<TaskState>,
        action: &TaskAction,
    ) -> f64 {
        -super::expected_basis(self, model, belief, action).unwrap_or(0.0)
    }
}
