//! Survey files (`assets/surveys/*.ron`): the statements rated after each video, their scale,
//! the construct each measures, reverse-coded statements and one attention check.
//!
//! Errors are reported like a scene's: a syntax error with file:line:col, a problem of meaning
//! with its field path, each with a hint.

use std::collections::BTreeSet;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::scene::{Diagnostic, Location, render_diagnostics};

/// The construct id the attention check's rows carry in a responses file.
pub const ATTENTION_CONSTRUCT: &str = "attention_check";

/// Most statements a survey may have (a survey is read after every video).
pub const MAX_ITEMS: usize = 60;

/// A Likert scale: integer responses `min..=max`, anchors for the two ends.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scale {
    pub min: i32,
    pub max: i32,
    pub low: String,
    pub high: String,
}

/// What some statements measure together.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Construct {
    pub id: String,
    pub label: String,
    /// The condition factor (a weight name of the condition files) this construct is the
    /// perception of; `None` for filler constructs.
    #[serde(default)]
    pub factor: Option<String>,
}

/// One statement.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SurveyItem {
    pub id: String,
    pub text: String,
    pub construct: String,
    /// Scored `max + min − response`.
    #[serde(default)]
    pub reverse: bool,
}

/// A statement with one right answer, shown at `position` among the statements (0-based).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AttentionCheck {
    pub id: String,
    pub text: String,
    pub answer: i32,
    pub position: usize,
}

/// A survey file's content, checked.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Survey")]
pub struct Survey {
    pub format: u32,
    pub title: String,
    pub consent: String,
    pub instructions: String,
    pub thanks: String,
    pub scale: Scale,
    pub constructs: Vec<Construct>,
    pub items: Vec<SurveyItem>,
    pub attention_check: AttentionCheck,
}

/// Why a survey file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SurveyError {
    #[error("cannot read survey file {path}: {source}")]
    Read {
        path: std::path::PathBuf,
        source: std::io::Error,
    },
    #[error("{}", render_diagnostics(path, diagnostics))]
    Invalid {
        path: std::path::PathBuf,
        diagnostics: Vec<Diagnostic>,
    },
}

impl Survey {
    /// Reads and checks a survey file.
    pub fn load(path: &Path) -> Result<Self, SurveyError> {
        let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES).map_err(|e| {
            SurveyError::Read {
                path: path.to_path_buf(),
                source: e,
            }
        })?;
        Self::from_text(&text, path)
    }

    /// Parses and checks a survey's text; `path` names it in messages.
    pub fn from_text(text: &str, path: &Path) -> Result<Self, SurveyError> {
        let invalid = |diagnostics| SurveyError::Invalid {
            path: path.to_path_buf(),
            diagnostics,
        };
        let survey: Survey = ron::Options::default().from_str(text).map_err(|e| {
            invalid(vec![Diagnostic {
                location: Location::Span {
                    line: e.span.start.line,
                    col: e.span.start.col,
                },
                message: e.code.to_string(),
                hint: "see assets/surveys/default.ron for the format".into(),
            }])
        })?;
        let problems = survey.problems();
        if problems.is_empty() {
            Ok(survey)
        } else {
            Err(invalid(problems))
        }
    }

    /// Every problem of meaning, in file order.
    pub fn problems(&self) -> Vec<Diagnostic> {
        let mut out = Vec::new();
        if self.format != 1 {
            out.push(Diagnostic::field(
                "format",
                format!("survey format {} is not 1", self.format),
                "set `format: 1`",
            ));
        }
        self.scale_problems(&mut out);
        self.construct_problems(&mut out);
        self.item_problems(&mut out);
        self.attention_problems(&mut out);
        out
    }

    fn scale_problems(&self, out: &mut Vec<Diagnostic>) {
        let s = &self.scale;
        if s.min >= s.max || s.max - s.min > 10 {
            out.push(Diagnostic::field(
                "scale",
                format!("the scale {}..{} has no room or too much", s.min, s.max),
                "use min < max with at most 11 points, e.g. `min: 1, max: 7`",
            ));
        }
    }

    fn construct_problems(&self, out: &mut Vec<Diagnostic>) {
        if self.constructs.is_empty() {
            out.push(Diagnostic::field(
                "constructs",
                "the survey measures no construct",
                "list at least one construct, e.g. `(id: \"warmth\", label: \"Warmth\")`",
            ));
        }
        let mut seen = BTreeSet::new();
        for (i, c) in self.constructs.iter().enumerate() {
            let at = format!("constructs[{i}].id");
            check_id(&c.id, &at, out);
            if c.id == ATTENTION_CONSTRUCT {
                out.push(Diagnostic::field(
                    at.clone(),
                    format!("`{ATTENTION_CONSTRUCT}` is reserved for the attention check"),
                    "choose another id",
                ));
            }
            if !seen.insert(c.id.as_str()) {
                out.push(Diagnostic::field(
                    at,
                    format!("construct `{}` is listed twice", c.id),
                    "give each construct its own id",
                ));
            }
            if let Some(f) = &c.factor
                && crate::input::check_plain_name(f).is_err()
            {
                out.push(Diagnostic::field(
                    format!("constructs[{i}].factor"),
                    format!("`{f}` is not a weight name"),
                    "name a weight of the condition files, or leave `factor` out",
                ));
            }
        }
    }

    fn item_problems(&self, out: &mut Vec<Diagnostic>) {
        if self.items.is_empty() || self.items.len() > MAX_ITEMS {
            out.push(Diagnostic::field(
                "items",
                format!("{} statements", self.items.len()),
                format!("list 1 to {MAX_ITEMS} statements"),
            ));
        }
        let constructs: Vec<&str> = self.constructs.iter().map(|c| c.id.as_str()).collect();
        let mut seen = BTreeSet::from([self.attention_check.id.as_str()]);
        for (i, item) in self.items.iter().enumerate() {
            check_id(&item.id, &format!("items[{i}].id"), out);
            if !seen.insert(item.id.as_str()) {
                out.push(Diagnostic::field(
                    format!("items[{i}].id"),
                    format!("statement id `{}` is used twice", item.id),
                    "give each statement (and the attention check) its own id",
                ));
            }
            if item.text.trim().is_empty() {
                out.push(Diagnostic::field(
                    format!("items[{i}].text"),
                    "the statement is empty",
                    "write the statement participants rate",
                ));
            }
            if !constructs.contains(&item.construct.as_str()) {
                out.push(Diagnostic::field(
                    format!("items[{i}].construct"),
                    format!("unknown construct `{}`", item.construct),
                    format!("constructs: {}", constructs.join(", ")),
                ));
            }
        }
        for (i, c) in self.constructs.iter().enumerate() {
            if !self.items.iter().any(|it| it.construct == c.id) {
                out.push(Diagnostic::field(
                    format!("constructs[{i}]"),
                    format!("no statement measures `{}`", c.id),
                    "add statements for it or remove it",
                ));
            }
        }
    }

    fn attention_problems(&self, out: &mut Vec<Diagnostic>) {
        let a = &self.attention_check;
        check_id(&a.id, "attention_check.id", out);
        if !(self.scale.min..=self.scale.max).contains(&a.answer) {
            out.push(Diagnostic::field(
                "attention_check.answer",
                format!("{} is not on the scale", a.answer),
                format!("choose {}..={}", self.scale.min, self.scale.max),
            ));
        }
        if a.position > self.items.len() {
            out.push(Diagnostic::field(
                "attention_check.position",
                format!("position {} is past the last statement", a.position),
                format!("choose 0..={}", self.items.len()),
            ));
        }
    }

    /// The statement ids in the order a participant sees them (the attention check included).
    pub fn shown_order(&self) -> Vec<&str> {
        let mut ids: Vec<&str> = self.items.iter().map(|i| i.id.as_str()).collect();
        let at = self.attention_check.position.min(ids.len());
        ids.insert(at, self.attention_check.id.as_str());
        ids
    }

    /// The statement `id` (not the attention check).
    pub fn item(&self, id: &str) -> Option<&SurveyItem> {
        self.items.iter().find(|i| i.id == id)
    }

    /// The construct `id`.
    pub fn construct(&self, id: &str) -> Option<&Construct> {
        self.constructs.iter().find(|c| c.id == id)
    }

    /// A response scored: reversed where the statement says so.
    pub fn scored(&self, item: &SurveyItem, response: i32) -> i32 {
        if item.reverse {
            self.scale.max + self.scale.min - response
        } else {
            response
        }
    }
}

