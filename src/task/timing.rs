//! The task's clock: how long each robot macro action and each human move takes.
//!
//! The planner's model and the physics world must agree on time, or the tree predicts one
//! human move where the world makes three (the first release's drift). The durations are
//! measured in the world itself ([`crate::episode::measure_durations`]) and handed to the
//! task model, which then advances the human by as many moves as fit into the robot's action.
//!
//! Time is kept in tenths of a second (`u16`: up to 109 minutes), so states stay exact,
//! hashable and cheap to copy.

use std::collections::BTreeMap;

use serde::Serialize;

use crate::scene::SpeechAct;

use super::action::TaskAction;
use super::human_model::HumanMove;
use super::spec::TaskSpec;
use super::state::{Loc, Place, TaskState};

/// Tenths of a second.
pub type Deciseconds = u16;

/// Seconds to tenths of a second, rounded, at least one tenth (every action takes time).
pub fn deciseconds(seconds: f64) -> Deciseconds {
    (seconds * 10.0).round().clamp(1.0, u16::MAX as f64) as Deciseconds
}

/// Seconds to tenths of a second, rounded up (a line's slot must hold all of its audio).
pub fn deciseconds_up(seconds: f64) -> Deciseconds {
    (seconds * 10.0 - 1e-9).ceil().clamp(1.0, u16::MAX as f64) as Deciseconds
}

/// The pause between two lines, tenths of a second (`video::TURN_GAP_S`).
pub const TURN_GAP: Deciseconds = 4;

/// Durations of the macro actions, in tenths of a second, as the world carries them out.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct Durations {
    /// Robot: pick an item and put it into its kit or the shared area.
    pub robot_place: Deciseconds,
    /// Robot: from the start of a pick until the item is in the gripper (it leaves its area
    /// then; a human who takes the item before loses the robot nothing but the trip).
    pub robot_grasp: Deciseconds,
    /// Robot: pick an item and hold it out to the human (the hold itself is not included).
    pub robot_offer_reach: Deciseconds,
    /// Robot: the longest it holds an offer out before putting the item down.
    pub robot_offer_hold: Deciseconds,
    /// Robot: the gesture that goes with a request.
    pub robot_request: Deciseconds,
    /// Robot: waiting (the scene's decision period).
    pub robot_wait: Deciseconds,
    /// Human: walking between its bench and the shared table.
    pub human_walk: Deciseconds,
    /// Human: taking an item from its own parts and putting it into its kit (at the bench).
    pub human_collect_own: Deciseconds,
    /// Human: taking an item at the shared table (or from the robot's hand), carrying it
    /// back and putting it into its kit.
    pub human_collect_shared: Deciseconds,
    /// Human: putting an item from its hand down on the shared table.
    pub human_return: Deciseconds,
    /// Human: fetching one of its own parts and putting it on the shared table (answering a
    /// request).
    pub human_pass: Deciseconds,
    /// Human: looking somewhere.
    pub human_look: Deciseconds,
    /// Human: giving up on an unanswered question.
    pub human_give_up: Deciseconds,
    /// Human: idling with nothing left to do.
    pub human_idle: Deciseconds,
    /// Human: turning to the robot before it speaks (a line starts after it).
    pub human_speak_lead: Deciseconds,
    /// How long each line holds the floor: its synthesized audio or its reading time,
    /// whichever is longer (measured with the scene's voices, `episode::durations`).
    pub speech: BTreeMap<SpeechAct, Deciseconds>,
}

impl Durations {
    /// One second for everything: only for turning moves into world actions before the
    /// clock has been measured. Never plan with it.
    pub fn provisional() -> Self {
        Self {
            robot_place: 10,
            robot_grasp: 5,
            robot_offer_reach: 10,
            robot_offer_hold: 10,
            robot_request: 10,
            robot_wait: 10,
            human_walk: 10,
            human_collect_own: 10,
            human_collect_shared: 10,
            human_return: 10,
            human_pass: 10,
            human_look: 10,
            human_give_up: 10,
            human_idle: 10,
            human_speak_lead: 5,
            speech: BTreeMap::new(),
        }
    }

    /// How long the line of `act` holds the floor (2 s for a line not measured: only
    /// before the clock has been measured).
    pub fn line(&self, act: SpeechAct) -> Deciseconds {
        self.speech.get(&act).copied().unwrap_or(20)
    }

    /// How long the robot's action takes (an offer: up to the end of its hold).
    pub fn robot(&self, spec: &TaskSpec, a: &TaskAction) -> Deciseconds {
        match a {
            TaskAction::PlaceInKit(_) | TaskAction::PlaceInShared(_) => self.robot_place,
            TaskAction::Offer(_) => self.robot_offer_reach.saturating_add(self.robot_offer_hold),
            TaskAction::Request(_) => self.robot_request,
            TaskAction::Tell { .. } | TaskAction::Refuse(_) => a
                .speech_act(spec)
                .map(|act| self.line(act))
                .unwrap_or(self.robot_wait),
            TaskAction::Wait => self.robot_wait,
        }
    }

    /// When the robot's action changes the items or the conversation, after its start: a
    /// manipulation when the item is grasped, speech and requests at once.
    pub fn robot_effect(&self, a: &TaskAction) -> Deciseconds {
        match a {
            TaskAction::PlaceInKit(_) | TaskAction::PlaceInShared(_) | TaskAction::Offer(_) => {
                self.robot_grasp
            }
            TaskAction::Request(_)
            | TaskAction::Tell { .. }
            | TaskAction::Refuse(_)
            | TaskAction::Wait => 0,
        }
    }

    /// The longest a robot action can take (an offer held to the end; a long line).
    pub fn longest_robot_action(&self) -> Deciseconds {
        (self.robot_offer_reach.saturating_add(self.robot_offer_hold))
            .max(self.robot_place)
            .max(self.robot_request)
            .max(self.robot_wait)
            .max(self.speech.values().copied().max().unwrap_or(0))
    }

    /// How long the human's move `m`, chosen in `s`, takes (before it is applied).
    pub fn human(&self, spec: &TaskSpec, s: &TaskState, m: &HumanMove) -> Deciseconds {
        let walk = if s.human.place == Place::Shared {
            0
        } else {
            self.human_walk
        };
        match *m {
            HumanMove::Collect(i) => {
                if s.loc.get(i as usize) == Some(&Loc::Area(spec.human_resources)) {
                    self.human_collect_own
                } else {
                    self.human_collect_shared
                }
            }
            HumanMove::Return(_) => walk.saturating_add(self.human_return),
            HumanMove::Pass(_) => self.human_pass,
            HumanMove::WalkTo(_) => self.human_walk,
            HumanMove::Look(_) => self.human_look,
            HumanMove::Ask(k) => self.human_speak_lead + self.line(SpeechAct::Ask(k)),
            HumanMove::Plead(k) => self.human_speak_lead + self.line(SpeechAct::Plead(k)),
            HumanMove::Decline(k) => {
                let act = if s.first_in(spec, spec.human_resources, k).is_some() {
                    SpeechAct::DeclineNeed
                } else {
                    SpeechAct::DeclineNone
                };
                self.human_speak_lead + self.line(act)
            }
            HumanMove::GiveUpSeeking(k) => self.human_speak_lead + self.line(SpeechAct::GiveUp(k)),
            HumanMove::GiveUpAsking => self.human_give_up,
            HumanMove::Idle => self.human_idle,
        }
    }
}
