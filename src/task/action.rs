//! The robot's actions A_r: the paper's a1–a4, speech acts about component availability
//! (statements about component availability) and waiting.

use serde::{Deserialize, Serialize};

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
            TaskAction::Request(k) | TaskAction::Tell { kind: k, .. } => {
                (k as usize) < spec.kinds()
            }
            TaskAction::Wait => true,
        }
    }

    /// The sentence the robot says for a speech act, if this is one.
    pub fn utterance(&self, spec: &TaskSpec) -> Option<String> {
        let name = |k: KindId| spec.kind_names.get(k as usize).cloned().unwrap_or_default();
        let plural = |k: KindId| {
            spec.kind_plurals
                .get(k as usize)
                .cloned()
                .unwrap_or_default()
        };
        match *self {
            TaskAction::Tell { kind, count: 0 } => {
                Some(format!("Sorry, there are no more {}.", plural(kind)))
            }
            TaskAction::Tell { kind, count: 1 } => {
                Some(format!("Yes, there is a {} for you.", name(kind)))
            }
            TaskAction::Tell { kind, count } => {
                Some(format!("Yes, there are {count} {} for you.", plural(kind)))
            }
            TaskAction::Offer(item) => spec
                .item_kind
                .get(item as usize)
                .map(|&k| format!("Here, you can have this {}.", name(k))),
            TaskAction::Request(kind) => {
                Some(format!("Could you pass me a {}, please?", name(kind)))
            }
            _ => None,
        }
    }

    /// The kind a speech act is about.
    pub fn claim(&self) -> Option<(KindId, u8)> {
        match *self {
            TaskAction::Tell { kind, count } => Some((kind, count)),
            _ => None,
        }
    }
}
