//! Reading a scene file from disk: parse, load the robot, validate, all errors at once.

use std::path::Path;
use std::sync::Arc;

use glam::{Quat, Vec3};
use rapier3d::glamx::Pose3;
use rapier3d_urdf::urdf_rs;

use crate::kinematics::{ArmModel, KinematicTree};

use super::dialogue::{DEFAULT_DIALOGUE, Dialogue, load_dialogue};
use super::error::{Diagnostic, SceneError};
use super::format::{SceneFile, ShapeSpec};
use super::mesh_asset::{MeshAsset, MeshLibrary, load_mesh};
use super::model::Scene;
use super::parse::parse_scene;
use super::validate::validate;

impl Scene {
    /// Loads and validates a scene file. On failure the error lists every problem found.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text =
            crate::input::read_text(path, crate::input::MAX_INPUT_BYTES).map_err(|source| {
                SceneError::Read {
                    path: path.to_path_buf(),
                    source,
                }
            })?;
        Self::from_text(&text, path)
    }

    /// Validates scene text as if it had been read from `path` (relative file references,
    /// such as the URDF, are resolved from `path`'s folder).
    pub fn from_text(text: &str, path: &Path) -> Result<Scene, SceneError> {
        let invalid = |diagnostics: Vec<Diagnostic>| SceneError::Invalid {
            path: path.to_path_buf(),
            diagnostics,
        };
        let mut file = parse_scene(text).map_err(|d| invalid(vec![d]))?;
        let folder = path.parent().unwrap_or(Path::new("."));
        let (arm, urdf_text, mut diagnostics) = match load_arm(&file, folder) {
            Ok((arm, urdf_text)) => (Some(arm), urdf_text, Vec::new()),
            Err(d) => (None, String::new(), vec![d]),
        };
        let (meshes, kind_mesh, mesh_hash) = load_kind_meshes(&mut file, folder, &mut diagnostics);
        diagnostics.extend(validate(&file, arm.as_ref()));
        let dialogue = load_scene_dialogue(&file, folder);
        if let Err(d) = &dialogue {
            diagnostics.extend(d.iter().cloned());
        }
        match (arm, dialogue) {
            (Some(arm), Ok((dialogue, dialogue_text))) if diagnostics.is_empty() => {
                let mut hasher = blake3::Hasher::new();
                hasher.update(text.as_bytes());
                hasher.update(b"\0urdf\0");
                hasher.update(urdf_text.as_bytes());
                hasher.update(b"\0dialogue\0");
                hasher.update(dialogue_text.as_bytes());
                if !meshes.is_empty() {
                    hasher.update(b"\0meshes\0");
                    hasher.update(mesh_hash.as_bytes());
                }
                Ok(Scene {
                    file,
                    path: path.to_path_buf(),
                    arm,
                    hash: hasher.finalize().to_hex().to_string(),
                    dialogue,
                    meshes: Arc::new(MeshLibrary {
                        key: mesh_hash,
                        meshes,
                    }),
                    kind_mesh,
                })
            }
            _ => Err(invalid(diagnostics)),
        }
    }
}

/// Reads every kind's mesh, gives items of a kind with a mesh and no shape of their own a box
/// the mesh's size, and returns the meshes, each kind's index among them and the blake3 of
/// the files. A file that cannot be used is reported under `kinds[i].mesh`.
fn load_kind_meshes(
    file: &mut SceneFile,
    folder: &Path,
    diagnostics: &mut Vec<Diagnostic>,
) -> (Vec<MeshAsset>, Vec<Option<usize>>, String) {
    let mut meshes = Vec::new();
    let mut kind_mesh = Vec::with_capacity(file.kinds.len());
    let mut hasher = blake3::Hasher::new();
    for (i, kind) in file.kinds.iter().enumerate() {
        let Some(name) = &kind.mesh else {
            kind_mesh.push(None);
            continue;
        };
        match load_mesh(&folder.join(name)) {
            Ok((mesh, bytes)) => {
                hasher.update(&(bytes.len() as u64).to_le_bytes());
                hasher.update(&bytes);
                kind_mesh.push(Some(meshes.len()));
                meshes.push(mesh);
            }
            Err(message) => {
                kind_mesh.push(None);
                diagnostics.push(Diagnostic::field(
                    format!("kinds[{i}].mesh"),
                    message,
                    "the path is relative to the scene file's folder, e.g. \"../meshes/wrench.glb\"; export meshes from Blender as glTF 2.0 (.glb)",
                ));
            }
        }
    }
    for item in &mut file.items {
        if item.shape.is_some() {
            continue;
        }
        let mesh = file
            .kinds
            .iter()
            .position(|k| k.id == item.kind)
            .and_then(|k| kind_mesh[k]);
        if let Some(m) = mesh {
            let size = meshes[m].size;
            item.shape = Some(ShapeSpec::Box {
                size: (size.x, size.y, size.z),
            });
        }
    }
    (meshes, kind_mesh, hasher.finalize().to_hex().to_string())
}

