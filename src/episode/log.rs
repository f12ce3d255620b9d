//! The episode log (`<condition>.log.json`): everything needed to replay an episode and to
//! audit each decision. Versioned; loading checks the version, the JSON and the contents and
//! says what is wrong, never panics.
//!
//! Format 6 (current), one JSON object:
//! * `format` (3), `program_version`, `program_revision` (git commit);
//! * `scene` (name), `scene_path` (as given to `render`), `scene_hash`, `model_hash`,
//!   `agent_hash` (everything but the weights that defines the behaviour);
//! * `condition`, `weights` (`[[virtue, weight], …]`), `driver` (`planner`, `script:NAME`);
//! * `seed`, `simulations`, `particles`, `max_seconds`, `physics_hz`;
//! * `steps`, `final_hash` (full blake3 of the world state), `final_bodies`;
//! * `metrics` (a row of metrics.csv), `lines` (everything said, with times);
//! * `decisions`: per decision its step, time, observation, belief summary, action, reward
//!   terms, the margin to the best alternative with its standard error and whether it was a
//!   tie, every root action's visits, value, standard error and terms, planner figures, what
//!   was said and every named body's pose;
//! * `step_hashes`: the world-state hash after each physics step, cut to 16 hex digits;
//! * `digest`: blake3 of the log's JSON with `digest` empty (an edit after writing shows).
//!
//! Older formats cannot be replayed (1 and 2: no root-action statistics or agent hash; 3–5:
//! other metrics, among them `requests_answered`, dropped in 6 as it equalled `claims_made`):
//! re-render to get a format 7 log.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::world::BodyPose;

use super::demo::SpokenLine;
use super::study::{DecisionLog, EpisodeRun, Metrics};

/// Version of the episode log format written by this program.
pub const LOG_FORMAT_VERSION: u32 = 7;

/// An episode log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EpisodeLog {
    pub format: u32,
    pub program_version: String,
    /// The git commit of the program that wrote the log (`-dirty` with uncommitted changes).
    pub program_revision: String,
    pub scene: String,
    pub scene_path: PathBuf,
    pub scene_hash: String,
    pub model_hash: String,
    /// Hash of everything but the weights that defines the agent's behaviour (the same for
    /// every condition of a study; see `episode/agent.rs`).
    pub agent_hash: String,
    pub condition: String,
    pub weights: Vec<(String, f64)>,
    pub driver: String,
    pub seed: u64,
    pub simulations: u64,
    pub particles: usize,
    pub max_seconds: f64,
    pub physics_hz: u32,
    pub steps: u64,
    pub final_hash: String,
    pub final_bodies: Vec<BodyPose>,
    pub metrics: Metrics,
    pub lines: Vec<SpokenLine>,
    pub decisions: Vec<DecisionLog>,
    pub step_hashes: Vec<String>,
    /// blake3 of the log's JSON with this field empty: an edit after writing shows.
    pub digest: String,
}

/// What is wrong with a log file.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("cannot read episode log {0}: {1}")]
    Read(PathBuf, std::io::Error),
    #[error(
        "{0}:{1}:{2}: error: not a complete episode log ({3})\n    hint: the file is truncated or damaged; make it again with `virtuesim render`"
    )]
    Damaged(PathBuf, usize, usize, String),
    #[error(
        "{0}: error: episode log format {1} is not supported (this program reads format {LOG_FORMAT_VERSION})\n    hint: {2}"
    )]
    UnknownVersion(PathBuf, u32, String),
    #[error("{0}: error at `{1}`: {2}\n    hint: {3}")]
    Invalid(PathBuf, String, String, String),
}

#[derive(Deserialize)]
struct FormatProbe {
    format: u32,
}

fn is_short_hash(h: &str) -> bool {
    h.len() == 16
        && h.bytes()
            .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase())
}

impl EpisodeLog {
    /// Builds the log of a finished run.
    #[allow(clippy::too_many_arguments)]
    pub fn from_run(
        run: &EpisodeRun,
        scene: &crate::scene::Scene,
        model_hash: &str,
        condition: &str,
        weights: &[(String, f64)],
        driver: String,
        config: &super::study::EpisodeConfig,
    ) -> Self {
        Self {
            format: LOG_FORMAT_VERSION,
            program_version: env!("CARGO_PKG_VERSION").into(),
            program_revision: super::PROGRAM_REVISION.into(),
            scene: scene.file.name.clone(),
            scene_path: scene.path.clone(),
            scene_hash: scene.hash.clone(),
            model_hash: model_hash.into(),
            agent_hash: run.agent_hash.clone(),
            condition: condition.into(),
            weights: weights.to_vec(),
            driver,
            seed: config.seed,
            simulations: config.plan.simulations,
            particles: config.plan.particles,
            max_seconds: config.max_seconds,
            physics_hz: scene.file.timing.physics_hz,
            steps: run.steps,
            final_hash: run.final_hash.clone(),
            final_bodies: run.final_bodies.clone(),
            metrics: run.metrics.clone(),
            lines: run.lines.clone(),
            decisions: run.decisions.clone(),
            step_hashes: run.step_hashes.clone(),
            digest: String::new(),
        }
        .with_digest()
    }

