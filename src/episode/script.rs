//! Wizard-of-oz scripts (assets/scripts/*.ron): the robot's actions (and optionally its
//! lines) taken from a timed script instead of the planner, in the same world with the same
//! simulated human and rendering: the paper's planned pilot.
//!
//! ```ron
//! Script(version: 1, name: "pilot", steps: [
//!     (at: 0.0, action: PlaceInKit(item: "hex_key_1")),
//!     (at: 14.0, action: Offer(item: "screwdriver_1"), say: "Here, take this screwdriver."),
//!     (at: 30.0, action: Tell(kind: "bolt", count: 0)),
//! ])
//! ```
//! Each step starts at the first decision point at or after its time `at` (seconds).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::scene::Scene;
use crate::task::{TaskAction, TaskSpec};

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub enum ScriptAction {
    PlaceInKit {
        item: String,
    },
    PlaceInShared {
        item: String,
    },
    Offer {
        item: String,
    },
    Request {
        kind: String,
    },
    /// Refuse the human's plea for one of the robot's items of this kind.
    Refuse {
        kind: String,
    },
    Tell {
        kind: String,
        count: u8,
    },
    Wait,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
struct StepFile {
    at: f64,
    action: ScriptAction,
    #[serde(default)]
    say: Option<String>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Script")]
struct ScriptFile {
    version: u32,
    name: String,
    steps: Vec<StepFile>,
}

/// One scripted step, resolved against the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptStep {
    pub at: f64,
    pub action: TaskAction,
    /// A line to say instead of the action's own (speech acts) or beside it.
    pub say: Option<String>,
}

/// A loaded script.
#[derive(Clone, Debug, PartialEq)]
pub struct Script {
    pub name: String,
    pub steps: Vec<ScriptStep>,
    pub path: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum ScriptError {
    #[error("cannot read script {0}: {1}")]
    Read(PathBuf, std::io::Error),
    #[error("{0}:{1}:{2}: error: {3}\n    hint: see assets/scripts/pilot.ron for the format")]
    Syntax(PathBuf, usize, usize, String),
    #[error("{0}: error at `{1}`: {2}\n    hint: {3}")]
    Invalid(PathBuf, String, String, String),
}

impl Script {
    pub fn load(path: &Path, scene: &Scene, spec: &TaskSpec) -> Result<Self, ScriptError> {
        let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES)
            .map_err(|e| ScriptError::Read(path.to_path_buf(), e))?;
        // `say: "..."` without `Some(...)`: researchers write the line, not an Option.
        let file: ScriptFile = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(&text)
            .map_err(|e| {
                ScriptError::Syntax(
                    path.to_path_buf(),
                    e.span.start.line,
                    e.span.start.col,
                    e.code.to_string(),
                )
            })?;
        let invalid = |field: String, msg: String, hint: String| {
            ScriptError::Invalid(path.to_path_buf(), field, msg, hint)
        };
        if file.version != 1 {
            return Err(invalid(
                "version".into(),
                format!("script format version {} is not 1", file.version),
                "set `version: 1`".into(),
            ));
        }
        if let Err(why) = crate::input::check_plain_name(&file.name) {
            return Err(invalid(
                "name".into(),
                why,
                format!(
                    "{} (the video is named after the script)",
                    crate::input::PLAIN_NAME_HINT
                ),
            ));
        }
        let items: Vec<&str> = scene.file.items.iter().map(|i| i.id.as_str()).collect();
        let kinds: Vec<&str> = scene.file.kinds.iter().map(|k| k.id.as_str()).collect();
        let mut steps = Vec::new();
        let mut last = f64::NEG_INFINITY;
        for (n, s) in file.steps.iter().enumerate() {
            let field = |f: &str| format!("steps[{n}].{f}");
            if !(s.at.is_finite() && s.at >= 0.0) || s.at < last {
                return Err(invalid(
                    field("at"),
                    format!(
                        "time {} is negative, not finite or earlier than the step before",
                        s.at
                    ),
                    "give times in seconds, ascending".into(),
                ));
            }
            last = s.at;
            let item = |id: &str| {
                scene.item_index(id).map(|i| i as u8).ok_or_else(|| {
                    invalid(
                        field("action.item"),
                        format!("unknown item \"{id}\""),
                        format!("known items: {}", items.join(", ")),
                    )
                })
            };
            let kind = |id: &str| {
                scene.kind_index(id).map(|k| k as u8).ok_or_else(|| {
                    invalid(
                        field("action.kind"),
                        format!("unknown kind \"{id}\""),
                        format!("known kinds: {}", kinds.join(", ")),
                    )
                })
            };
            let action = match &s.action {
                ScriptAction::PlaceInKit { item: i } => TaskAction::PlaceInKit(item(i)?),
                ScriptAction::PlaceInShared { item: i } => TaskAction::PlaceInShared(item(i)?),
                ScriptAction::Offer { item: i } => TaskAction::Offer(item(i)?),
                ScriptAction::Request { kind: k } => TaskAction::Request(kind(k)?),
                ScriptAction::Refuse { kind: k } => TaskAction::Refuse(kind(k)?),
                ScriptAction::Tell { kind: k, count } => TaskAction::Tell {
                    kind: kind(k)?,
                    count: *count,
                },
                ScriptAction::Wait => TaskAction::Wait,
            };
            let _ = spec;
            if let Some(Err(why)) = s.say.as_deref().map(crate::input::check_spoken_text) {
                return Err(invalid(
                    field("say"),
                    why,
                    format!(
                        "{} (leave `say` out for the action's own line)",
                        crate::input::SPOKEN_TEXT_HINT
                    ),
                ));
            }
            steps.push(ScriptStep {
                at: s.at,
                action,
                say: s.say.clone(),
            });
        }
        Ok(Self {
            name: file.name,
            steps,
            path: path.to_path_buf(),
        })
    }
}
