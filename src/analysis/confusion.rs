//! RQ2: do the perceived values match the intended ones? For each included participant ×
//! video, a factor is perceived as on (high) when its construct's score for that video is
//! above the participant's own mean of that construct over the videos, else off (low; a score
//! equal to the mean is a tie, counted low and reported). The perceived condition is the one
//! with those levels; the confusion matrix counts intended × perceived conditions.

use crate::study::StudyDesign;

use super::distributions::clopper_pearson;
use super::error::AnalysisError;
use super::manova::Factorial;
use super::scores::ScoreTable;

/// What one participant perceived in one video.
#[derive(Clone, Debug, PartialEq)]
pub struct Perception {
    pub participant: u32,
    /// The video's condition.
    pub intended: String,
    pub perceived: String,
    /// The factors whose score equalled the participant's mean (counted low).
    pub ties: Vec<String>,
}

/// The confusion matrix and the accuracy.
#[derive(Clone, Debug, PartialEq)]
pub struct Rq2 {
    /// Conditions in the design's order: the rows (intended) and the columns (perceived).
    pub labels: Vec<String>,
    /// For each factor (the design's order), the construct its level is read from.
    pub constructs: Vec<(String, String)>,
    /// `[intended][perceived]`.
    pub counts: Vec<Vec<u64>>,
    pub correct: u64,
    pub total: u64,
    /// correct / total.
    pub accuracy: f64,
    /// 95% Clopper–Pearson (exact) interval of the accuracy.
    pub low: f64,
    pub high: f64,
    /// 1 / number of conditions.
    pub chance: f64,
    /// Participant × video × factor cases where the score equalled the participant's mean.
    pub ties: u64,
    /// Participants ascending, then the design's conditions.
    pub perceptions: Vec<Perception>,
}

/// For each factor, the index of the one construct that perceives it.
pub fn factor_constructs(design: &StudyDesign) -> Result<Vec<usize>, AnalysisError> {
    design
        .factors
        .iter()
        .map(|f| {
            let found: Vec<usize> = design
                .survey
                .constructs
                .iter()
                .enumerate()
                .filter(|(_, c)| c.factor.as_deref() == Some(f.as_str()))
                .map(|(i, _)| i)
                .collect();
            match found.as_slice() {
                [one] => Ok(*one),
                [] => Err(AnalysisError::FactorWithoutConstruct { factor: f.clone() }),
                _ => Err(AnalysisError::FactorWithSeveralConstructs {
                    factor: f.clone(),
                    constructs: found
                        .iter()
                        .map(|&i| design.survey.constructs[i].id.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                }),
            }
        })
        .collect()
}

/// The confusion matrix of intended × perceived conditions.
pub fn confusion(table: &ScoreTable, factorial: &Factorial, perceivers: &[usize]) -> Rq2 {
    let v = table.conditions.len();
    let mut counts = vec![vec![0u64; v]; v];
    let mut perceptions = Vec::new();
    let mut ties = 0u64;
    for (p, participant) in table.participants.iter().enumerate() {
        let sums = &table.sums[p];
        for (c, condition) in table.conditions.iter().enumerate() {
            let mut mask = 0u32;
            let mut tied = Vec::new();
            for (f, &kc) in perceivers.iter().enumerate() {
                // score > mean ⇔ V·sum_c > Σ sums (integers: exact).
                let total: i64 = sums.iter().map(|s| s[kc]).sum();
                let scaled = v as i64 * sums[c][kc];
                if scaled > total {
                    mask |= 1 << f;
                } else if scaled == total {
                    tied.push(factorial.factors[f].clone());
                }
            }
            ties += tied.len() as u64;
            let perceived = factorial.condition_of(mask).unwrap_or(c);
            counts[c][perceived] += 1;
            perceptions.push(Perception {
                participant: *participant,
                intended: condition.clone(),
                perceived: table.conditions[perceived].clone(),
                ties: tied,
            });
        }
    }
    let correct: u64 = (0..v).map(|i| counts[i][i]).sum();
    let total: u64 = counts.iter().flatten().sum();
    let (low, high) = clopper_pearson(correct, total, 0.05);
    Rq2 {
        labels: table.conditions.clone(),
        constructs: factorial
            .factors
            .iter()
            .zip(perceivers)
            .map(|(f, &kc)| (f.clone(), table.constructs[kc].clone()))
            .collect(),
        counts,
        correct,
        total,
        accuracy: if total > 0 {
            correct as f64 / total as f64
        } else {
            f64::NAN
        },
        low,
        high,
        chance: 1.0 / v as f64,
        ties,
        perceptions,
    }
}
