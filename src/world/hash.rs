//! The world-state hash: positions, rotations and velocities of every body, bit for bit.

use super::world::World;

impl World {
    /// blake3 over every rigid body's pose and velocities (as raw f32 bits) in handle order,
    /// plus the step count and the grasp relationships. Two runs agree on this hash exactly
    /// when their physical states are bit-identical.
    pub fn state_hash(&self) -> [u8; 32] {
        let mut hasher = blake3::Hasher::new();
        hasher.update(&self.steps.to_le_bytes());
        // RigidBodySet iterates its arena in index order: deterministic for a given build order.
        for (handle, body) in self.physics.bodies.iter() {
            let (index, generation) = handle.into_raw_parts();
            hasher.update(&index.to_le_bytes());
            hasher.update(&generation.to_le_bytes());
            let p = body.position();
            for v in [
                p.translation.x,
                p.translation.y,
                p.translation.z,
                p.rotation.x,
                p.rotation.y,
                p.rotation.z,
                p.rotation.w,
            ] {
                hasher.update(&v.to_bits().to_le_bytes());
            }
            let lv = body.linvel();
            let av = body.angvel();
            for v in [lv.x, lv.y, lv.z, av.x, av.y, av.z] {
                hasher.update(&v.to_bits().to_le_bytes());
            }
        }
        for item in &self.items {
            let tag: u8 = match item.held.map(|h| h.0) {
                None => 0,
                Some(super::world::Holder::Gripper) => 1,
                Some(super::world::Holder::Hand(side)) => 2 + side as u8,
            };
            hasher.update(&[tag]);
        }
        *hasher.finalize().as_bytes()
    }

    /// The state hash as lowercase hex.
    pub fn state_hash_hex(&self) -> String {
        blake3::Hash::from(self.state_hash()).to_hex().to_string()
    }
}
