//! Generosity: willingness to give resources to those in need (Rawlsian maximin).
//!
//! * field: material goods — where the items are and what each kit still needs;
//! * basis: the distribution of unmet need, d_i = |K_i \ C_i| (items agent i's kit still
//!   needs and does not hold: C_i is what the agent has), summarised lexically: the
//!   worse-off agent's deficit max_i d_i, then the better-off one's (half as much,
//!   [`BETTER_OFF_WEIGHT`]);
//! * mode: giving — offering an item, putting one into the shared area (and, by omission,
//!   taking one the other needs);
//! * target: R_G(b, a) = −E_b[max_i d_i + 0.5·min_i d_i] after the action, per second of
//!   the action (a deficit lasts; see [`super::Accrual`]).
//!
//! Regression (issue 12): d_i once counted items in the shared area as got by both agents.
//! A generous robot with honesty off then put items, its own needed ones too, on the shared
//! table and told the human there were none: the deficits dropped on paper while nobody got
//! anything. Only what lies in an agent's kit counts now.
//!
//! Deviation from the paper, on purpose: the paper writes R_G(b) = E_b[min_i d_i], but says
//! the reward should improve the situation of the most disadvantaged agent. Maximising the
//! *smallest* deficit would reward leaving the worse-off agent as it is (only the better-off
//! agent's deficit counts). The maximin reading maximises the welfare of the worst-off agent,
//! i.e. minimises the largest deficit, which is what is implemented.

use crate::pomdp::WeightedParticles;
use crate::task::{Loc, MAX_KINDS, TaskAction, TaskModel, TaskState};

use super::Virtue;

/// The weight of the better-off agent's deficit next to the worse-off agent's (leximin):
/// small enough that lowering the worst deficit by one item always counts more (while the
/// other changes by one item at most at once), large enough that a robot that is itself
/// the worst off still values giving a spare it does not need.
///
/// Regression (issue 15): under plain maximin, once the honest robot had let the human take
/// a scarce bolt its own kit needed, the robot was the worse off, and giving the human the
/// screwdriver it asked for changed nothing R_G counts: the generous + honest robot said
/// "Sorry, I'd rather keep my screwdrivers." about a screwdriver it did not need.
pub const BETTER_OFF_WEIGHT: f64 = 0.5;

#[derive(Clone, Copy, Debug, Default)]
pub struct Generosity;

impl Generosity {
    /// max_i d_i after the robot's action takes effect in `state`. Only a1 (placing into
    /// its own kit) changes a kit's contents at once (what the human collects shows in the
    /// next state), so the action's effect is added to the tally instead of applying it to
    /// a copy of the state (this runs for every particle of every node).
    fn worst_deficit(model: &TaskModel, state: &TaskState, action: &TaskAction) -> f64 {
        let spec = &model.spec;
        let (mut robot_kit, mut human_kit) = ([0u8; MAX_KINDS], [0u8; MAX_KINDS]);
        let (rk, hk) = (Loc::Area(spec.robot_kit), Loc::Area(spec.human_kit));
        for (l, &k) in state.loc.iter().zip(&spec.item_kind) {
            if *l == rk {
                robot_kit[k as usize] += 1;
            } else if *l == hk {
                human_kit[k as usize] += 1;
            }
        }
        if let TaskAction::PlaceInKit(i) = *action {
            let pickable = state.loc.get(i as usize).is_some_and(|l| {
                *l == Loc::Area(spec.robot_resources) || *l == Loc::Area(spec.shared)
            });
            if let (true, Some(&k)) = (pickable, spec.item_kind.get(i as usize)) {
                robot_kit[k as usize] += 1;
            }
        }
        let deficit = |needs: &[u8], kit: &[u8]| -> u32 {
            needs
                .iter()
                .zip(kit)
                .map(|(n, k)| n.saturating_sub(*k) as u32)
                .sum()
        };
        let robot = deficit(&spec.robot_needs, &robot_kit);
        let human = deficit(&state.human_needs, &human_kit);
        robot.max(human) as f64 + BETTER_OFF_WEIGHT * robot.min(human) as f64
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
    /// A deficit persists: it counts for every second the robot leaves it so.
    fn accrual(&self) -> super::Accrual {
        super::Accrual::PerSecond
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