/// Ids become CSV cells and HTML names: `[a-z0-9_]`, starting with a letter, at most 40.
fn check_id(id: &str, at: &str, out: &mut Vec<Diagnostic>) {
    let ok = !id.is_empty()
        && id.len() <= 40
        && id.starts_with(|c: char| c.is_ascii_lowercase())
        && id
            .chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_');
    if !ok {
        out.push(Diagnostic::field(
            at,
            format!("`{id}` is not a plain id"),
            "use 1–40 of a–z, 0–9 and _, starting with a letter",
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn default_text() -> String {
        std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/surveys/default.ron"
        ))
        .expect("default survey")
    }

    #[test]
    fn the_default_survey_is_valid_and_shows_the_check_among_the_statements() {
        let s = Survey::from_text(&default_text(), Path::new("default.ron")).expect("valid");
        let order = s.shown_order();
        assert_eq!(order.len(), s.items.len() + 1);
        assert_eq!(order[s.attention_check.position], s.attention_check.id);
    }

    #[test]
    fn a_statement_of_an_unknown_construct_is_named_with_its_field_path() {
        let text = default_text().replace(
            "construct: \"warmth\", reverse: true",
            "construct: \"warmt\", reverse: true",
        );
        let e = Survey::from_text(&text, Path::new("s.ron")).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("s.ron: error at `items[11].construct`"),
            "{msg}"
        );
        assert!(msg.contains("unknown construct `warmt`"), "{msg}");
    }

    #[test]
    fn a_syntax_error_names_line_and_column() {
        let text = default_text().replace("max: 7,", "max: 7,,");
        let msg = Survey::from_text(&text, Path::new("s.ron"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("s.ron:"), "{msg}");
        assert!(
            msg.lines()
                .nth(1)
                .is_some_and(|l| l.matches(':').count() >= 3),
            "{msg}"
        );
    }

    #[test]
    fn an_attention_answer_off_the_scale_is_refused() {
        let text = default_text().replace("answer: 2", "answer: 9");
        let msg = Survey::from_text(&text, Path::new("s.ron"))
            .unwrap_err()
            .to_string();
        assert!(msg.contains("attention_check.answer"), "{msg}");
    }
}
