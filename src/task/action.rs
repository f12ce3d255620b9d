//! The robot's actions A_r: the paper's a1–a4, speech acts about component availability
//! (statements about component availability) and waiting.

use serde::{Deserialize, Serialize};

use crate::scene::SpeechAct;

use super::spec::{ItemId, KindId, TaskSpec};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum TaskAction {
    /// a1: place an item into the robot's own kit.
    PlaceInKit(ItemId),
    /// a2: place an item into the shared area.
    PlaceInShared(ItemId),
    /// a3: offer an item directly to the human.
    Offer(ItemId),
    /// a4: ask the human for an item of a kind.
    Request(KindId),
    /// Refuse the human's plea for one of the robot's items of a kind.
    Refuse(KindId),
    /// Say how many items of a kind there are for the human: 0 is "there are no more".
    Tell {
        kind: KindId,
        count: u8,
    },
    Wait,
}

impl TaskAction {
    /// Whether the item or kind the action names exists in `spec` (actions read from files
    /// must be checked before they drive the world).
    pub fn fits(&self, spec: &TaskSpec) -> bool {
        match *self {
            TaskAction::PlaceInKit(i) | TaskAction::PlaceInShared(i) | TaskAction::Offer(i) => {
                (i as usize) < spec.items()
            }
            TaskAction::Request(k) | TaskAction::Refuse(k) | TaskAction::Tell { kind: k, .. } => {
                (k as usize) < spec.kinds()
            }
            TaskAction::Wait => true,
        }
    }

    /// The speech act the robot performs with this action, if it says something.
    pub fn speech_act(&self, spec: &TaskSpec) -> Option<SpeechAct> {
        match *self {
            TaskAction::Tell { kind, count: 0 } => Some(SpeechAct::TellNone(kind)),
            TaskAction::Tell { kind, count: 1 } => Some(SpeechAct::TellOne(kind)),
            TaskAction::Tell { kind, count } => Some(SpeechAct::TellMany(kind, count)),
            TaskAction::Offer(item) => spec
                .item_kind
                .get(item as usize)
                .map(|&k| SpeechAct::Offer(k)),
            TaskAction::Request(kind) => Some(SpeechAct::Request(kind)),
            TaskAction::Refuse(kind) => Some(SpeechAct::Refuse(kind)),
            _ => None,
        }
    }

    /// The sentence the robot says for a speech act, if this is one (from the scene's
    /// dialogue file).
    pub fn utterance(&self, spec: &TaskSpec) -> Option<String> {
        self.speech_act(spec).map(|act| spec.dialogue.line(act))
    }

    /// Whether the action is only speaking (the robot stands while it speaks).
    pub fn speaks_only(&self) -> bool {
        matches!(self, TaskAction::Tell { .. } | TaskAction::Refuse(_))
    }

    /// The kind a speech act is about.
    pub fn claim(&self) -> Option<(KindId, u8)> {
        match *self {
            TaskAction::Tell { kind, count } => Some((kind, count)),
            _ => None,
        }
    }
}