/// Reads the scene's dialogue file (or takes the built-in one) and resolves it against the
/// scene's kinds; its problems are reported under the `dialogue` field with the dialogue
/// file's own line and column or field path.
fn load_scene_dialogue(
    file: &SceneFile,
    folder: &Path,
) -> Result<(Dialogue, String), Vec<Diagnostic>> {
    let Some(name) = &file.dialogue else {
        let d = load_dialogue(DEFAULT_DIALOGUE, &file.kinds, false)
            .map_err(|p| in_dialogue_file(Path::new("(built-in) assets/dialogue/en.ron"), p))?;
        return Ok((d, DEFAULT_DIALOGUE.to_string()));
    };
    let path = folder.join(name);
    let text = crate::input::read_text(&path, crate::input::MAX_INPUT_BYTES).map_err(|e| {
        vec![Diagnostic::field(
            "dialogue",
            format!("cannot read dialogue file {}: {e}", path.display()),
            "the path is relative to the scene file's folder, e.g. \"../dialogue/en.ron\"",
        )]
    })?;
    let d = load_dialogue(&text, &file.kinds, true).map_err(|p| in_dialogue_file(&path, p))?;
    Ok((d, text))
}

/// Problems of the dialogue file, reported under the scene's `dialogue` field with the
/// dialogue file's own line and column or field path.
fn in_dialogue_file(path: &Path, problems: Vec<Diagnostic>) -> Vec<Diagnostic> {
    problems
        .into_iter()
        .map(|p| {
            let at = match &p.location {
                super::Location::Span { line, col } => format!("{line}:{col}"),
                super::Location::Field(f) => f.clone(),
            };
            Diagnostic::field(
                "dialogue",
                format!("{}:{at}: {}", path.display(), p.message),
                p.hint,
            )
        })
        .collect()
}

/// Reads the URDF named by the scene and builds the arm model.
fn load_arm(file: &SceneFile, folder: &Path) -> Result<(ArmModel, String), Diagnostic> {
    let urdf_path = folder.join(&file.robot.urdf);
    let text = crate::input::read_text(&urdf_path, crate::input::MAX_INPUT_BYTES).map_err(|e| {
        Diagnostic::field(
            "robot.urdf",
            format!("cannot read URDF file {}: {e}", urdf_path.display()),
            "the path is relative to the scene file's folder, e.g. \"../robots/va5_arm.urdf\"",
        )
    })?;
    let robot = urdf_rs::read_from_string(&text).map_err(|e| {
        Diagnostic::field(
            "robot.urdf",
            format!("URDF file {} is not valid: {e}", urdf_path.display()),
            "fix the URDF's XML (see assets/robots/va5_arm.urdf for a working example)",
        )
    })?;
    let tree = KinematicTree::from_urdf(&robot).map_err(|e| {
        Diagnostic::field(
            "robot.urdf",
            format!("URDF file {}: {e}", urdf_path.display()),
            "fix the robot description",
        )
    })?;
    let r = &file.robot;
    let base = Pose3::from_parts(
        Vec3::new(r.base.0, r.base.1, r.base.2),
        Quat::from_rotation_z(r.yaw_deg.to_radians()),
    );
    let arm = ArmModel::new(tree, base, &r.tool_link, &r.finger_joints, &r.home).map_err(|e| {
        let field = match e {
            crate::kinematics::ArmError::BadFinger(_) => "robot.finger_joints",
            crate::kinematics::ArmError::UnknownHomeJoint(_) => "robot.home",
            _ => "robot.tool_link",
        };
        Diagnostic::field(
            field,
            e.to_string(),
            "names must match the URDF's <joint name> and <link name> entries",
        )
    })?;
    Ok((arm, text))
}
