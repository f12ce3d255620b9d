//! The neutrality proof: a fingerprint of everything that defines a condition's behaviour
//! except its virtue weights, taken from the agent as built, and the check that every
//! condition of a study has the same one.
//!
//! The study's claim is that the four conditions differ only in R. Each condition's agent is
//! therefore built on its own, from the files (scene, condition, planner settings), and
//! fingerprinted from what was built: the task model, the virtues (names and definitions,
//! not weights), the planner's complete configuration as it will run, the belief's settings,
//! the seed, the episode length and the program's revision. A planner setting read from the
//! condition, a task constant that depends on a weight, or a per-condition seed changes a
//! part and is caught, named, before any episode runs.

use std::fmt::Write as _;

use crate::pomdp::PftDpwConfig;
use crate::virtue::ValuedTask;

use super::model_run::{PlanConfig, planner};
use super::study::{EpisodeConfig, MAX_NEED_HYPOTHESES};

/// The program's revision (the git commit, `-dirty` with uncommitted source changes).
pub const PROGRAM_REVISION: &str = env!("VIRTUESIM_REVISION");

/// Everything but the weights that defines an agent's behaviour, as named parts whose text
/// is compared and hashed.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentFingerprint {
    pub parts: Vec<(&'static str, String)>,
}

impl AgentFingerprint {
    /// The fingerprint of an agent with this model, planner configuration and episode.
    pub fn of(model: &ValuedTask, planner: &PftDpwConfig, episode: &EpisodeConfig) -> Self {
        let PlanConfig {
            simulations,
            particles,
            max_steps,
        } = episode.plan;
        let mut virtues = String::new();
        for (v, _weight) in model.virtues.iter() {
            let _ = write!(virtues, "{}: {v:?}; field {}; ", v.name(), v.field());
        }
        Self {
            parts: vec![
                ("program_revision", PROGRAM_REVISION.to_string()),
                ("task_model", format!("{:?}", model.task)),
                ("virtues", virtues),
                ("planner", format!("pft-dpw {planner:?}")),
                (
                    "plan",
                    format!(
                        "simulations {simulations}, particles {particles}, max_steps {max_steps}"
                    ),
                ),
                (
                    "belief",
                    format!("need hypotheses ≤ {MAX_NEED_HYPOTHESES}, prior from the task model"),
                ),
                ("seed", episode.seed.to_string()),
                ("max_seconds", format!("{:?}", episode.max_seconds)),
            ],
        }
    }

    /// The fingerprint of the agent [`run_study_episode`](super::run_study_episode) builds
    /// for `model` (the same [`planner`] constructor).
    pub fn for_episode(model: &ValuedTask, episode: &EpisodeConfig) -> anyhow::Result<Self> {
        let planner = planner(model, episode.plan.simulations)?;
        Ok(Self::of(model, planner.config(), episode))
    }

    /// The same fingerprint as if made by the program revision `revision` (to check a log
    /// written by another build: everything else must still agree).
    pub fn with_revision(mut self, revision: &str) -> Self {
        for (name, text) in &mut self.parts {
            if *name == "program_revision" {
                *text = revision.to_string();
            }
        }
        self
    }

    /// blake3 over every part, as `name=text` lines.
    pub fn hash(&self) -> String {
        let mut h = blake3::Hasher::new();
        for (name, text) in &self.parts {
            h.update(name.as_bytes());
            h.update(b"=");
            h.update(text.as_bytes());
            h.update(b"\n");
        }
        h.finalize().to_hex().to_string()
    }
}

/// Two conditions whose agents differ in more than their weights.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error(
    "conditions {first} and {other} differ in more than their virtue weights: their agents' {part} differ\n    {first}: {first_text}\n    {other}: {other_text}\n    hint: the conditions of a study may differ only in `weights`; whatever else differs must be the same in every condition (see README, \"The neutrality proof\")"
)]
pub struct NeutralityError {
    pub first: String,
    pub other: String,
    pub part: &'static str,
    pub first_text: String,
    pub other_text: String,
}

/// Checks that every condition's agent has the same fingerprint; returns its hash. The
/// error names the first part that differs and the two conditions (texts cut to 300
/// characters around the first difference).
pub fn verify_value_neutral(
    agents: &[(String, AgentFingerprint)],
) -> Result<String, Box<NeutralityError>> {
    let Some((first_name, first)) = agents.first() else {
        return Ok(AgentFingerprint { parts: Vec::new() }.hash());
    };
    for (name, fp) in &agents[1..] {
        let differing = first
            .parts
            .iter()
            .zip(&fp.parts)
            .find(|((pa, ta), (pb, tb))| pa != pb || ta != tb);
        let length_differs = first.parts.len() != fp.parts.len();
        if let Some(((part, a), (_, b))) = differing {
            let (a, b) = around_first_difference(a, b);
            return Err(Box::new(NeutralityError {
                first: first_name.clone(),
                other: name.clone(),
                part,
                first_text: a,
                other_text: b,
            }));
        }
        if length_differs {
            return Err(Box::new(NeutralityError {
                first: first_name.clone(),
                other: name.clone(),
                part: "list of parts",
                first_text: format!("{} parts", first.parts.len()),
                other_text: format!("{} parts", fp.parts.len()),
            }));
        }
    }
    Ok(first.hash())
}

/// Both texts cut to a window around their first differing character.
fn around_first_difference(a: &str, b: &str) -> (String, String) {
    let at = a
        .char_indices()
        .zip(b.chars())
        .find(|((_, x), y)| x != y)
        .map(|((i, _), _)| i)
        .unwrap_or(a.len().min(b.len()));
    let cut = |s: &str| {
        let mut start = at.saturating_sub(120).min(s.len());
        while !s.is_char_boundary(start) {
            start -= 1;
        }
        let mut end = (at + 180).min(s.len());
        while !s.is_char_boundary(end) {
            end += 1;
        }
        let mut out = String::new();
        if start > 0 {
            out.push('…');
        }
        out.push_str(&s[start..end]);
        if end < s.len() {
            out.push('…');
        }
        out
    };
    (cut(a), cut(b))
}

/// Builds every condition's agent on its own, from the scene and its condition file, and
/// checks that they agree in everything but their weights; returns the common agent hash.
/// Run before any episode, so that a study whose conditions differ in more than R is refused
/// before it writes anything.
pub fn preflight_value_neutral(
    scene: &crate::scene::Scene,
    conditions: &[crate::virtue::Condition],
    episode: &EpisodeConfig,
) -> anyhow::Result<String> {
    let mut agents = Vec::with_capacity(conditions.len());
    for c in conditions {
        let task = std::sync::Arc::new(super::task_model(scene)?);
        let model = ValuedTask::new(task, c.virtues());
        agents.push((
            c.name.clone(),
            AgentFingerprint::for_episode(&model, episode)?,
        ));
    }
    verify_value_neutral(&agents).map_err(|e| anyhow::Error::new(*e))
}
