//! Simulated participants (`virtuesim study --simulate N`): a perception model from the
//! episode metrics of each video to survey responses, with individual differences and noise,
//! all parameters in a file (`assets/participants/*.ron`, documented there).

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;

use super::design::StudyDesign;
use super::responses::ResponseRow;
use super::survey::ATTENTION_CONSTRUCT;
use crate::rng::SimRng;

/// One construct's perception: the latent agreement is `base + Σ effect · metric`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConstructModel {
    pub base: f64,
    #[serde(default)]
    pub effects: BTreeMap<String, f64>,
}

/// Mean and standard deviation of a duration, seconds.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Seconds {
    pub mean: f64,
    pub sd: f64,
}

/// A participants file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, rename = "Participants")]
pub struct PerceptionModel {
    pub format: u32,
    pub participant_sd: f64,
    pub sensitivity_sd: f64,
    pub response_sd: f64,
    pub inattentive: f64,
    pub survey_seconds: Seconds,
    pub constructs: BTreeMap<String, ConstructModel>,
}

/// Why a participants file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum PerceptionError {
    #[error("cannot read participants file {0}: {1}")]
    Read(std::path::PathBuf, std::io::Error),
    #[error(
        "{0}:{1}:{2}: error: {3}\n    hint: see assets/participants/default.ron for the format"
    )]
    Syntax(std::path::PathBuf, usize, usize, String),
    #[error("{0}: error at `{1}`: {2}\n    hint: {3}")]
    Invalid(std::path::PathBuf, String, String, String),
}

impl PerceptionModel {
    /// Reads a participants file and checks it against the design it will answer.
    pub fn load(path: &Path, design: &StudyDesign) -> Result<Self, PerceptionError> {
        let text = crate::input::read_text(path, crate::input::MAX_INPUT_BYTES)
            .map_err(|e| PerceptionError::Read(path.to_path_buf(), e))?;
        let model: PerceptionModel = ron::Options::default().from_str(&text).map_err(|e| {
            PerceptionError::Syntax(
                path.to_path_buf(),
                e.span.start.line,
                e.span.start.col,
                e.code.to_string(),
            )
        })?;
        model.check(design).map_err(|(at, what, hint)| {
            PerceptionError::Invalid(path.to_path_buf(), at, what, hint)
        })?;
        Ok(model)
    }

    fn check(&self, design: &StudyDesign) -> Result<(), (String, String, String)> {
        if self.format != 1 {
            return Err((
                "format".into(),
                format!("format {} is not 1", self.format),
                "set `format: 1`".into(),
            ));
        }
        let sds = [
            ("participant_sd", self.participant_sd),
            ("sensitivity_sd", self.sensitivity_sd),
            ("response_sd", self.response_sd),
        ];
        for (at, v) in sds {
            if !(v.is_finite() && (0.0..=10.0).contains(&v)) {
                return Err((
                    at.into(),
                    format!("{v} is not a standard deviation in 0..=10"),
                    "use a number ≥ 0".into(),
                ));
            }
        }
        if !(0.0..=1.0).contains(&self.inattentive) {
            return Err((
                "inattentive".into(),
                format!("{} is not a share", self.inattentive),
                "use 0..=1".into(),
            ));
        }
        let t = &self.survey_seconds;
        if !(t.sd.is_finite()
            && t.sd >= 0.0
            && t.mean.is_finite()
            && t.mean > 0.0
            && t.mean <= 3600.0)
        {
            return Err((
                "survey_seconds".into(),
                "not a duration with a standard deviation".into(),
                "seconds, e.g. `(mean: 45.0, sd: 12.0)`".into(),
            ));
        }
        let metrics: Vec<&String> = design
            .conditions
            .first()
            .map(|c| c.metrics.keys().collect())
            .unwrap_or_default();
        for c in &design.survey.constructs {
            let Some(m) = self.constructs.get(&c.id) else {
                return Err((
                    format!("constructs.{}", c.id),
                    "the survey's construct has no model".into(),
                    "give it `(base: 4.0, effects: {})`".into(),
                ));
            };
            for (metric, effect) in &m.effects {
                if !metrics.contains(&metric) {
                    let known: Vec<&str> = metrics.iter().map(|s| s.as_str()).collect();
                    return Err((
                        format!("constructs.{}.effects.{metric}", c.id),
                        "not a metric of the render".into(),
                        format!("metrics: {}", known.join(", ")),
                    ));
                }
                if !effect.is_finite() {
                    return Err((
                        format!("constructs.{}.effects.{metric}", c.id),
                        "not a number".into(),
                        "scale points per unit of the metric".into(),
                    ));
                }
            }
        }
        for name in self.constructs.keys() {
            if design.survey.construct(name).is_none() {
                return Err((
                    format!("constructs.{name}"),
                    "the survey has no such construct".into(),
                    "remove it or add it to the survey".into(),
                ));
            }
        }
        Ok(())
    }
}

