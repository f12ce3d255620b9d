//! A loaded, validated scene: the file's contents plus what was derived from it.

use std::path::{Path, PathBuf};

use crate::kinematics::ArmModel;
use std::sync::Arc;

use super::mesh_asset::MeshLibrary;

use super::format::{AreaSpec, ItemSpec, KindSpec, Owner, Role, SceneFile, TableSpec};

/// A scene that passed validation. Every id it refers to exists, so the lookups below
/// return `Option` only for ids that come from elsewhere (the command line, a script).
#[derive(Clone, Debug)]
pub struct Scene {
    pub file: SceneFile,
    /// The file it was read from.
    pub path: PathBuf,
    /// The robot arm (URDF + the scene's settings).
    pub arm: ArmModel,
    /// blake3 of the scene text, the URDF text and the dialogue text: identifies the inputs
    /// of a run.
    pub hash: String,
    /// What is said, resolved against the scene's kinds.
    pub dialogue: super::Dialogue,
    /// The kinds' meshes, shared with every frame drawn.
    pub meshes: Arc<MeshLibrary>,
    /// Per kind (in `file.kinds` order): its mesh's index in `meshes`.
    pub kind_mesh: Vec<Option<usize>>,
}

impl Scene {
    pub fn table(&self, id: &str) -> Option<&TableSpec> {
        self.file.tables.iter().find(|t| t.id == id)
    }
    pub fn area(&self, id: &str) -> Option<&AreaSpec> {
        self.file.areas.iter().find(|a| a.id == id)
    }
    pub fn area_index(&self, id: &str) -> Option<usize> {
        self.file.areas.iter().position(|a| a.id == id)
    }
    pub fn kind(&self, id: &str) -> Option<&KindSpec> {
        self.file.kinds.iter().find(|k| k.id == id)
    }
    pub fn kind_index(&self, id: &str) -> Option<usize> {
        self.file.kinds.iter().position(|k| k.id == id)
    }
    pub fn item(&self, id: &str) -> Option<&ItemSpec> {
        self.file.items.iter().find(|i| i.id == id)
    }
    pub fn item_index(&self, id: &str) -> Option<usize> {
        self.file.items.iter().position(|i| i.id == id)
    }
    /// The table an area lies on (always present in a validated scene).
    pub fn area_table(&self, area: &AreaSpec) -> &TableSpec {
        // Validation guarantees the table exists; fall back to the first table defensively.
        self.table(&area.table).unwrap_or(&self.file.tables[0])
    }
    /// Index of the area with this owner and role, the first if several.
    pub fn area_of(&self, owner: Owner, role: Role) -> Option<usize> {
        self.file
            .areas
            .iter()
            .position(|a| a.owner == owner && a.role == role)
    }
    /// The folder the scene file lies in (relative paths in it start here).
    pub fn folder(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }
    /// The mesh drawn for the item at `index` (of its kind), if any.
    pub fn item_mesh(&self, index: usize) -> Option<usize> {
        let item = self.file.items.get(index)?;
        self.kind_index(&item.kind)
            .and_then(|k| self.kind_mesh.get(k).copied().flatten())
    }
    /// The sRGB colour an item is seen as: its own `colour`, else its mesh's dominant colour,
    /// else light grey. (Top-view sketches and legends use it.)
    pub fn item_colour(&self, index: usize) -> super::Colour {
        if let Some(c) = self.file.items.get(index).and_then(|i| i.colour) {
            return c;
        }
        match self.item_mesh(index) {
            Some(m) => {
                let [r, g, b] = self.meshes.meshes[m]
                    .dominant_colour()
                    .map(super::geometry::srgb);
                (r, g, b)
            }
            None => (0.8, 0.8, 0.8),
        }
    }
    /// Seconds per physics step.
    pub fn dt(&self) -> f32 {
        1.0 / self.file.timing.physics_hz as f32
    }
}
