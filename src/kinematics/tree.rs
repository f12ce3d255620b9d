//! The link tree of a URDF robot and its forward kinematics.

use glam::{EulerRot, Quat, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d_urdf::urdf_rs;

/// How a joint moves its child link.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
    Fixed,
}

/// One joint, with its origin in the parent link's frame.
#[derive(Clone, Debug)]
pub struct JointSpec {
    pub name: String,
    pub kind: JointKind,
    pub origin: Pose3,
    /// Unit axis in the joint frame.
    pub axis: Vec3,
    pub lower: f32,
    pub upper: f32,
    /// Index into the joint-variable vector, `None` for fixed joints.
    pub variable: Option<usize>,
}

/// One link of the tree; `parent` always has a smaller index (links are sorted root first).
#[derive(Clone, Debug)]
pub struct LinkNode {
    pub name: String,
    pub parent: Option<usize>,
    /// The joint from the parent to this link (`None` for the root).
    pub joint: Option<JointSpec>,
    /// Index of this link in the URDF's `<link>` list.
    pub urdf_index: usize,
}

/// A problem with the robot description, phrased for the scene author.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TreeError {
    #[error("the URDF has no links")]
    NoLinks,
    #[error("the URDF has {0} root links; a robot arm needs exactly one")]
    RootCount(usize),
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink { joint: String, link: String },
    #[error(
        "joint `{0}` has type {1}, which virtuesim does not support (use revolute, continuous, prismatic or fixed)"
    )]
    UnsupportedJoint(String, String),
    #[error("joint `{0}` has a zero or non-finite axis")]
    BadAxis(String),
    #[error("joint `{0}` has lower limit above its upper limit")]
    BadLimits(String),
    #[error("link `{0}` not found in the URDF (links: {1})")]
    MissingLink(String, String),
    #[error("the URDF's links do not form a tree (a cycle, or a link with two parents)")]
    NotATree,
}

/// The kinematic tree of a robot: links in parent-before-child order and its joint variables.
#[derive(Clone, Debug)]
pub struct KinematicTree {
    pub links: Vec<LinkNode>,
    /// For each joint variable, the index of the link its joint moves.
    pub variable_links: Vec<usize>,
}

fn pose_from_urdf(origin: &urdf_rs::Pose) -> Pose3 {
    let [x, y, z] = *origin.xyz;
    let [r, p, yw] = *origin.rpy;
    // URDF rpy: fixed-axis roll about X, then pitch about Y, then yaw about Z => R = Rz * Ry * Rx.
    let rotation = Quat::from_euler(EulerRot::ZYX, yw as f32, p as f32, r as f32);
    Pose3::from_parts(Vec3::new(x as f32, y as f32, z as f32), rotation)
}

