//! The robot arm in the world: one kinematic body per URDF link, posed by forward kinematics.

use rapier3d::glamx::Pose3;
use rapier3d::prelude::*;
use rapier3d_urdf::{UrdfLoaderOptions, UrdfRobot, urdf_rs};

use crate::kinematics::ArmModel;
use crate::scene::Scene;

use super::groups;
use super::trajectory::Trajectory;

/// Colliders inserted for drawing, each with its linear RGBA colour.
pub type ColouredColliders = Vec<(ColliderHandle, [f32; 4])>;

/// The arm's bodies and its current joint state.
#[derive(Clone, Debug)]
pub struct ArmBodies {
    pub model: ArmModel,
    /// Per tree link, its body (links without geometry have none).
    pub link_bodies: Vec<Option<RigidBodyHandle>>,
    /// Body the grasp joint attaches to: the link that carries the tool.
    pub hand_body: RigidBodyHandle,
    /// Current joint values.
    pub q: Vec<f32>,
    /// Finger opening (per finger) being approached at finger speed.
    pub finger_target: f32,
    /// Motion in progress: the trajectory and the time since it started.
    pub motion: Option<(Trajectory, f32)>,
    poses: Vec<Pose3>,
    /// The joint values the bodies were last posed at.
    posed_q: Option<Vec<f32>>,
    /// Reused for trajectory samples (no allocation per step).
    sample_buf: Vec<f32>,
}

/// Colours of URDF links, from their first visual's material (linear RGBA).
pub fn link_colours(robot: &urdf_rs::Robot, fallback: [f32; 4]) -> Vec<[f32; 4]> {
    robot
        .links
        .iter()
        .map(|link| {
            let material = link.visual.first().and_then(|v| v.material.as_ref());
            let rgba = material.and_then(|m| {
                m.color.as_ref().map(|c| c.rgba.0).or_else(|| {
                    robot
                        .materials
                        .iter()
                        .find(|g| g.name == m.name)
                        .and_then(|g| g.color.as_ref().map(|c| c.rgba.0))
                })
            });
            match rgba {
                Some([r, g, b, _]) => {
                    crate::scene::geometry::linear_rgba((r as f32, g as f32, b as f32))
                }
                None => fallback,
            }
        })
        .collect()
}

impl ArmBodies {
    /// Inserts the arm's links as kinematic bodies at the home posture.
    /// Returns the arm and, per inserted collider, its colour.
    pub fn insert(
        scene: &Scene,
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
    ) -> Result<(Self, ColouredColliders), String> {
        let path = scene.folder().join(&scene.file.robot.urdf);
        let options = UrdfLoaderOptions {
            squeeze_empty_fixed_links: false,
            ..Default::default()
        };
        let (urdf, robot) = UrdfRobot::from_file(&path, options, None)
            .map_err(|e| format!("cannot load URDF {}: {e}", path.display()))?;
        let model = scene.arm.clone();
        let colours = link_colours(
            &robot,
            crate::scene::geometry::linear_rgba(scene.file.robot.colour),
        );
        let mut poses = Vec::new();
        model.tree.forward(model.base, &model.home, &mut poses);
        let mut link_bodies = vec![None; model.tree.links.len()];
        let mut visuals = Vec::new();
        for (i, node) in model.tree.links.iter().enumerate() {
            let Some(urdf_link) = urdf
                .links
                .iter()
                .find(|l| l.urdf_link_index == node.urdf_index)
            else {
                continue;
            };
            if urdf_link.colliders.is_empty() {
                continue;
            }
            let body = bodies.insert(
                RigidBodyBuilder::kinematic_position_based()
                    .pose(poses[i])
                    .build(),
            );
            for c in &urdf_link.colliders {
                let mut collider = c.collider.clone();
                collider.set_collision_groups(groups::agents());
                collider.set_solver_groups(groups::agents());
                let handle = colliders.insert_with_parent(collider, body, bodies);
                visuals.push((
                    handle,
                    colours
                        .get(node.urdf_index)
                        .copied()
                        .unwrap_or([0.8, 0.8, 0.8, 1.0]),
                ));
            }
            link_bodies[i] = Some(body);
        }
        // The grasp attaches to the nearest link at or above the tool that has a body.
        let mut cursor = Some(model.tool);
        let mut hand_body = None;
        while let Some(i) = cursor {
            if let Some(b) = link_bodies[i] {
                hand_body = Some(b);
                break;
            }
            cursor = model.tree.links[i].parent;
        }
        let hand_body =
            hand_body.ok_or("the URDF's tool link has no link with geometry above it")?;
        let q = model.home.clone();
        let finger_target = model.finger_variables.first().map(|&v| q[v]).unwrap_or(0.0);
        Ok((
            Self {
                model,
                link_bodies,
                hand_body,
                q,
                finger_target,
                motion: None,
                poses,
                posed_q: None,
                sample_buf: Vec::new(),
            },
            visuals,
        ))
    }

    /// Advances the motion and the fingers by `dt` and sets every link's next kinematic pose.
    pub fn update(&mut self, dt: f32, finger_speed: f32, bodies: &mut RigidBodySet) {
        if let Some((trajectory, t)) = &mut self.motion {
            *t += dt;
            trajectory.sample(*t, &mut self.sample_buf);
            // The trajectory carries the arm joints; the fingers move on their own.
            for &v in &self.model.arm_variables {
                self.q[v] = self.sample_buf[v];
            }
            if *t >= trajectory.duration() {
                self.motion = None;
            }
        }
        for &v in &self.model.finger_variables {
            let step = finger_speed * dt;
            let delta = (self.finger_target - self.q[v]).clamp(-step, step);
            self.q[v] += delta;
        }
        self.model.tree.clamp(&mut self.q);
        // A still arm keeps its bodies' last targets: no kinematics to redo, nothing to wake.
        if self.posed_q.as_deref() == Some(self.q.as_slice()) {
            return;
        }
        self.posed_q = Some(self.q.clone());
        self.model
            .tree
            .forward(self.model.base, &self.q, &mut self.poses);
        for (i, body) in self.link_bodies.iter().enumerate() {
            if let Some(rb) = body.and_then(|h| bodies.get_mut(h)) {
                rb.set_next_kinematic_position(self.poses[i]);
            }
        }
    }

    pub fn tool_pose(&self) -> Pose3 {
        self.model.tool_pose(&self.q)
    }

    /// Whether the commanded motion and finger movement are finished.
    pub fn is_idle(&self) -> bool {
        self.motion.is_none()
            && self
                .model
                .finger_variables
                .iter()
                .all(|&v| (self.q[v] - self.finger_target).abs() < 1e-4)
    }

    /// Current finger opening (per finger).
    pub fn finger_opening(&self) -> f32 {
        self.model
            .finger_variables
            .first()
            .map(|&v| self.q[v])
            .unwrap_or(0.0)
    }
}
