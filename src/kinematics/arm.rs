//! An arm as the world and the validator see it: a kinematic tree on a base, a tool link,
//! finger joints and a ready posture that seeds the IK.

use glam::Vec3;
use rapier3d::glamx::Pose3;

use super::ik::{IkOptions, solve_pose};
use super::tree::{JointKind, KinematicTree, TreeError, top_down_rotation};

/// A robot arm with a parallel gripper.
#[derive(Clone, Debug)]
pub struct ArmModel {
    pub tree: KinematicTree,
    pub base: Pose3,
    /// Link index of the tool centre point.
    pub tool: usize,
    /// Joint variables of the chain from the base to the tool, base first.
    pub arm_variables: Vec<usize>,
    /// Joint variables of the fingers (prismatic).
    pub finger_variables: Vec<usize>,
    /// The rest posture; also the IK seed.
    pub home: Vec<f32>,
}

/// A problem combining the URDF with the scene's robot settings.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ArmError {
    #[error(transparent)]
    Tree(#[from] TreeError),
    #[error("finger joint `{0}` is not a prismatic joint of the URDF")]
    BadFinger(String),
    #[error("home names joint `{0}`, which the URDF does not have (or which is fixed)")]
    UnknownHomeJoint(String),
    #[error(
        "the chain from the base to the tool has {0} moving joints; a top-down grasp needs at least 5"
    )]
    TooFewJoints(usize),
}

impl ArmModel {
    pub fn new(
        tree: KinematicTree,
        base: Pose3,
        tool_link: &str,
        finger_joints: &[String],
        home: &std::collections::BTreeMap<String, f32>,
    ) -> Result<Self, ArmError> {
        let tool = tree.link(tool_link)?;
        let arm_variables = tree.chain_to(tool);
        if arm_variables.len() < 5 {
            return Err(ArmError::TooFewJoints(arm_variables.len()));
        }
        let mut finger_variables = Vec::new();
        for name in finger_joints {
            let var = tree
                .variable_of_joint(name)
                .ok_or_else(|| ArmError::BadFinger(name.clone()))?;
            let link = tree.variable_links[var];
            let prismatic = tree.links[link]
                .joint
                .as_ref()
                .is_some_and(|j| j.kind == JointKind::Prismatic);
            if !prismatic {
                return Err(ArmError::BadFinger(name.clone()));
            }
            finger_variables.push(var);
        }
        let mut q = vec![0.0; tree.dof()];
        for (name, value) in home {
            let var = tree
                .variable_of_joint(name)
                .ok_or_else(|| ArmError::UnknownHomeJoint(name.clone()))?;
            q[var] = *value;
        }
        tree.clamp(&mut q);
        Ok(Self {
            tree,
            base,
            tool,
            arm_variables,
            finger_variables,
            home: q,
        })
    }

    /// World pose of the tool for joint values `q`.
    pub fn tool_pose(&self, q: &[f32]) -> Pose3 {
        let mut poses = Vec::with_capacity(self.tree.links.len());
        self.tree.forward(self.base, q, &mut poses);
        poses[self.tool]
    }

    /// A seed for reaching `point`: the home posture with the first joint turned towards it.
    pub fn seed_towards(&self, point: Vec3) -> Vec<f32> {
        let mut q = self.home.clone();
        if let Some(&first) = self.arm_variables.first() {
            let local = self.base.inverse_transform_point(point);
            let home_tool = self
                .base
                .inverse_transform_point(self.tool_pose(&self.home).translation);
            let angle = crate::math::atan2_f32(local.y, local.x)
                - crate::math::atan2_f32(home_tool.y, home_tool.x);
            if angle.is_finite() {
                q[first] += angle;
            }
        }
        self.tree.clamp(&mut q);
        q
    }

    /// Joint values that put the tool at `point`, pointing down, turned by `yaw`; `None` when
    /// the arm cannot get there within 1 mm and 0.01 rad.
    ///
    /// The gripper is symmetric, so a yaw and the same yaw plus half a turn are the same grasp:
    /// both are tried, and the one closer to `seed` wins.
    pub fn solve_top_down(&self, point: Vec3, yaw: f32, seed: &[f32]) -> Option<Vec<f32>> {
        let options = IkOptions::default();
        let mut best: Option<(f32, Vec<f32>)> = None;
        for candidate_yaw in [yaw, yaw + std::f32::consts::PI] {
            let target = Pose3::from_parts(point, top_down_rotation(candidate_yaw));
            let solution = solve_pose(&self.tree, self.base, self.tool, target, seed, &options);
            if solution.converged {
                let distance: f32 = solution
                    .q
                    .iter()
                    .zip(seed)
                    .map(|(a, b)| (a - b).abs())
                    .sum();
                if best.as_ref().is_none_or(|(d, _)| distance < *d) {
                    best = Some((distance, solution.q));
                }
            }
        }
        best.map(|(_, q)| q)
    }

    /// Whether the tool can reach `point` pointing down (any yaw), from the ready posture.
    pub fn can_reach_top_down(&self, point: Vec3) -> bool {
        let seed = self.seed_towards(point);
        self.solve_top_down(point, 0.0, &seed).is_some()
            || self
                .solve_top_down(point, std::f32::consts::FRAC_PI_2, &seed)
                .is_some()
    }
}

impl ArmModel {
    /// Like [`ArmModel::solve_top_down`] for exactly this yaw (no half-turn alternative):
    /// used when following a path, where the grasp must not flip between samples.
    pub fn solve_top_down_exact(&self, point: Vec3, yaw: f32, seed: &[f32]) -> Option<Vec<f32>> {
        let target = Pose3::from_parts(point, top_down_rotation(yaw));
        let solution = solve_pose(
            &self.tree,
            self.base,
            self.tool,
            target,
            seed,
            &IkOptions::default(),
        );
        solution.converged.then_some(solution.q)
    }

    /// Yaw of the tool about the vertical for joint values `q` (meaningful when pointing down).
    pub fn tool_yaw(&self, q: &[f32]) -> f32 {
        let pose = self.tool_pose(q);
        // For a top-down tool, R = Rz(yaw)·Rx(π): its local +X maps to (cos yaw, sin yaw, 0).
        let x = pose.rotation * Vec3::X;
        crate::math::atan2_f32(x.y, x.x)
    }
}
