//! The whole analysis of one responses file: exclusions, scores, reliability, RQ1 and RQ2.
//! Pure and quiet (no printing, no files): `virtuesim study --simulate` calls it on many
//! simulated data sets.

use crate::study::responses::ResponseRow;
use crate::study::{StudyDesign, check_responses};

use super::confusion::{Rq2, confusion, factor_constructs};
use super::error::AnalysisError;
use super::manova::{ConditionMean, EffectTest, condition_means, factorial, test_effects};
use super::scores::{Reliability, ScoreTable, attention_failures, reliability, tabulate};

/// Everything the analysis found.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// The study's factors and their order.
    pub factors: Vec<String>,
    /// Participants excluded by the attention check (ascending).
    pub excluded: Vec<u32>,
    /// Participants analysed (ascending).
    pub included: Vec<u32>,
    /// Construct scores of the included participants.
    pub scores: ScoreTable,
    /// Cronbach's α per construct (the survey's order).
    pub reliability: Vec<Reliability>,
    /// RQ1: one multivariate test per effect (main effects, then interactions).
    pub rq1: Vec<EffectTest>,
    /// Means per condition × construct with 95% intervals.
    pub means: Vec<ConditionMean>,
    /// RQ2: intended × perceived conditions and the accuracy.
    pub rq2: Rq2,
}

/// Analyses response rows against their study's design (see [`analyze_named`]).
pub fn analyze(rows: &[ResponseRow], design: &StudyDesign) -> Result<Analysis, AnalysisError> {
    analyze_named(rows, design, "responses")
}

/// Analyses response rows; `origin` (the file's name) names them in messages. The rows are
/// checked against the design first (known conditions and statements, each participant
/// complete); the design must be a full 2^k factorial with one construct per factor.
pub fn analyze_named(
    rows: &[ResponseRow],
    design: &StudyDesign,
    origin: &str,
) -> Result<Analysis, AnalysisError> {
    let factorial = factorial(design)?;
    let perceivers = factor_constructs(design)?;
    let all = check_responses(rows, design, false, origin)?;
    if all.is_empty() {
        return Err(AnalysisError::NoResponses {
            origin: origin.to_string(),
        });
    }
    let (excluded, included) = attention_failures(rows, design, &all);
    let constructs = design.survey.constructs.len();
    if included.len() <= constructs {
        return Err(AnalysisError::TooFewParticipants {
            included: included.len(),
            excluded: excluded.len(),
            constructs,
            needed: constructs + 1,
        });
    }
    let scores = tabulate(rows, design, &included);
    let rq1 = test_effects(&scores, &factorial)?;
    Ok(Analysis {
        factors: factorial.factors.clone(),
        reliability: reliability(&scores),
        means: condition_means(&scores),
        rq2: confusion(&scores, &factorial, &perceivers),
        rq1,
        excluded,
        included,
        scores,
    })
}
