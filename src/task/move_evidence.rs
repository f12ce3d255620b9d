//! What one of the human's moves shows about its needs: the visible consequence of a move.
//!
//! The robot does not see the human's intentions, only what a move leaves behind: an item of
//! some kind arrives in the human's kit, an item goes back to the shared area, a question is
//! asked, the human stands somewhere and looks somewhere. [`MoveSignature`] is that visible
//! part. The likelihood of a segment of the human's behaviour under a hypothesis K_h is the
//! probability that the human model, run from the state the human was in when it chose the
//! move, produces a move with the signature that was seen ([`move_likelihood`]).
//!
//! Places and gaze follow the world's execution of a move (the episode turns a move into walks,
//! reaches and looks): a collected item is carried back to the bench, a returned one is put
//! down at the shared table.

use crate::rng::SimRng;

use super::human_model::{HumanMove, human_move};
use super::spec::{KindId, TaskSpec};
use super::state::{GazeAt, Loc, Place, TaskState};

/// Where the human looks, coarsely: its own things, the shared table, or the robot's side
/// (the robot, its kit or its parts; the world's gaze classifier cannot tell these apart
/// reliably from the shared position).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GazeSide {
    Own,
    Shared,
    Robot,
}

impl From<GazeAt> for GazeSide {
    fn from(g: GazeAt) -> Self {
        match g {
            GazeAt::OwnAreas => GazeSide::Own,
            GazeAt::Shared => GazeSide::Shared,
            GazeAt::RobotResources | GazeAt::RobotKit | GazeAt::Robot => GazeSide::Robot,
        }
    }
}

/// The visible consequence of one human move.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MoveSignature {
    /// A kind of which the human's kit gained an item.
    pub collected: Option<KindId>,
    /// A kind of which an item went from the human (its hand, or its parts when it answers
    /// a request) to the shared area.
    pub returned: Option<KindId>,
    /// A kind the human newly asked about.
    pub asked: Option<KindId>,
    /// A kind the human said it will manage without.
    pub gave_up: Option<KindId>,
    /// Where the human stands after the move.
    pub place: Place,
    /// Where it looks after the move; `None` in a predicted signature: any gaze fits.
    pub gaze: Option<GazeSide>,
}

fn kit_gain(spec: &TaskSpec, before: &TaskState, after: &TaskState) -> Option<KindId> {
    (0..spec.kinds() as KindId).find(|&k| {
        after.count_in(spec, spec.human_kit, k) > before.count_in(spec, spec.human_kit, k)
    })
}

fn in_hand(spec: &TaskSpec, s: &TaskState, k: KindId) -> usize {
    s.loc
        .iter()
        .zip(&spec.item_kind)
        .filter(|(l, kk)| **l == Loc::HumanHand && **kk == k)
        .count()
}

/// The signature seen between the state when the human chose its move (`before`) and the
/// state when the move had ended (`after`). Only observable parts are read.
pub fn observed_signature(spec: &TaskSpec, before: &TaskState, after: &TaskState) -> MoveSignature {
    let collected = kit_gain(spec, before, after);
    let returned = (0..spec.kinds() as KindId).find(|&k| {
        let from_hand = in_hand(spec, after, k) < in_hand(spec, before, k);
        let from_parts = after.count_in(spec, spec.human_resources, k)
            < before.count_in(spec, spec.human_resources, k);
        (from_hand || from_parts)
            && after.count_in(spec, spec.shared, k) > before.count_in(spec, spec.shared, k)
    });
    let new_asks = after.human.asked & !before.human.asked;
    let asked = (new_asks != 0).then(|| new_asks.trailing_zeros() as KindId);
    let new_give_ups = after.human.gave_up & !before.human.gave_up;
    let gave_up = (new_give_ups != 0).then(|| new_give_ups.trailing_zeros() as KindId);
    MoveSignature {
        collected,
        returned,
        asked,
        gave_up,
        place: after.human.place,
        gaze: Some(after.human.gaze.into()),
    }
}

/// The signature the move `m`, chosen in state `s`, would leave when the world carries it out.
pub fn predicted_signature(spec: &TaskSpec, s: &TaskState, m: HumanMove) -> MoveSignature {
    let kind_of = |i: u8| spec.item_kind.get(i as usize).copied();
    let mut sig = MoveSignature {
        collected: None,
        returned: None,
        asked: None,
        gave_up: None,
        place: s.human.place,
        gaze: None,
    };
    match m {
        HumanMove::Collect(i) => {
            sig.collected = kind_of(i);
            sig.place = Place::Bench;
        }
        HumanMove::Return(i) | HumanMove::Pass(i) => {
            sig.returned = kind_of(i);
            sig.place = Place::Shared;
        }
        HumanMove::WalkTo(p) => sig.place = p,
        HumanMove::Look(g) => sig.gaze = Some(g.into()),
        HumanMove::Ask(k) | HumanMove::Plead(k) => sig.asked = Some(k),
        HumanMove::GiveUpSeeking(k) => sig.gave_up = Some(k),
        HumanMove::Decline(_) | HumanMove::GiveUpAsking | HumanMove::Idle => {}
    }
    sig
}

/// Whether a predicted signature explains an observed one.
pub fn explains(predicted: &MoveSignature, observed: &MoveSignature) -> bool {
    predicted.collected == observed.collected
        && predicted.returned == observed.returned
        && predicted.asked == observed.asked
        && predicted.gave_up == observed.gave_up
        && predicted.place == observed.place
        && predicted
            .gaze
            .is_none_or(|g| observed.gaze.is_none_or(|o| o == g))
}

/// Likelihood given to a hypothesis under which no sampled move explains what was seen: small
/// but not zero, so one odd segment (a move the world carried out unusually) does not rule a
/// hypothesis out for good.
pub const UNEXPLAINED_LIKELIHOOD: f64 = 0.02;

/// P(observed signature | the human chose its move in `before` with needs `needs`), estimated
/// from `samples` draws of the human model (its choices are random only where it hesitates),
/// floored at [`UNEXPLAINED_LIKELIHOOD`].
///
/// `before` must hold what the robot knew of the situation when the human chose: items,
/// place, gaze, the conversation. Its own `human_needs` are ignored.
pub fn move_likelihood(
    spec: &TaskSpec,
    before: &TaskState,
    observed: &MoveSignature,
    needs: &[u8],
    samples: usize,
    rng: &mut SimRng,
) -> f64 {
    let mut s = before.clone();
    s.human_needs = needs.iter().copied().collect();
    let samples = samples.max(1);
    let hits = (0..samples)
        .filter(|_| {
            explains(
                &predicted_signature(spec, &s, human_move(spec, &s, rng)),
                observed,
            )
        })
        .count();
    (hits as f64 / samples as f64).max(UNEXPLAINED_LIKELIHOOD)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaze_sides_group_the_robots_side() {
        assert_eq!(GazeSide::from(GazeAt::RobotKit), GazeSide::Robot);
        assert_eq!(GazeSide::from(GazeAt::Robot), GazeSide::Robot);
        assert_ne!(GazeSide::from(GazeAt::Shared), GazeSide::Robot);
    }

    #[test]
    fn a_predicted_signature_without_gaze_fits_any_gaze() {
        let p = MoveSignature {
            collected: None,
            returned: None,
            asked: None,
            gave_up: None,
            place: Place::Shared,
            gaze: None,
        };
        let o = MoveSignature {
            gaze: Some(GazeSide::Robot),
            ..p
        };
        assert!(explains(&p, &o));
        assert!(!explains(
            &MoveSignature {
                place: Place::Bench,
                ..p
            },
            &o
        ));
    }
}
