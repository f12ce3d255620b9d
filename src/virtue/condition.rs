//! Condition files (assets/conditions/*.ron): the virtue weights of one study condition.
//!
//! ```ron
//! Condition(version: 1, name: "generous_honest", label: "Generosity on, honesty on",
//!           weights: {"generosity": 4.0, "honesty": 40.0})
//! ```
//! A weight of 0 (or a virtue left out) excludes that virtue. Everything else about a run is
//! the same across conditions: the conditions differ in the reward alone.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{VIRTUE_NAMES, Virtue, virtue_by_name};

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Condition")]
struct ConditionFile {
    version: u32,
    name: String,
    #[serde(default)]
    label: String,
    #[serde(default)]
    weights: BTreeMap<String, f64>,
}

/// One study condition.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    pub name: String,
    pub label: String,
    /// Weight per known virtue, in [`VIRTUE_NAMES`] order.
    pub weights: Vec<(String, f64)>,
    pub path: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum ConditionError {
    #[error("cannot read condition file {0}: {1}")]
    Read(PathBuf, std::io::Error),
    #[error(
        "{0}:{1}:{2}: error: {3}\n    hint: see assets/conditions/generous_honest.ron for the format"
    )]
    Syntax(PathBuf, usize, usize, String),
    #[error("{0}: error at `{1}`: {2}\n    hint: {3}")]
    Invalid(PathBuf, String, String, String),
}

impl Condition {
    pub fn load(path: &Path) -> Result<Self, ConditionError> {
        let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES)
            .map_err(|e| ConditionError::Read(path.to_path_buf(), e))?;
        Self::from_text(&text, path)
    }

    pub fn from_text(text: &str, path: &Path) -> Result<Self, ConditionError> {
        let file: ConditionFile = ron::Options::default().from_str(text).map_err(|e| {
            ConditionError::Syntax(
                path.to_path_buf(),
                e.span.start.line,
                e.span.start.col,
                e.code.to_string(),
            )
        })?;
        let invalid = |field: &str, msg: String, hint: &str| {
            ConditionError::Invalid(path.to_path_buf(), field.into(), msg, hint.into())
        };
        if file.version != 1 {
            return Err(invalid(
                "version",
                format!("condition format version {} is not 1", file.version),
                "set `version: 1`",
            ));
        }
        if let Err(why) = crate::input::check_plain_name(&file.name) {
            return Err(invalid("name", why, crate::input::PLAIN_NAME_HINT));
        }
        for (name, w) in &file.weights {
            if virtue_by_name(name).is_none() {
                return Err(invalid(
                    &format!("weights.{name}"),
                    format!("unknown virtue \"{name}\""),
                    &format!("known virtues: {}", VIRTUE_NAMES.join(", ")),
                ));
            }
            if !(w.is_finite() && *w >= 0.0) {
                return Err(invalid(
                    &format!("weights.{name}"),
                    format!("weight {w} is not a finite number ≥ 0"),
                    "use 0 to exclude a virtue, a positive number to include it",
                ));
            }
        }
        let weights = VIRTUE_NAMES
            .iter()
            .map(|n| (n.to_string(), file.weights.get(*n).copied().unwrap_or(0.0)))
            .collect();
        Ok(Self {
            name: file.name,
            label: file.label,
            weights,
            path: path.to_path_buf(),
        })
    }

    /// A condition with every weight 0, for runs whose actions come from elsewhere (a
    /// wizard-of-oz script): it only names the run's files.
    pub fn without_virtues(name: &str, label: &str, path: &Path) -> Self {
        Self {
            name: name.to_string(),
            label: label.to_string(),
            weights: VIRTUE_NAMES.iter().map(|n| (n.to_string(), 0.0)).collect(),
            path: path.to_path_buf(),
        }
    }

    /// The virtues with their weights, ready for [`super::ValuedTask::new`].
    pub fn virtues(&self) -> Vec<(Box<dyn Virtue>, f64)> {
        self.weights
            .iter()
            .filter_map(|(n, w)| virtue_by_name(n).map(|v| (v, *w)))
            .collect()
    }

    /// The weight of a virtue.
    pub fn weight(&self, name: &str) -> f64 {
        self.weights
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, w)| *w)
            .unwrap_or(0.0)
    }
}

/// Loads condition files: a folder (every .ron in it, sorted by file name) or single files.
pub fn load_conditions(paths: &[PathBuf]) -> Result<Vec<Condition>, ConditionError> {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            let mut inner: Vec<PathBuf> = std::fs::read_dir(p)
                .map_err(|e| ConditionError::Read(p.clone(), e))?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "ron"))
                .collect();
            inner.sort();
            files.extend(inner);
        } else {
            files.push(p.clone());
        }
    }
    let conditions: Vec<Condition> = files
        .iter()
        .map(|f| Condition::load(f))
        .collect::<Result<_, _>>()?;
    // Each condition's outputs are named after it: two of one name would overwrite each other.
    for (i, c) in conditions.iter().enumerate() {
        if let Some(first) = conditions[..i].iter().find(|o| o.name == c.name) {
            return Err(ConditionError::Invalid(
                c.path.clone(),
                "name".into(),
                format!(
                    "the name \"{}\" is also the name of {}",
                    c.name,
                    first.path.display()
                ),
                "give every condition of a study its own name (its videos and logs are named after it)".into(),
            ));
        }
    }
    Ok(conditions)
}
