//! Robot kinematics from a URDF: the link tree, forward kinematics and a damped-least-squares IK.
//!
//! This module is pure geometry (no Rapier bodies): scene validation uses it to decide whether
//! an item lies in the arm's workspace, and the world uses it to drive the arm's kinematic
//! bodies along planned trajectories.

mod arm;
mod ik;
mod tree;

pub use arm::{ArmError, ArmModel};
pub use ik::{IkOptions, IkSolution, solve_pose};
pub use tree::{JointKind, JointSpec, KinematicTree, LinkNode, TreeError, top_down_rotation};
