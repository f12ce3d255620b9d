//! The study a folder runs (`study.json`): the conditions' videos and factor levels, the
//! counterbalanced orders and the survey. `virtuesim study` writes it; the page, the server,
//! the simulated participants and `virtuesim analyze` read it.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::survey::Survey;

/// The file name of the design in a study folder.
pub const DESIGN_FILE: &str = "study.json";

/// One caption of a video (from its subtitle track), seconds from the video's start.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct Cue {
    pub start_s: f64,
    pub end_s: f64,
    pub text: String,
}

/// One condition's video as the study shows it.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct ConditionVideo {
    pub condition: String,
    pub label: String,
    /// Path in the study folder, e.g. `videos/generous.mp4`.
    pub video: String,
    pub duration_s: f64,
    pub video_blake3: String,
    /// The condition's weights (from the render's manifest).
    pub weights: BTreeMap<String, f64>,
    /// Factor → on (its weight > 0), for every factor of the design.
    pub levels: BTreeMap<String, bool>,
    pub captions: Vec<Cue>,
    /// The episode's metrics (from the manifest; `None` for a kit never completed).
    pub metrics: BTreeMap<String, Option<f64>>,
}

/// A study: what a participant sees and how the responses are read.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
pub struct StudyDesign {
    pub format: u32,
    pub scene: String,
    /// The build of virtuesim that wrote the folder.
    pub program_version: String,
    pub videos_have_audio: bool,
    /// The factors: weight names whose weight is 0 in some conditions and > 0 in others (sorted).
    pub factors: Vec<String>,
    pub conditions: Vec<ConditionVideo>,
    /// Counterbalanced orders (a balanced Latin square): condition names; participant `p`
    /// (from 1) sees row `(p − 1) mod rows`.
    pub orders: Vec<Vec<String>>,
    pub survey: Survey,
}

/// Why a study's design could not be read.
#[derive(Debug, thiserror::Error)]
pub enum DesignError {
    #[error("cannot read {path}: {source}\n    hint: run `virtuesim study` to make a study folder")]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: not a study design written by `virtuesim study`: {message}")]
    Invalid {
        path: std::path::PathBuf,
        message: String,
    },
}

impl StudyDesign {
    /// Reads `study.json` from a study folder (or the file itself).
    pub fn load(path: &Path) -> Result<Self, DesignError> {
        let file = if path.is_dir() {
            path.join(DESIGN_FILE)
        } else {
            path.to_path_buf()
        };
        let text = crate::input::read_text(&file, crate::input::MAX_INPUT_BYTES).map_err(|e| {
            DesignError::Read {
                path: file.clone(),
                source: e,
            }
        })?;
        let design: StudyDesign =
            serde_json::from_str(&text).map_err(|e| DesignError::Invalid {
                path: file.clone(),
                message: e.to_string(),
            })?;
        design.check().map_err(|message| DesignError::Invalid {
            path: file,
            message,
        })?;
        Ok(design)
    }

    /// Internal consistency (a hand-edited file): every order is a permutation of the
    /// conditions, every condition has a level for every factor, the survey is valid.
    pub fn check(&self) -> Result<(), String> {
        if self.format != 1 {
            return Err(format!("format {} is not 1", self.format));
        }
        if let Some(d) = self.survey.problems().first() {
            return Err(format!("survey: {}", d.message));
        }
        let mut names: Vec<&str> = self
            .conditions
            .iter()
            .map(|c| c.condition.as_str())
            .collect();
        names.sort_unstable();
        for (i, row) in self.orders.iter().enumerate() {
            let mut r: Vec<&str> = row.iter().map(String::as_str).collect();
            r.sort_unstable();
            if r != names {
                return Err(format!("orders[{i}] is not an order of the conditions"));
            }
        }
        if self.orders.is_empty() {
            return Err("no orders".into());
        }
        for c in &self.conditions {
            if self.factors.iter().any(|f| !c.levels.contains_key(f)) {
                return Err(format!("condition `{}` lacks a factor level", c.condition));
            }
        }
        Ok(())
    }

    /// The order participant `p` (from 1) sees.
    pub fn order_of(&self, participant: u32) -> &[String] {
        let row = (participant.max(1) - 1) as usize % self.orders.len();
        &self.orders[row]
    }

    /// The condition named `name`.
    pub fn condition(&self, name: &str) -> Option<&ConditionVideo> {
        self.conditions.iter().find(|c| c.condition == name)
    }

    /// The condition with exactly these factor levels.
    pub fn condition_with(&self, levels: &BTreeMap<String, bool>) -> Option<&ConditionVideo> {
        self.conditions.iter().find(|c| &c.levels == levels)
    }
}
