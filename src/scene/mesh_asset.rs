//! Item meshes read from glTF 2.0 files (`.glb`, or `.gltf` with its `.bin` beside it).
//!
//! Only geometry and base colours are used: every triangle primitive of every node of the
//! file's scene, placed by the node transforms, coloured by its material's base colour
//! (times its vertex colours, if any). Textures are ignored. glTF is +Y up, so a point
//! (x, y, z) of the file is (x, -z, y) in the scene (+Z up), as Blender writes a Z-up model.
//! The mesh is moved so that its bounding box is centred on the origin: the item's frame.

use std::path::Path;

use glam::{Mat4, Vec3};

/// A loaded mesh: triangles with per-vertex normal and linear colour, centred on its box.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshAsset {
    /// The file's name, for messages.
    pub name: String,
    pub positions: Vec<[f32; 3]>,
    pub normals: Vec<[f32; 3]>,
    /// Linear RGB.
    pub colours: Vec<[f32; 3]>,
    pub indices: Vec<u32>,
    /// Size of the bounding box (x, y, z), metres.
    pub size: Vec3,
}

/// The meshes of a scene, in the order of the scene's kinds that have one.
#[derive(Clone, Debug, Default)]
pub struct MeshLibrary {
    /// blake3 of the files' bytes: two libraries with the same key hold the same meshes.
    pub key: String,
    pub meshes: Vec<MeshAsset>,
}

impl PartialEq for MeshLibrary {
    fn eq(&self, other: &Self) -> bool {
        self.key == other.key
    }
}

/// Hazard: a mesh this large would make every frame slow on the software rasterizer.
pub const MAX_MESH_TRIANGLES: usize = 20_000;

/// Reads and converts one glTF file. The error says what is wrong in words for the scene's
/// author.
pub fn load_mesh(path: &Path) -> Result<(MeshAsset, Vec<u8>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let gltf = gltf::Gltf::from_slice(&bytes)
        .map_err(|e| format!("{} is not a valid glTF 2.0 file: {e}", path.display()))?;
    let mut buffers = Vec::new();
    for buffer in gltf.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => gltf
                .blob
                .clone()
                .ok_or_else(|| format!("{}: the binary chunk is missing", path.display()))?,
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                return Err(format!(
                    "{}: embedded (data:) buffers are not supported; export as .glb or as .gltf with a separate .bin",
                    path.display()
                ));
            }
            gltf::buffer::Source::Uri(uri) => {
                let bin = path.parent().unwrap_or(Path::new(".")).join(uri);
                std::fs::read(&bin).map_err(|e| format!("cannot read {}: {e}", bin.display()))?
            }
        };
        buffers.push(data);
    }
    let mut mesh = MeshAsset {
        name: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        positions: Vec::new(),
        normals: Vec::new(),
        colours: Vec::new(),
        indices: Vec::new(),
        size: Vec3::ZERO,
    };
    let scene = gltf
        .default_scene()
        .or_else(|| gltf.scenes().next())
        .ok_or_else(|| format!("{} has no scene", path.display()))?;
    for node in scene.nodes() {
        add_node(&mut mesh, &node, Mat4::IDENTITY, &buffers)?;
    }
    if mesh.indices.is_empty() {
        return Err(format!("{} has no triangles", path.display()));
    }
    if mesh.indices.len() / 3 > MAX_MESH_TRIANGLES {
        return Err(format!(
            "{} has {} triangles; at most {MAX_MESH_TRIANGLES} are allowed (decimate it, e.g. Blender's Decimate modifier)",
            path.display(),
            mesh.indices.len() / 3
        ));
    }
    centre(&mut mesh);
    Ok((mesh, bytes))
}

/// glTF (x, y, z), +Y up, to the scene's (x, -z, y), +Z up.
fn z_up(p: Vec3) -> Vec3 {
    Vec3::new(p.x, -p.z, p.y)
}

