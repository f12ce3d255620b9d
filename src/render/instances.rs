//! Turns the [`DrawItem`]s of a frame into per-instance GPU data grouped by unit mesh.
//!
//! A capsule becomes an open tube plus two spheres. Opaque instances are grouped by mesh so
//! each mesh is one instanced draw; translucent ones are sorted back to front and drawn one
//! by one after the opaque pass. Hazard: a translucent capsule is three overlapping parts, so
//! its blended colour is slightly denser where the spheres overlap the tube.

use super::frame::{DrawItem, Primitive};
use super::mesh::MeshKind;
use bytemuck::{Pod, Zeroable};
use glam::{Quat, Vec3};

/// Per-instance data read by the vertex shader (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Instance {
    /// World position (xyz), w unused.
    pub position: [f32; 4],
    /// Local scale (xyz), w unused.
    pub scale: [f32; 4],
    /// Rotation quaternion (x, y, z, w).
    pub rotation: [f32; 4],
    /// Linear RGBA.
    pub colour: [f32; 4],
}

/// A run of instances sharing one mesh: `instances[first..first + count]`.
#[derive(Clone, Copy, Debug)]
pub struct Batch {
    pub mesh: MeshKind,
    pub first: u32,
    pub count: u32,
}

/// The frame's instances, laid out for the draw calls, reused between frames.
#[derive(Default)]
pub struct InstanceLists {
    pub instances: Vec<Instance>,
    /// Opaque batches that cast shadows come first, then opaque non-casters.
    pub opaque: Vec<Batch>,
    /// Number of leading opaque batches that cast shadows.
    pub opaque_casters: usize,
    /// One batch per translucent part, back to front.
    pub translucent: Vec<Batch>,
    /// Translucent parts that cast shadows (drawn into the shadow map too).
    pub translucent_casters: Vec<Batch>,
    scratch: Vec<(MeshKind, bool, Instance)>,
    sort: Vec<(f32, MeshKind, bool, Instance)>,
}

fn parts(item: &DrawItem, mut emit: impl FnMut(MeshKind, Vec3, Vec3)) {
    match item.primitive {
        Primitive::Cuboid { half_extents } => emit(MeshKind::Cube, Vec3::ZERO, half_extents),
        Primitive::Cylinder {
            radius,
            half_height,
        } => emit(
            MeshKind::Cylinder,
            Vec3::ZERO,
            Vec3::new(radius, half_height, radius),
        ),
        Primitive::Ball { radius } => emit(MeshKind::Sphere, Vec3::ZERO, Vec3::splat(radius)),
        Primitive::Mesh { index } => emit(MeshKind::Library(index as u32), Vec3::ZERO, Vec3::ONE),
        Primitive::Capsule {
            radius,
            half_height,
        } => {
            if half_height > 0.0 {
                emit(
                    MeshKind::Tube,
                    Vec3::ZERO,
                    Vec3::new(radius, half_height, radius),
                );
            }
            emit(
                MeshKind::Sphere,
                Vec3::new(0.0, half_height, 0.0),
                Vec3::splat(radius),
            );
            emit(
                MeshKind::Sphere,
                Vec3::new(0.0, -half_height, 0.0),
                Vec3::splat(radius),
            );
        }
    }
}

fn instance(position: Vec3, rotation: Quat, scale: Vec3, colour: [f32; 4]) -> Instance {
    Instance {
        position: [position.x, position.y, position.z, 0.0],
        scale: [scale.x, scale.y, scale.z, 0.0],
        rotation: rotation.to_array(),
        colour,
    }
}

impl InstanceLists {
    /// Rebuilds the lists for `items` seen from `eye` (used to sort translucent parts).
    pub fn rebuild(&mut self, items: &[DrawItem], eye: Vec3) {
        self.instances.clear();
        self.opaque.clear();
        self.translucent.clear();
        self.translucent_casters.clear();
        self.scratch.clear();
        self.sort.clear();
        for item in items {
            let rotation = item.rotation.normalize();
            let translucent = item.colour[3] < 0.999;
            parts(item, |mesh, offset, scale| {
                let pos = item.position + rotation * offset;
                let inst = instance(pos, rotation, scale, item.colour);
                if translucent {
                    let d = (pos - eye).length_squared();
                    self.sort.push((d, mesh, item.casts_shadow, inst));
                } else {
                    self.scratch.push((mesh, item.casts_shadow, inst));
                }
            });
        }
        // Opaque: casters first, grouped by mesh (stable, so draw order is deterministic).
        self.scratch
            .sort_by_key(|(mesh, casts, _)| (!*casts, *mesh));
        let mut i = 0;
        self.opaque_casters = 0;
        while i < self.scratch.len() {
            let (mesh, casts, _) = self.scratch[i];
            let first = self.instances.len() as u32;
            while i < self.scratch.len() && self.scratch[i].0 == mesh && self.scratch[i].1 == casts
            {
                self.instances.push(self.scratch[i].2);
                i += 1;
            }
            let count = self.instances.len() as u32 - first;
            self.opaque.push(Batch { mesh, first, count });
            if casts {
                self.opaque_casters += 1;
            }
        }
        // Translucent: far to near.
        self.sort.sort_by(|a, b| b.0.total_cmp(&a.0));
        for &(_, mesh, casts, inst) in &self.sort {
            let first = self.instances.len() as u32;
            self.instances.push(inst);
            let batch = Batch {
                mesh,
                first,
                count: 1,
            };
            self.translucent.push(batch);
            if casts {
                self.translucent_casters.push(batch);
            }
        }
    }
}