/// Responses of participants `first..first + n` (in that order, each in their own order of
/// videos), drawn from `seed`: the same arguments give the same rows.
pub fn simulate_participants(
    design: &StudyDesign,
    model: &PerceptionModel,
    first: u32,
    n: u32,
    seed: u64,
) -> Vec<ResponseRow> {
    let root = SimRng::seed_from_u64(seed);
    let mut rows = Vec::new();
    for p in first..first + n {
        let mut rng = root.fork(u64::from(p));
        simulate_one(design, model, p, &mut rng, &mut rows);
    }
    rows
}

fn simulate_one(
    design: &StudyDesign,
    model: &PerceptionModel,
    p: u32,
    rng: &mut SimRng,
    rows: &mut Vec<ResponseRow>,
) {
    let survey = &design.survey;
    let (lo, hi) = (f64::from(survey.scale.min), f64::from(survey.scale.max));
    let inattentive = rng.chance(model.inattentive);
    let sensitivity = crate::math::exp(model.sensitivity_sd * rng.normal());
    let offsets: BTreeMap<&str, f64> = survey
        .constructs
        .iter()
        .map(|c| (c.id.as_str(), model.participant_sd * rng.normal()))
        .collect();
    // Each participant's session starts at their own hour on 2026-01-01 (UTC).
    let mut clock_s = f64::from(p) * 3600.0;
    for (k, name) in design.order_of(p).iter().enumerate() {
        let Some(video) = design.condition(name) else {
            continue;
        };
        let started = clock_s + 5.0;
        let ended = started + video.duration_s;
        let survey_s =
            (model.survey_seconds.mean + model.survey_seconds.sd * rng.normal()).max(5.0);
        let answered = ended + survey_s;
        clock_s = answered;
        for id in survey.shown_order() {
            let (construct, reverse, response) = match survey.item(id) {
                Some(item) => {
                    let c = &model.constructs[&item.construct];
                    let effect: f64 = c
                        .effects
                        .iter()
                        .map(|(m, e)| e * video.metrics.get(m).copied().flatten().unwrap_or(0.0))
                        .sum();
                    let latent = c.base + offsets[item.construct.as_str()] + sensitivity * effect;
                    let agreement = (latent + model.response_sd * rng.normal())
                        .round()
                        .clamp(lo, hi);
                    let given = if item.reverse {
                        lo + hi - agreement
                    } else {
                        agreement
                    };
                    (item.construct.clone(), item.reverse, given as i32)
                }
                None => (
                    ATTENTION_CONSTRUCT.to_string(),
                    false,
                    survey.attention_check.answer,
                ),
            };
            let response = if inattentive {
                survey.scale.min + rng.below((hi - lo) as usize + 1) as i32
            } else {
                response
            };
            rows.push(ResponseRow {
                participant: p,
                position: k as u32 + 1,
                condition: name.clone(),
                item: id.to_string(),
                construct,
                reverse,
                response,
                video_started_at: iso_time(started),
                video_ended_at: iso_time(ended),
                answered_at: iso_time(answered),
                watch_s: (video.duration_s * 1000.0).round() / 1000.0,
                survey_s: (survey_s * 1000.0).round() / 1000.0,
            });
        }
    }
}

/// `2026-01-01T00:00:00.000Z` plus `s` seconds (under 28 days).
fn iso_time(s: f64) -> String {
    let ms = (s * 1000.0).round() as u64;
    let day = ms / 86_400_000;
    format!(
        "2026-01-{:02}T{:02}:{:02}:{:02}.{:03}Z",
        1 + day % 28,
        ms / 3_600_000 % 24,
        ms / 60_000 % 60,
        ms / 1000 % 60,
        ms % 1000
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_times_count_from_new_year() {
        assert_eq!(iso_time(0.0), "2026-01-01T00:00:00.000Z");
        assert_eq!(iso_time(90_061.5), "2026-01-02T01:01:01.500Z");
    }
}