impl KinematicTree {
    /// Builds the tree from a parsed URDF.
    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Self, TreeError> {
        if robot.links.is_empty() {
            return Err(TreeError::NoLinks);
        }
        let link_index = |name: &str| robot.links.iter().position(|l| l.name == name);
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        for (j, joint) in robot.joints.iter().enumerate() {
            let child = link_index(&joint.child.link).ok_or_else(|| TreeError::UnknownLink {
                joint: joint.name.clone(),
                link: joint.child.link.clone(),
            })?;
            link_index(&joint.parent.link).ok_or_else(|| TreeError::UnknownLink {
                joint: joint.name.clone(),
                link: joint.parent.link.clone(),
            })?;
            if parent_joint[child].is_some() {
                return Err(TreeError::NotATree);
            }
            parent_joint[child] = Some(j);
        }
        let roots: Vec<usize> = (0..robot.links.len())
            .filter(|i| parent_joint[*i].is_none())
            .collect();
        if roots.len() != 1 {
            return Err(TreeError::RootCount(roots.len()));
        }
        // Breadth-first from the root, children in URDF joint order: a deterministic order.
        let mut order = vec![roots[0]];
        let mut new_index = vec![usize::MAX; robot.links.len()];
        new_index[roots[0]] = 0;
        let mut cursor = 0;
        while cursor < order.len() {
            let parent_name = &robot.links[order[cursor]].name;
            for joint in robot
                .joints
                .iter()
                .filter(|j| &j.parent.link == parent_name)
            {
                if let Some(child) = link_index(&joint.child.link) {
                    if new_index[child] != usize::MAX {
                        return Err(TreeError::NotATree);
                    }
                    new_index[child] = order.len();
                    order.push(child);
                }
            }
            cursor += 1;
        }
        if order.len() != robot.links.len() {
            return Err(TreeError::NotATree);
        }
        let mut links = Vec::with_capacity(order.len());
        let mut variable_links = Vec::new();
        for (i, &urdf_link) in order.iter().enumerate() {
            let joint = match parent_joint[urdf_link] {
                None => None,
                Some(j) => {
                    let joint = &robot.joints[j];
                    let kind = match &joint.joint_type {
                        urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                            JointKind::Revolute
                        }
                        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
                        urdf_rs::JointType::Fixed => JointKind::Fixed,
                        other => {
                            return Err(TreeError::UnsupportedJoint(
                                joint.name.clone(),
                                format!("{other:?}").to_lowercase(),
                            ));
                        }
                    };
                    let [ax, ay, az] = *joint.axis.xyz;
                    let axis = Vec3::new(ax as f32, ay as f32, az as f32);
                    if kind != JointKind::Fixed && !(axis.length() > 1e-6 && axis.is_finite()) {
                        return Err(TreeError::BadAxis(joint.name.clone()));
                    }
                    let (lower, upper) = match joint.joint_type {
                        urdf_rs::JointType::Continuous => {
                            (-std::f32::consts::PI, std::f32::consts::PI)
                        }
                        _ => (joint.limit.lower as f32, joint.limit.upper as f32),
                    };
                    if kind != JointKind::Fixed
                        && (lower > upper || lower.is_nan() || upper.is_nan())
                    {
                        return Err(TreeError::BadLimits(joint.name.clone()));
                    }
                    let variable = (kind != JointKind::Fixed).then(|| {
                        variable_links.push(i);
                        variable_links.len() - 1
                    });
                    Some(JointSpec {
                        name: joint.name.clone(),
                        kind,
                        origin: pose_from_urdf(&joint.origin),
                        axis: axis.normalize_or_zero(),
                        lower,
                        upper,
                        variable,
                    })
                }
            };
            let parent = parent_joint[urdf_link]
                .and_then(|j| link_index(&robot.joints[j].parent.link).map(|p| new_index[p]));
            links.push(LinkNode {
                name: robot.links[urdf_link].name.clone(),
                parent,
                joint,
                urdf_index: urdf_link,
            });
        }
        Ok(Self {
            links,
            variable_links,
        })
    }

    /// Number of joint variables (revolute and prismatic joints).
    pub fn dof(&self) -> usize {
        self.variable_links.len()
    }

    /// Index of the link named `name`, or an error listing the links there are.
    pub fn link(&self, name: &str) -> Result<usize, TreeError> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.links.iter().map(|l| l.name.as_str()).collect();
                TreeError::MissingLink(name.to_string(), names.join(", "))
            })
    }

    /// The joint variable of the joint named `name`.
    pub fn variable_of_joint(&self, name: &str) -> Option<usize> {
        self.links.iter().find_map(|l| {
            l.joint
                .as_ref()
                .filter(|j| j.name == name)
                .and_then(|j| j.variable)
        })
    }

    /// The joint variables between the root and `link`, root first.
    pub fn chain_to(&self, link: usize) -> Vec<usize> {
        let mut chain = Vec::new();
        let mut cursor = Some(link);
        while let Some(i) = cursor {
            if let Some(v) = self.links[i].joint.as_ref().and_then(|j| j.variable) {
                chain.push(v);
            }
            cursor = self.links[i].parent;
        }
        chain.reverse();
        chain
    }

    /// Clamps each joint variable to its limits.
    pub fn clamp(&self, q: &mut [f32]) {
        for (v, &link) in self.variable_links.iter().enumerate() {
            if let (Some(joint), Some(value)) = (&self.links[link].joint, q.get_mut(v)) {
                *value = value.clamp(joint.lower, joint.upper);
            }
        }
    }

    /// World pose of every link for joint values `q`, with the root at `base`.
    ///
    /// Hazard: missing entries of `q` count as zero; extra entries are ignored.
    pub fn forward(&self, base: Pose3, q: &[f32], out: &mut Vec<Pose3>) {
        out.clear();
        for link in &self.links {
            let pose = match (&link.joint, link.parent) {
                (Some(joint), Some(parent)) => {
                    let value = joint
                        .variable
                        .and_then(|v| q.get(v))
                        .copied()
                        .unwrap_or(0.0);
                    // The joint frame, then the joint's own motion: a pure rotation (revolute)
                    // or a pure translation (prismatic), composed without a second full
                    // pose product (this runs for every link on every step the arm moves).
                    let frame = out[parent] * joint.origin;
                    match joint.kind {
                        JointKind::Revolute => Pose3::from_parts(
                            frame.translation,
                            frame.rotation * Quat::from_axis_angle(joint.axis, value),
                        ),
                        JointKind::Prismatic => Pose3::from_parts(
                            frame.translation + frame.rotation * (joint.axis * value),
                            frame.rotation,
                        ),
                        JointKind::Fixed => frame,
                    }
                }
                _ => base,
            };
            out.push(pose);
        }
    }
}

/// Rotation of a tool frame whose +Z points straight down, turned by `yaw` about the vertical.
pub fn top_down_rotation(yaw: f32) -> Quat {
    Quat::from_rotation_z(yaw) * Quat::from_rotation_x(std::f32::consts::PI)
}
