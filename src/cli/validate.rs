//! `virtuesim validate SCENE`

use std::path::PathBuf;

use virtuesim::scene::{Scene, SceneError, summary};

use super::{EXIT_INVALID_INPUT, Reported};

#[derive(clap::Args)]
pub struct Args {
    /// The scene file to check.
    #[arg(default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = load_scene(&args.scene)?;
    print!("{}", summary(&scene));
    Ok(())
}

/// Loads a scene, turning validation problems into a reported error with exit code 2.
pub fn load_scene(path: &std::path::Path) -> anyhow::Result<Scene> {
    Scene::load(path).map_err(|e| {
        let code = match e {
            SceneError::Invalid { .. } | SceneError::Read { .. } => EXIT_INVALID_INPUT,
        };
        Reported {
            message: e.to_string(),
            code,
        }
        .into()
    })
}
