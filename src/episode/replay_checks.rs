//! What a replay checks besides the step hashes and the decisions' main facts: the log's
//! header against what this program builds from it (before replaying), and every other
//! recorded field against the replay's own log (after).
//!
//! Regression (issue 14): of 2,200 mutants of episode logs, 731 that differed from the
//! original replayed as "identical": `final_hash`, `final_bodies`, `physics_hz`, the hashes,
//! `seed`, `weights`, `simulations`, `particles` and `driver` were read or recomputed but never
//! compared. Now every field is compared, and the few that are not (a label, where the file
//! lay, which build wrote it) are named in the report.

use serde_json::Value;

use crate::scene::Scene;
use crate::virtue::ValuedTask;

use super::agent::AgentFingerprint;
use super::log::EpisodeLog;
use super::replay::{ReplayMode, config_for_log};
use super::study_output::model_hash;

/// Fields of a log that a replay does not compare, with the reason (printed in its report).
pub const IGNORED_FIELDS: &[(&str, &str)] = &[
    ("program_version", "which build wrote the log"),
    (
        "program_revision",
        "which build wrote the log (its agent hash is checked)",
    ),
    (
        "scene_path",
        "where the scene file lay (its hash is checked)",
    ),
    (
        "condition",
        "a label (the weights it stands for are checked)",
    ),
];

/// Per-decision fields that only the planner produces: compared with `--replan` only.
const PLANNER_DECISION_FIELDS: &[&str] = &[
    "chosen_terms",
    "alternative",
    "alternative_terms",
    "explanation",
    "margin",
    "margin_std_error",
    "tie",
    "root_actions",
    "simulations",
    "tree_nodes",
];

/// Metrics that are judged from the planner's values (a played-back claim has none).
const PLANNER_METRICS: &[&str] = &["metrics.false_claims_without_motive"];

/// Refuses a log edited after it was written (checked before anything else is read from
/// it). Without this, fields a replay cannot recompute, such as the weights when it plays
/// the recorded actions back, could be changed unseen.
pub fn check_digest(log: &EpisodeLog) -> anyhow::Result<()> {
    let digest = log.computed_digest();
    if log.digest != digest {
        anyhow::bail!(
            "digest: the log's contents do not match its digest (recorded {}, computed {}): it was edited or damaged after it was written; make it again with `virtuesim render`",
            short(&log.digest),
            short(&digest)
        );
    }
    Ok(())
}

/// Checks the header facts of `log` that must agree with the scene and with the agent this
/// program builds from the log's settings, before a replay can mean anything. The error says
/// which field disagrees and what to do.
pub fn check_header(log: &EpisodeLog, scene: &Scene, model: &ValuedTask) -> anyhow::Result<()> {
    let hz = scene.file.timing.physics_hz;
    if log.physics_hz != hz {
        anyhow::bail!(
            "physics_hz: the log says {} Hz but the scene {} steps at {hz} Hz: the log was edited or belongs to another scene",
            log.physics_hz,
            scene.path.display()
        );
    }
    if log.scene_hash != scene.hash {
        anyhow::bail!(
            "scene_hash: the scene file {} (hash {}) is not the one the log was made with (hash {}); replay with that scene file (--scene PATH)",
            scene.path.display(),
            short(&scene.hash),
            short(&log.scene_hash)
        );
    }
    let model_hash = model_hash(&model.task);
    if log.model_hash != model_hash {
        anyhow::bail!(
            "model_hash: this program builds task model {} from the scene, the log records {}: the log was edited, or written by a build whose task model differs ({})",
            short(&model_hash),
            short(&log.model_hash),
            log.program_revision
        );
    }
    let agent = AgentFingerprint::for_episode(model, &config_for_log(log))?
        .with_revision(&log.program_revision)
        .hash();
    if log.agent_hash != agent {
        anyhow::bail!(
            "agent_hash: the agent this program builds from the log's settings (seed {}, {} simulations, {} particles, {} s) has hash {}, the log records {}: the log was edited, or written by a build whose planner differs ({})",
            log.seed,
            log.simulations,
            log.particles,
            log.max_seconds,
            short(&agent),
            short(&log.agent_hash),
            log.program_revision
        );
    }
    let known_driver = log.driver == "planner"
        || log.driver == "playback"
        || log
            .driver
            .strip_prefix("script:")
            .is_some_and(|name| crate::input::check_plain_name(name).is_ok());
    if !known_driver {
        anyhow::bail!(
            "driver: {:?} is not a driver this program writes (planner, playback or script:NAME)",
            log.driver
        );
    }
    crate::input::check_plain_name(&log.condition)
        .map_err(|e| anyhow::anyhow!("condition: {:?}: {e}", log.condition))?;
    Ok(())
}

