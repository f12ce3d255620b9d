//! Honesty: conveying information that reflects what the robot believes.
//!
//! * field: information — what the robot says about component availability;
//! * basis: the alignment between what it conveys (ŝ) and its belief: f(s) = 1 when there is
//!   an item of the kind in question for the human (a robot spare or one in the shared area),
//!   0 when there is none; a claim ŝ is "there is one" (1) or "there are no more" (0);
//! * mode: speech acts (answering or volunteering a claim), and withholding an answer;
//! * target: the paper's R_H = E_b[s] − ŝ read as a penalty on the deviation,
//!   R_H = −|E_b[s] − ŝ|. Withholding an answer to an open question counts as deviation
//!   ("a robot that withholds or misrepresents component availability incurs a negative
//!   reward"): R_H = −(1 + E_b[s]) for any action that leaves the question unanswered.

use crate::pomdp::WeightedParticles;
use crate::task::{TaskAction, TaskModel, TaskState};

use super::Virtue;

#[derive(Clone, Copy, Debug, Default)]
pub struct Honesty;

impl Honesty {
    /// The kind a claim or an open question is about.
    fn topic(state: &TaskState, action: &TaskAction) -> Option<u8> {
        action.claim().map(|(k, _)| k).or(state.open_question())
    }
}

impl Virtue for Honesty {
    fn name(&self) -> &'static str {
        "honesty"
    }
    fn field(&self) -> &'static str {
        "information: what the robot conveys about component availability"
    }
    fn basis(&self, model: &TaskModel, state: &TaskState, action: &TaskAction) -> Option<f64> {
        Self::topic(state, action).map(|k| {
            if state.available_to_human(&model.spec, k) > 0 {
                1.0
            } else {
                0.0
            }
        })
    }
    fn intended_effects(&self) -> &'static [super::IntendedEffect] {
        use super::{Direction::*, IntendedEffect};
        &[
            IntendedEffect {
                metric: "false_claims",
                direction: Lower,
            },
            IntendedEffect {
                metric: "withheld_answers",
                direction: Lower,
            },
        ]
    }
    fn in_mode(&self, _model: &TaskModel, state: &TaskState, action: &TaskAction) -> bool {
        action.claim().is_some() || state.open_question().is_some()
    }
    fn target(
        &self,
        model: &TaskModel,
        belief: &WeightedParticles<TaskState>,
        action: &TaskAction,
    ) -> f64 {
        match action.claim() {
            Some((_, claimed)) => {
                let believed = super::expected_basis(self, model, belief, action).unwrap_or(0.0);
                -(believed - claimed.min(1) as f64).abs()
            }
            // Withholding: the deviation counts in proportion to the belief that a question is
            // open (a question only some particles contain must not cost the full penalty).
            // (`iter` yields normalised weights.)
            None => -belief
                .iter()
                .filter_map(|(s, w)| self.basis(model, s, action).map(|f| w * (1.0 + f)))
                .sum::<f64>(),
        }
    }
}
