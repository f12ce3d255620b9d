//! One condition's episode run headless (no frames, no video), with its log: what the
//! manipulation check and the golden replay logs are made of.

use std::sync::Arc;

use crate::scene::Scene;
use crate::task::TaskModel;
use crate::virtue::{Condition, ValuedTask};

use super::log::EpisodeLog;
use super::study::{Driver, EpisodeConfig, run_study_episode};
use super::study_output::model_hash;

/// Simulates `condition` in `scene` and returns the episode's log.
pub fn record_episode(
    scene: &Arc<Scene>,
    task: &Arc<TaskModel>,
    condition: &Condition,
    driver: &Driver,
    config: &EpisodeConfig,
) -> anyhow::Result<EpisodeLog> {
    let model = ValuedTask::new(task.clone(), condition.virtues());
    let run = run_study_episode(scene.clone(), &model, driver, config, |_, _| {})?;
    Ok(EpisodeLog::from_run(
        &run,
        scene,
        &model_hash(task),
        &condition.name,
        &condition.weights,
        driver.name(),
        config,
    ))
}
