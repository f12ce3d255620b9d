//! Collision groups: which bodies touch which.
//!
//! Items collide with the floor, the tables and each other. The arm and the human are
//! kinematic and do *not* collide with items: they move items only through grasp joints.
//! Hazard: this means a moving arm link passes through an item lying in its way instead of
//! pushing it; trajectories travel at the approach height above the tables to avoid that.

use rapier3d::prelude::{Group, InteractionGroups, InteractionTestMode};

const STATIC: Group = Group::GROUP_1;
const ITEMS: Group = Group::GROUP_2;
const AGENTS: Group = Group::GROUP_3;

pub fn static_geometry() -> InteractionGroups {
    InteractionGroups::new(STATIC, ITEMS, InteractionTestMode::And)
}
pub fn items() -> InteractionGroups {
    InteractionGroups::new(ITEMS, STATIC.union(ITEMS), InteractionTestMode::And)
}
pub fn agents() -> InteractionGroups {
    InteractionGroups::new(AGENTS, Group::NONE, InteractionTestMode::And)
}
