//! The Rapier world: tables, items, a kinematic arm and a simulated human, with the macro
//! actions that move them and the queries the POMDP observes.

mod actions;
mod arm;
mod clearance;
mod demo;
mod groups;
mod hash;
mod human;
mod human_exec;
mod placement;
mod queries;
mod robot_exec;
mod snapshot;
pub mod trajectory;
#[allow(clippy::module_inception)]
mod world;

pub use actions::{ActionFailure, ActionStatus, GazeTarget, HumanAction, RobotAction};
pub use arm::ArmBodies;
pub use clearance::CLEARANCE_M;
pub use demo::DemoDriver;
pub use human::{
    ArmPose, CHEST_BELOW_SHOULDER, FOREARM, HAND_RADIUS, HandTarget, HumanBodies, HumanPose,
    MAX_LEAN, Side, TORSO_RADIUS, UPPER_ARM,
};
pub use human_exec::offered_item;
pub use placement::AreaZone;
pub use queries::WorldObservation;
pub use robot_exec::{OFFER_WAIT, place_point};
pub use snapshot::{BodyPose, PoseDifference, differing_bodies};
pub use world::{Holder, ItemBody, StepProfile, Visual, World, WorldError};