fn add_node(
    mesh: &mut MeshAsset,
    node: &gltf::Node,
    parent: Mat4,
    buffers: &[Vec<u8>],
) -> Result<(), String> {
    let transform = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(m) = node.mesh() {
        for primitive in m.primitives() {
            add_primitive(mesh, &primitive, transform, buffers)?;
        }
    }
    for child in node.children() {
        add_node(mesh, &child, transform, buffers)?;
    }
    Ok(())
}

fn add_primitive(
    mesh: &mut MeshAsset,
    primitive: &gltf::Primitive,
    transform: Mat4,
    buffers: &[Vec<u8>],
) -> Result<(), String> {
    if primitive.mode() != gltf::mesh::Mode::Triangles {
        // Lines and points have no surface to draw.
        return Ok(());
    }
    let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| d.as_slice()));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| format!("mesh \"{}\": a primitive has no positions", mesh.name))?
        .map(|p| z_up(transform.transform_point3(Vec3::from(p))))
        .collect();
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(format!(
            "mesh \"{}\": index {bad} is out of range",
            mesh.name
        ));
    }
    let normal_matrix = transform.inverse().transpose();
    let normals: Vec<Vec3> = match reader.read_normals() {
        Some(n) => n
            .map(|n| z_up(normal_matrix.transform_vector3(Vec3::from(n))).normalize_or(Vec3::Z))
            .collect(),
        None => flat_normals(&positions, &indices),
    };
    let base = primitive
        .material()
        .pbr_metallic_roughness()
        .base_color_factor();
    let base = Vec3::new(base[0], base[1], base[2]);
    let colours: Vec<Vec3> = match reader.read_colors(0) {
        Some(c) => c.into_rgb_f32().map(|c| base * Vec3::from(c)).collect(),
        None => vec![base; positions.len()],
    };
    // A mirroring node transform turns the winding inside out.
    let flip = transform.determinant() < 0.0;
    let first = mesh.positions.len() as u32;
    for tri in indices.chunks_exact(3) {
        let t = if flip {
            [tri[0], tri[2], tri[1]]
        } else {
            [tri[0], tri[1], tri[2]]
        };
        mesh.indices.extend(t.map(|i| first + i));
    }
    mesh.positions
        .extend(positions.iter().map(|p| p.to_array()));
    mesh.normals.extend(normals.iter().map(|n| n.to_array()));
    mesh.colours.extend(colours.iter().map(|c| c.to_array()));
    Ok(())
}

/// Per-vertex normals averaged from the faces that use each vertex (files without normals).
fn flat_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
        let face = (b - a).cross(c - a);
        for i in t {
            n[*i as usize] += face;
        }
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect()
}

/// Moves the mesh so its bounding box is centred on the origin and records its size.
fn centre(mesh: &mut MeshAsset) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for i in &mesh.indices {
        let p = Vec3::from(mesh.positions[*i as usize]);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let mid = (lo + hi) * 0.5;
    for p in &mut mesh.positions {
        *p = (Vec3::from(*p) - mid).to_array();
    }
    mesh.size = hi - lo;
}

impl MeshAsset {
    /// The colour (linear RGB) covering the largest surface area: what a viewer sees the item
    /// as. Triangles take their first vertex's colour.
    pub fn dominant_colour(&self) -> [f32; 3] {
        let mut areas: Vec<([f32; 3], f32)> = Vec::new();
        for t in self.indices.chunks_exact(3) {
            let p = |k: usize| Vec3::from(self.positions[t[k] as usize]);
            let area = (p(1) - p(0)).cross(p(2) - p(0)).length() * 0.5;
            let colour = self.colours[t[0] as usize];
            match areas.iter_mut().find(|(c, _)| *c == colour) {
                Some((_, a)) => *a += area,
                None => areas.push((colour, area)),
            }
        }
        areas
            .into_iter()
            .fold(
                ([0.8; 3], -1.0),
                |best, x| if x.1 > best.1 { x } else { best },
            )
            .0
    }
}
