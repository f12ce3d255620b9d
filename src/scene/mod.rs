//! Scene assets: the file format researchers edit, its parser and its validator.
//!
//! A [`Scene`] only exists once its file parsed and passed every check; everything downstream
//! (the world, the task model, the renderer) can rely on its ids and numbers being sound.

mod dialogue;
mod error;
mod format;
pub mod geometry;
mod load;
pub mod mesh_asset;
mod model;
mod parse;
mod summary;
mod validate;

pub use dialogue::{DEFAULT_DIALOGUE, Dialogue, DialogueFile, SpeechAct, load_dialogue};
pub use error::{Diagnostic, Location, SceneError, render_diagnostics};
pub use format::*;
pub use mesh_asset::{MeshAsset, MeshLibrary};
pub use model::Scene;
pub use parse::parse_scene;
pub use summary::summary;
pub use validate::{
    LEG_OFFSET, LEG_RADIUS, SHOULDER_OFFSET, human_can_reach, human_can_reach_within, shoulders,
};
