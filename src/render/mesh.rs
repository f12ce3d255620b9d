//! Unit meshes built once and drawn instanced: box, cylinder, sphere, open tube.
//!
//! Local frames follow parry: cylinders (and the tube of a capsule) extend along local Y.
//! Every mesh is unit-sized (half extent 1, radius 1, half height 1) and scaled per instance.

use bytemuck::{Pod, Zeroable};
use std::f32::consts::{PI, TAU};

use super::frame::MeshLibrary;

/// One vertex: position and outward normal in the unit mesh's local frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    /// Linear RGB multiplying the instance's colour (white for the unit meshes).
    pub colour: [f32; 3],
}

const WHITE: [f32; 3] = [1.0; 3];

/// Which mesh an instance uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MeshKind {
    Cube,
    Cylinder,
    Sphere,
    /// Cylinder side without caps (the straight part of a capsule).
    Tube,
    /// Mesh `n` of the frame's mesh library, at its own size.
    Library(u32),
}

impl MeshKind {
    pub const ALL: [MeshKind; 4] = [
        MeshKind::Cube,
        MeshKind::Cylinder,
        MeshKind::Sphere,
        MeshKind::Tube,
    ];
}

/// A mesh's place inside the shared vertex and index buffers.
#[derive(Clone, Copy, Debug)]
pub struct MeshRange {
    pub first_index: u32,
    pub index_count: u32,
    pub base_vertex: i32,
}

/// All unit meshes, then a library's meshes, packed into one vertex and one index array.
pub struct MeshSet {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub ranges: Vec<MeshRange>,
    /// The key of the library packed after the unit meshes.
    pub library_key: String,
}

/// Tessellation of the round meshes. 24 segments keep a silhouette within ~0.3 px of the true
/// circle up to a radius of ~40 px (a person's torso at 720p). Hazard: on a software
/// rasterizer every triangle costs set-up time whatever its size; 40 x 20 cost ~9 ms a frame
/// more in the demo scene (shadow and lit passes) with no visible gain.
const SEGMENTS: u32 = 24;
const RINGS: u32 = 12;

impl MeshSet {
    /// The unit meshes followed by `library`'s meshes.
    pub fn build(library: &MeshLibrary) -> Self {
        let mut set = MeshSet {
            vertices: Vec::new(),
            indices: Vec::new(),
            ranges: Vec::new(),
            library_key: library.key.clone(),
        };
        for kind in MeshKind::ALL {
            let (v, i) = match kind {
                MeshKind::Cube => cube(),
                MeshKind::Cylinder => cylinder(true),
                MeshKind::Sphere => sphere(),
                MeshKind::Tube | MeshKind::Library(_) => cylinder(false),
            };
            set.push(v, i);
        }
        for mesh in &library.meshes {
            let v = (0..mesh.positions.len())
                .map(|k| Vertex {
                    position: mesh.positions[k],
                    normal: mesh.normals[k],
                    colour: mesh.colours[k],
                })
                .collect();
            set.push(v, mesh.indices.clone());
        }
        set
    }

    fn push(&mut self, v: Vec<Vertex>, i: Vec<u32>) {
        self.ranges.push(MeshRange {
            first_index: self.indices.len() as u32,
            index_count: i.len() as u32,
            base_vertex: self.vertices.len() as i32,
        });
        self.vertices.extend(v);
        self.indices.extend(i);
    }

    /// Where a mesh lies in the buffers; `None` for a library mesh the set does not hold.
    pub fn range(&self, kind: MeshKind) -> Option<MeshRange> {
        let slot = match kind {
            MeshKind::Cube => 0,
            MeshKind::Cylinder => 1,
            MeshKind::Sphere => 2,
            MeshKind::Tube => 3,
            MeshKind::Library(n) => MeshKind::ALL.len() + n as usize,
        };
        self.ranges.get(slot).copied()
    }
}

