//! Named body poses: what a replay compares when two runs' state hashes part, to say which
//! body differs and by how much.

use rapier3d::prelude::RigidBodyHandle;
use serde::{Deserialize, Serialize};

use super::world::World;

/// One body's pose: position (m) and rotation (quaternion x, y, z, w).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyPose {
    pub name: String,
    pub position: [f32; 3],
    pub rotation: [f32; 4],
}

/// How far two poses of one body are apart.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseDifference {
    pub name: String,
    /// Distance between the positions (m).
    pub distance_m: f32,
    /// Angle between the rotations (radians).
    pub angle_rad: f32,
}

impl BodyPose {
    /// The difference to `other` (same body).
    pub fn difference(&self, other: &BodyPose) -> PoseDifference {
        let a = glam::Vec3::from(self.position);
        let b = glam::Vec3::from(other.position);
        let qa = glam::Quat::from_array(self.rotation);
        let qb = glam::Quat::from_array(other.rotation);
        PoseDifference {
            name: self.name.clone(),
            distance_m: a.distance(b),
            angle_rad: qa.angle_between(qb),
        }
    }
}

impl World {
    /// Every moving body with a name: items by their scene id, the arm's links by URDF link
    /// name (prefixed `arm/`), the human's parts (prefixed `human/`). Fixed order: items,
    /// arm, human.
    pub fn body_poses(&self) -> Vec<BodyPose> {
        let mut named: Vec<(String, RigidBodyHandle)> = Vec::new();
        for (item, spec) in self.items.iter().zip(&self.scene.file.items) {
            named.push((spec.id.clone(), item.body));
        }
        for (link, body) in self.arm.model.tree.links.iter().zip(&self.arm.link_bodies) {
            if let Some(b) = body {
                named.push((format!("arm/{}", link.name), *b));
            }
        }
        for (part, b) in self.human.named_bodies() {
            named.push((format!("human/{part}"), b));
        }
        named
            .into_iter()
            .filter_map(|(name, h)| {
                self.physics.bodies.get(h).map(|body| {
                    let p = body.position();
                    BodyPose {
                        name,
                        position: [p.translation.x, p.translation.y, p.translation.z],
                        rotation: [p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w],
                    }
                })
            })
            .collect()
    }
}

/// The bodies of `a` and `b` (matched by name) that differ at all, largest distance first
/// (then angle, then name).
pub fn differing_bodies(a: &[BodyPose], b: &[BodyPose]) -> Vec<PoseDifference> {
    let mut out: Vec<PoseDifference> = a
        .iter()
        .filter_map(|pa| {
            let pb = b.iter().find(|p| p.name == pa.name)?;
            (pa != pb).then(|| pa.difference(pb))
        })
        .collect();
    out.sort_by(|x, y| {
        y.distance_m
            .total_cmp(&x.distance_m)
            .then(y.angle_rad.total_cmp(&x.angle_rad))
            .then(x.name.cmp(&y.name))
    });
    out
}