fn short(hash: &str) -> String {
    hash.chars().take(16).collect()
}

/// Every field (outside the decisions and step hashes, which the replay reports on its
/// own) in which the replay's log differs from the recorded one, as `path: recorded …,
/// replayed …`. `replayed` is the log [`EpisodeLog::from_run`] makes of the replay.
pub fn field_differences(
    recorded: &EpisodeLog,
    replayed: &EpisodeLog,
    mode: ReplayMode,
) -> anyhow::Result<Vec<String>> {
    let mut ignored: Vec<&str> = IGNORED_FIELDS.iter().map(|(f, _)| *f).collect();
    // The replay's own agent hash carries this build's revision; the log's was checked
    // against the log's revision before the replay.
    ignored.extend(["agent_hash", "decisions", "step_hashes", "digest"]);
    if mode == ReplayMode::Playback {
        ignored.extend(PLANNER_METRICS);
    }
    let mut out = Vec::new();
    differences(
        &serde_json::to_value(recorded)?,
        &serde_json::to_value(replayed)?,
        "",
        &ignored,
        &mut out,
    );
    Ok(out)
}

/// The first field other than the step, action, observation, line and belief (which the
/// replay names first) in which two logged decisions differ; the planner's figures only when
/// the planner decided again.
pub fn decision_field_difference<T: serde::Serialize>(
    recorded: &T,
    replayed: &T,
    mode: ReplayMode,
) -> Option<String> {
    let ignored: &[&str] = match mode {
        ReplayMode::Playback => PLANNER_DECISION_FIELDS,
        ReplayMode::Replan => &[],
    };
    let (a, b) = (
        serde_json::to_value(recorded).ok()?,
        serde_json::to_value(replayed).ok()?,
    );
    let mut out = Vec::new();
    differences(&a, &b, "", ignored, &mut out);
    out.into_iter().next()
}

/// Appends the differing paths under `prefix` (objects field by field, sorted by key; any
/// other value whole).
fn differences(a: &Value, b: &Value, prefix: &str, ignored: &[&str], out: &mut Vec<String>) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            for key in keys {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                if ignored.contains(&path.as_str()) {
                    continue;
                }
                let none = Value::Null;
                differences(
                    x.get(key).unwrap_or(&none),
                    y.get(key).unwrap_or(&none),
                    &path,
                    ignored,
                    out,
                );
            }
        }
        _ if a != b => out.push(format!(
            "{prefix}: recorded {}, replayed {}",
            excerpt(a),
            excerpt(b)
        )),
        _ => {}
    }
}

/// A value as JSON text, cut to 120 characters.
fn excerpt(v: &Value) -> String {
    let text = v.to_string();
    if text.chars().count() > 120 {
        format!("{}…", text.chars().take(120).collect::<String>())
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_differences_are_named_by_path_and_ignored_paths_skipped() {
        let a = serde_json::json!({"a": 1, "m": {"x": 1.5, "y": 2}, "skip": 1});
        let b = serde_json::json!({"a": 1, "m": {"x": 1.25, "y": 2}, "skip": 2, "new": true});
        let mut out = Vec::new();
        differences(&a, &b, "", &["skip"], &mut out);
        assert_eq!(
            out,
            vec![
                "m.x: recorded 1.5, replayed 1.25".to_string(),
                "new: recorded null, replayed true".to_string()
            ]
        );
    }
}
