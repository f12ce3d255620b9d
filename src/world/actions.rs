//! Macro actions: what the robot and the human can be told to do, and how each one ended.
//!
//! A macro action runs over many physics steps. [`World::step`](super::World::step) advances
//! it and reports its status; a finished action reports success or a named failure.

use serde::{Deserialize, Serialize};

/// Something the robot can be told to do.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RobotAction {
    /// Pick the item and place it into the robot's own kit area (the paper's a1).
    PlaceInKit { item: usize },
    /// Pick the item and place it into the shared area (a2).
    PlaceInShared { item: usize },
    /// Pick the item and hold it out at the hand-over pose until the human takes it (a3).
    Offer { item: usize },
    /// Point towards the human's work area and beckon: a request gesture (a4).
    GestureRequest,
    /// Stay still for a while.
    Wait { seconds: f32 },
    /// Return to the rest posture.
    Home,
}

/// A point the human can look at.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum GazeTarget {
    Item(usize),
    Area(usize),
    Robot,
    Point([f32; 3]),
}

/// Something the simulated human can do.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum HumanAction {
    /// Walk to a work position (index into the scene's `human.work_positions`).
    WalkTo {
        position: usize,
    },
    /// Turn the head (and body if needed) until it looks at the target.
    LookAt {
        target: GazeTarget,
    },
    /// Reach for an item within reach, grasp it and hold it.
    Take {
        item: usize,
    },
    /// Put the held item into the human's kit area.
    PlaceInKit,
    /// Put the held item into an area (e.g. give it back to the shared area).
    PlaceIn {
        area: usize,
    },
    /// Take the item the robot holds out at the hand-over pose.
    TakeFromRobot,
    Wait {
        seconds: f32,
    },
}

/// Why a macro action failed.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize, thiserror::Error)]
pub enum ActionFailure {
    #[error("the target is out of reach")]
    Unreachable,
    #[error("the item slipped out of the grasp")]
    Dropped,
    #[error("there is no free space to put the item")]
    Blocked,
    #[error("the action took too long")]
    TimedOut,
    #[error("the action makes no sense now: {0}")]
    Invalid(String),
}

/// The state of a macro action after a step.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActionStatus {
    Running,
    Succeeded,
    Failed(ActionFailure),
}

impl ActionStatus {
    pub fn is_done(&self) -> bool {
        !matches!(self, ActionStatus::Running)
    }
}