fn cube() -> (Vec<Vertex>, Vec<u32>) {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    // (normal, u axis, v axis) with u x v = normal, so quads wind counter-clockwise.
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1., 0., 0.], [0., 1., 0.], [0., 0., 1.]),
        ([-1., 0., 0.], [0., 0., 1.], [0., 1., 0.]),
        ([0., 1., 0.], [0., 0., 1.], [1., 0., 0.]),
        ([0., -1., 0.], [1., 0., 0.], [0., 0., 1.]),
        ([0., 0., 1.], [1., 0., 0.], [0., 1., 0.]),
        ([0., 0., -1.], [0., 1., 0.], [1., 0., 0.]),
    ];
    for (n, u, w) in faces {
        let base = v.len() as u32;
        for (su, sv) in [(-1., -1.), (1., -1.), (1., 1.), (-1., 1.)] {
            let p = [
                n[0] + su * u[0] + sv * w[0],
                n[1] + su * u[1] + sv * w[1],
                n[2] + su * u[2] + sv * w[2],
            ];
            v.push(Vertex {
                position: p,
                normal: n,
                colour: WHITE,
            });
        }
        idx.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    (v, idx)
}

/// Cylinder of radius 1 from y = -1 to y = 1, with or without caps.
fn cylinder(caps: bool) -> (Vec<Vertex>, Vec<u32>) {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for s in 0..=SEGMENTS {
        let a = TAU * s as f32 / SEGMENTS as f32;
        let (x, z) = (a.cos(), -a.sin());
        v.push(Vertex {
            position: [x, -1., z],
            normal: [x, 0., z],
            colour: WHITE,
        });
        v.push(Vertex {
            position: [x, 1., z],
            normal: [x, 0., z],
            colour: WHITE,
        });
    }
    for s in 0..SEGMENTS {
        let b = 2 * s;
        idx.extend([b, b + 2, b + 3, b, b + 3, b + 1]);
    }
    if caps {
        for (y, ny) in [(1.0f32, 1.0f32), (-1.0, -1.0)] {
            let centre = v.len() as u32;
            v.push(Vertex {
                position: [0., y, 0.],
                normal: [0., ny, 0.],
                colour: WHITE,
            });
            for s in 0..=SEGMENTS {
                let a = TAU * s as f32 / SEGMENTS as f32;
                v.push(Vertex {
                    position: [a.cos(), y, -a.sin()],
                    normal: [0., ny, 0.],
                    colour: WHITE,
                });
            }
            for s in 0..SEGMENTS {
                let (p, q) = (centre + 1 + s, centre + 2 + s);
                if ny > 0. {
                    idx.extend([centre, p, q]);
                } else {
                    idx.extend([centre, q, p]);
                }
            }
        }
    }
    (v, idx)
}

/// UV sphere of radius 1, poles on local Y.
fn sphere() -> (Vec<Vertex>, Vec<u32>) {
    let mut v = Vec::new();
    let mut idx = Vec::new();
    for r in 0..=RINGS {
        let phi = PI * r as f32 / RINGS as f32;
        let (y, ring) = (phi.cos(), phi.sin());
        for s in 0..=SEGMENTS {
            let a = TAU * s as f32 / SEGMENTS as f32;
            let p = [ring * a.cos(), y, -ring * a.sin()];
            v.push(Vertex {
                position: p,
                normal: p,
                colour: WHITE,
            });
        }
    }
    let row = SEGMENTS + 1;
    for r in 0..RINGS {
        for s in 0..SEGMENTS {
            let a = r * row + s;
            let b = a + row;
            idx.extend([a, b, b + 1, a, b + 1, a + 1]);
        }
    }
    (v, idx)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle must wind counter-clockwise seen from outside (normal · face normal > 0).
    #[test]
    fn meshes_wind_outwards() {
        let set = MeshSet::build(&MeshLibrary::default());
        for kind in MeshKind::ALL {
            let r = set.range(kind).expect("unit mesh");
            let tris =
                &set.indices[r.first_index as usize..(r.first_index + r.index_count) as usize];
            for t in tris.chunks(3) {
                let p = |i: u32| {
                    glam::Vec3::from(set.vertices[(r.base_vertex as u32 + i) as usize].position)
                };
                let n =
                    glam::Vec3::from(set.vertices[(r.base_vertex as u32 + t[0]) as usize].normal);
                let face = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
                if face.length() > 1e-6 {
                    assert!(face.dot(n) > 0.0, "{kind:?} triangle {t:?} winds inwards");
                }
            }
        }
    }
}
