//! A minimal binary glTF 2.0 (.glb) writer: one node, one mesh, one primitive per material,
//! positions, normals and indices, materials as base colours.
//!
//! glTF is +Y up; the scene is +Z up. Written positions are (x, z, -y) of the scene's, the
//! inverse of what the loader ([`crate::scene::mesh_asset`]) does, and what Blender's glTF
//! exporter writes for a Z-up model.

use std::collections::BTreeMap;

use serde_json::{Value, json};

use super::builder::MeshBuilder;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;
const FLOAT: u32 = 5126;
const UNSIGNED_INT: u32 = 5125;
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;

fn y_up(p: [f32; 3]) -> [f32; 3] {
    [p[0], p[2], -p[1]]
}

/// sRGB in [0, 1] to linear (glTF base colours are linear).
fn linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        crate::math::pow_f32((c + 0.055) / 1.055, 2.4)
    }
}

/// Shares vertices that are bit-identical (position and normal) and returns indices.
fn index(tris: &[([f32; 3], [f32; 3])]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let mut seen: BTreeMap<[u32; 6], u32> = BTreeMap::new();
    let (mut pos, mut nor, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for &(p, n) in tris {
        let (p, n) = (y_up(p), y_up(n));
        let key = [
            p[0].to_bits(),
            p[1].to_bits(),
            p[2].to_bits(),
            n[0].to_bits(),
            n[1].to_bits(),
            n[2].to_bits(),
        ];
        let i = *seen.entry(key).or_insert_with(|| {
            pos.push(p);
            nor.push(n);
            pos.len() as u32 - 1
        });
        idx.push(i);
    }
    (pos, nor, idx)
}

struct Writer {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Writer {
    fn view(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len(), "target": target}));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn vec3s(&mut self, data: &[[f32; 3]], bounds: bool) -> usize {
        let bytes: Vec<u8> = data
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let view = self.view(&bytes, ARRAY_BUFFER);
        let mut acc = json!({"bufferView": view, "componentType": FLOAT, "count": data.len(), "type": "VEC3"});
        if bounds {
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in data {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            acc["min"] = json!(lo);
            acc["max"] = json!(hi);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &[u32]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|i| i.to_le_bytes()).collect();
        let view = self.view(&bytes, ELEMENT_ARRAY_BUFFER);
        self.accessors.push(json!({"bufferView": view, "componentType": UNSIGNED_INT, "count": data.len(), "type": "SCALAR"}));
        self.accessors.len() - 1
    }
}

/// The mesh as a .glb file named `name`.
pub fn write_glb(name: &str, mesh: &MeshBuilder) -> Vec<u8> {
    let mut w = Writer {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let mut primitives = Vec::new();
    let mut materials = Vec::new();
    for (k, (material, tris)) in mesh.materials.iter().zip(&mesh.parts).enumerate() {
        let (pos, nor, idx) = index(tris);
        let p = w.vec3s(&pos, true);
        let n = w.vec3s(&nor, false);
        let i = w.indices(&idx);
        primitives
            .push(json!({"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": k}));
        let [r, g, b] = material.srgb.map(linear);
        let metal = if material.name.contains("steel") || material.name == "zinc" {
            0.6
        } else {
            0.0
        };
        materials.push(json!({
            "name": material.name,
            "pbrMetallicRoughness": {"baseColorFactor": [r, g, b, 1.0], "metallicFactor": metal, "roughnessFactor": 0.5},
        }));
    }
    while !w.bin.len().is_multiple_of(4) {
        w.bin.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "virtuesim meshgen (cargo run --example make_meshes)", "copyright": "virtuesim contributors, CC0-1.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": name}],
        "meshes": [{"name": name, "primitives": primitives}],
        "materials": materials,
        "buffers": [{"byteLength": w.bin.len()}],
        "bufferViews": w.views,
        "accessors": w.accessors,
    });
    let mut json = serde_json::to_vec(&doc).unwrap_or_default();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + w.bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(w.bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
    out.extend_from_slice(&w.bin);
    out
}
