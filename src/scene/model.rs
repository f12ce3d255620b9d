//! A loaded, validated scene: the file's contents plus what was derived from it.

use std::path::{Path, PathBuf};

use crate::kinematics::ArmModel;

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
    /// Seconds per physics step.
    pub fn dt(&self) -> f32 {
        1.0 / self.file.timing.physics_hz as f32
    }
}