    /// The log with its [`EpisodeLog::digest`] filled in.
    pub fn with_digest(mut self) -> Self {
        self.digest = self.computed_digest();
        self
    }

    /// blake3 of the log's JSON with `digest` empty.
    pub fn computed_digest(&self) -> String {
        let mut copy = self.clone();
        copy.digest.clear();
        let json = copy.to_json().unwrap_or_default();
        blake3::hash(json.as_bytes()).to_hex().to_string()
    }

    /// Reads and checks a log file.
    pub fn load(path: &Path) -> Result<Self, LogError> {
        let bytes = crate::input::read_bytes(path, crate::input::MAX_INPUT_BYTES)
            .map_err(|e| LogError::Read(path.to_path_buf(), e))?;
        Self::from_json(&bytes, path)
    }

    /// Parses and checks a log; `path` only names it in errors.
    pub fn from_json(bytes: &[u8], path: &Path) -> Result<Self, LogError> {
        let damaged = |e: serde_json::Error| {
            LogError::Damaged(path.to_path_buf(), e.line(), e.column(), e.to_string())
        };
        // The version first, so that an old or future log gets the right message rather than
        // a complaint about some field.
        let probe: FormatProbe = serde_json::from_slice(bytes).map_err(damaged)?;
        if probe.format != LOG_FORMAT_VERSION {
            let hint = if probe.format < LOG_FORMAT_VERSION {
                "older logs have lines without their lengths (format 6), other metrics (formats 3–5), no root-action statistics or agent hash (format 2) or no body poses (format 1); re-render the episode to replay it"
            } else {
                "the log comes from a newer virtuesim; replay it with that version"
            };
            return Err(LogError::UnknownVersion(
                path.to_path_buf(),
                probe.format,
                hint.into(),
            ));
        }
        let log: EpisodeLog = serde_json::from_slice(bytes).map_err(damaged)?;
        log.validate(path)?;
        Ok(log)
    }

    fn validate(&self, path: &Path) -> Result<(), LogError> {
        let invalid = |field: String, msg: String, hint: &str| {
            LogError::Invalid(path.to_path_buf(), field, msg, hint.into())
        };
        let remake = "the log was edited or damaged; make it again with `virtuesim render`";
        if self.physics_hz == 0 {
            return Err(invalid("physics_hz".into(), "is 0".into(), remake));
        }
        if self.simulations == 0 {
            return Err(invalid(
                "simulations".into(),
                "is 0 (the planner needs at least one per decision)".into(),
                remake,
            ));
        }
        if self.step_hashes.len() as u64 != self.steps {
            return Err(invalid(
                "step_hashes".into(),
                format!(
                    "holds {} hashes for {} steps",
                    self.step_hashes.len(),
                    self.steps
                ),
                remake,
            ));
        }
        if let Some(i) = self.step_hashes.iter().position(|h| !is_short_hash(h)) {
            return Err(invalid(
                format!("step_hashes[{i}]"),
                format!("{:?} is not 16 lowercase hex digits", self.step_hashes[i]),
                remake,
            ));
        }
        for (name, w) in &self.weights {
            if !(w.is_finite() && *w >= 0.0) {
                return Err(invalid(
                    format!("weights.{name}"),
                    format!("weight {w} is not a finite number ≥ 0"),
                    remake,
                ));
            }
        }
        let mut last = 0u64;
        for (i, d) in self.decisions.iter().enumerate() {
            if d.step < last || d.step > self.steps {
                return Err(invalid(
                    format!("decisions[{i}].step"),
                    format!(
                        "step {} is out of order or past the episode's {} steps",
                        d.step, self.steps
                    ),
                    remake,
                ));
            }
            last = d.step;
        }
        if !(self.max_seconds.is_finite() && self.max_seconds > 0.0) {
            return Err(invalid(
                "max_seconds".into(),
                format!("{} is not a positive number of seconds", self.max_seconds),
                remake,
            ));
        }
        Ok(())
    }

    /// The log as JSON text.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }
}
