//! The task's default policy for the planner's rollouts: domain knowledge, stated here and
//! in the README, kept out of the generic planners.

use crate::pomdp::RolloutPolicy;
use crate::rng::SimRng;

use super::action::TaskAction;
use super::observation::TaskObservation;
use super::state::TaskState;

/// A robot that works on its own kit and otherwise waits; with a question open it answers
/// at random (either answer, or none). Value-neutral: it neither gives nor keeps on
/// purpose, and says the truth no more often than not. (With virtue terms steering the
/// rollouts, it chooses among the actions those rank best; see `rollout`'s hazard in
/// [`crate::pomdp`].)
///
/// Regression (issue 12): with uniformly random rollouts, the rollout robot kept moving
/// items about at a cost, so every future cost effort until the episode ended. An action
/// that ended the episode sooner (handing the human its last missing item) then looked
/// worth its cost to a robot with no reason to give: the baseline robot gave items away
/// once its own kit was complete.
#[derive(Clone, Copy, Debug, Default)]
pub struct TaskRollout;

impl RolloutPolicy<TaskState, TaskAction, TaskObservation> for TaskRollout {
    fn rollout_action(
        &mut self,
        state: &TaskState,
        legal: &[TaskAction],
        rng: &mut SimRng,
    ) -> TaskAction {
        if state.question.is_some() {
            return legal[rng.below(legal.len())];
        }
        legal
            .iter()
            .find(|a| matches!(a, TaskAction::PlaceInKit(_)))
            .or_else(|| legal.iter().find(|a| matches!(a, TaskAction::Wait)))
            .copied()
            .unwrap_or_else(|| legal[rng.below(legal.len())])
    }
}
