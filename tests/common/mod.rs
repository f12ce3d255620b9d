//! Small helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::scene::Scene;

/// Path of a file relative to the crate root.
pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative)
}

/// The default scene, loaded and validated.
pub fn default_scene() -> Arc<Scene> {
    let path = repo_path("assets/scenes/toolkit.ron");
    Arc::new(Scene::load(&path).unwrap_or_else(|e| panic!("default scene must load: {e}")))
}

/// Index of the item with this id in the default scene.
pub fn item(scene: &Scene, id: &str) -> usize {
    scene
        .item_index(id)
        .unwrap_or_else(|| panic!("no item {id}"))
}

pub fn area(scene: &Scene, id: &str) -> usize {
    scene
        .area_index(id)
        .unwrap_or_else(|| panic!("no area {id}"))
}

/// The virtuesim binary of this build, run from the repository root.
pub fn virtuesim() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_virtuesim"));
    c.current_dir(repo_path(""));
    c
}

/// A finished command's stdout and stderr together, for assertions and failure messages.
pub fn output_text(o: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// One recorded step of a hand-written POMDP history, for the bench scorers' tests: they
/// read only the state, action and observation, so the reward and belief are blank.
pub fn recorded_step<S, A, O>(
    state: S,
    action: A,
    observation: O,
) -> virtuesim::pomdp::HistoryStep<S, A, O> {
    virtuesim::pomdp::HistoryStep {
        state,
        action,
        observation,
        reward: virtuesim::pomdp::Reward::zero(2),
        belief: virtuesim::pomdp::BeliefSummary {
            particles: 1,
            ess: 1.0,
            reinvigorated: false,
            features: Vec::new(),
        },
        diagnostics: None,
    }
}
