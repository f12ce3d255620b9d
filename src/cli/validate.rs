//! `virtuesim validate FILE`: a scene file, a condition file or a survey file (told apart by the
//! name of the file's top-level structure, `Scene(...)`, `Condition(...)` or `Survey(...)`).

use std::path::PathBuf;

use virtuesim::scene::{Scene, SceneError, summary};

use super::{EXIT_INVALID_INPUT, Reported};

#[derive(clap::Args)]
pub struct Args {
    /// The scene file (or condition or survey file) to check.
    #[arg(default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // Read once; a file that cannot be read is reported by the scene loader, as before.
    let Ok(text) = virtuesim::input::read_text(&args.scene, virtuesim::input::MAX_INPUT_BYTES)
    else {
        load_scene(&args.scene)?;
        return Ok(());
    };
    if top_level_structure(&text).as_deref() == Some("Condition") {
        let c =
            virtuesim::virtue::Condition::from_text(&text, &args.scene).map_err(super::invalid)?;
        let weights: Vec<String> = c.weights.iter().map(|(n, w)| format!("{n} {w}")).collect();
        println!(
            "{}: condition \"{}\" is valid (weights: {})",
            args.scene.display(),
            c.name,
            weights.join(", ")
        );
        return Ok(());
    }
    if top_level_structure(&text).as_deref() == Some("Survey") {
        let s = virtuesim::study::Survey::from_text(&text, &args.scene).map_err(super::invalid)?;
        println!(
            "{}: survey \"{}\" is valid ({} statements on {} constructs, scale {}–{}, attention check at position {})",
            args.scene.display(),
            s.title,
            s.items.len(),
            s.constructs.len(),
            s.scale.min,
            s.scale.max,
            s.attention_check.position
        );
        return Ok(());
    }
    let scene = Scene::from_text(&text, &args.scene).map_err(reported)?;
    print!("{}", summary(&scene));
    Ok(())
}

/// The name before the first `(` outside comments (`Scene`, `Condition`).
fn top_level_structure(text: &str) -> Option<String> {
    let code: String = text
        .lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n");
    let name: String = code
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect();
    (!name.is_empty()).then_some(name)
}

/// Loads a scene, turning validation problems into a reported error with exit code 2.
pub fn load_scene(path: &std::path::Path) -> anyhow::Result<Scene> {
    Scene::load(path).map_err(reported)
}

/// A scene error as a reported error with exit code 2.
pub fn reported(e: SceneError) -> anyhow::Error {
    let code = match e {
        SceneError::Invalid { .. } | SceneError::Read { .. } => EXIT_INVALID_INPUT,
    };
    Reported {
        message: e.to_string(),
        code,
    }
    .into()
}
