//! From response rows to numbers: who the attention check excludes, each statement's scored
//! response (reverse coding applied) and each construct's score per participant × video,
//! and Cronbach's α per construct.

use std::collections::{BTreeMap, BTreeSet};

use crate::study::StudyDesign;
use crate::study::responses::ResponseRow;

/// The scored responses of the included participants, dense and in fixed orders:
/// participants ascending, conditions and constructs and statements in the design's order.
#[derive(Clone, Debug, PartialEq)]
pub struct ScoreTable {
    /// The included participants.
    pub participants: Vec<u32>,
    /// The design's conditions, in its order.
    pub conditions: Vec<String>,
    /// The survey's constructs, in its order.
    pub constructs: Vec<String>,
    /// The survey's statements (not the attention check), in its order.
    pub items: Vec<String>,
    /// Per statement, the index of its construct in `constructs`.
    pub item_construct: Vec<usize>,
    /// `[participant][condition][item]`: the scored response (reverse-coded statements as
    /// `max + min − response`).
    pub item_scores: Vec<Vec<Vec<i32>>>,
    /// `[participant][condition][construct]`: the sum of the construct's scored responses
    /// (integers, so that RQ2's comparisons with a participant's mean are exact).
    pub sums: Vec<Vec<Vec<i64>>>,
    /// `[participant][condition][construct]`: the construct's score, the mean of its
    /// statements' scored responses.
    pub scores: Vec<Vec<Vec<f64>>>,
}

/// Who the attention check excludes: a participant whose response to it differs from its
/// answer in any video. `all` is every participant of the file (checked complete).
pub fn attention_failures(
    rows: &[ResponseRow],
    design: &StudyDesign,
    all: &BTreeSet<u32>,
) -> (Vec<u32>, Vec<u32>) {
    let check = &design.survey.attention_check;
    let failed: BTreeSet<u32> = rows
        .iter()
        .filter(|r| r.item == check.id && r.response != check.answer)
        .map(|r| r.participant)
        .collect();
    let excluded = failed.iter().copied().collect();
    let included = all.difference(&failed).copied().collect();
    (excluded, included)
}

/// Tabulates the included participants' responses. The rows must have passed
/// [`crate::study::check_responses`] (every participant complete, every statement known).
pub fn tabulate(rows: &[ResponseRow], design: &StudyDesign, included: &[u32]) -> ScoreTable {
    let survey = &design.survey;
    let conditions: Vec<String> = design
        .conditions
        .iter()
        .map(|c| c.condition.clone())
        .collect();
    let constructs: Vec<String> = survey.constructs.iter().map(|c| c.id.clone()).collect();
    let items: Vec<String> = survey.items.iter().map(|i| i.id.clone()).collect();
    let item_construct: Vec<usize> = survey
        .items
        .iter()
        .map(|i| {
            constructs
                .iter()
                .position(|c| *c == i.construct)
                .unwrap_or(0)
        })
        .collect();
    let participant_at: BTreeMap<u32, usize> =
        included.iter().enumerate().map(|(i, p)| (*p, i)).collect();
    let condition_at: BTreeMap<&str, usize> = conditions
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let item_at: BTreeMap<&str, usize> = items
        .iter()
        .enumerate()
        .map(|(i, c)| (c.as_str(), i))
        .collect();
    let (n, v, k, q) = (
        included.len(),
        conditions.len(),
        constructs.len(),
        items.len(),
    );
    let mut item_scores = vec![vec![vec![0i32; q]; v]; n];
    for r in rows {
        let (Some(&p), Some(&c), Some(&i)) = (
            participant_at.get(&r.participant),
            condition_at.get(r.condition.as_str()),
            item_at.get(r.item.as_str()),
        ) else {
            continue;
        };
        item_scores[p][c][i] = survey.scored(&survey.items[i], r.response);
    }
    let mut per_construct = vec![0usize; k];
    for &c in &item_construct {
        per_construct[c] += 1;
    }
    let mut sums = vec![vec![vec![0i64; k]; v]; n];
    let mut scores = vec![vec![vec![0.0; k]; v]; n];
    for p in 0..n {
        for c in 0..v {
            for (i, &kc) in item_construct.iter().enumerate() {
                sums[p][c][kc] += i64::from(item_scores[p][c][i]);
            }
            for kc in 0..k {
                scores[p][c][kc] = sums[p][c][kc] as f64 / per_construct[kc].max(1) as f64;
            }
        }
    }
    ScoreTable {
        participants: included.to_vec(),
        conditions,
        constructs,
        items,
        item_construct,
        item_scores,
        sums,
        scores,
    }
}

/// Cronbach's α of one construct.
#[derive(Clone, Debug, PartialEq)]
pub struct Reliability {
    pub construct: String,
    /// Its statements.
    pub statements: usize,
    /// Observations: included participants × videos (each video's ratings one observation).
    pub observations: usize,
    /// k/(k−1)·(1 − Σ var(item)/var(sum)), sample variances (divisor n − 1); `None` for a
    /// construct of one statement, or when the sums do not vary.
    pub alpha: Option<f64>,
}

fn sample_variance(xs: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)
}

/// Cronbach's α per construct, in the survey's order.
pub fn reliability(table: &ScoreTable) -> Vec<Reliability> {
    table
        .constructs
        .iter()
        .enumerate()
        .map(|(kc, construct)| {
            let members: Vec<usize> = (0..table.items.len())
                .filter(|&i| table.item_construct[i] == kc)
                .collect();
            let observations: Vec<&Vec<i32>> = table.item_scores.iter().flatten().collect();
            let k = members.len();
            let alpha = (k >= 2 && observations.len() >= 2)
                .then(|| {
                    let item_var: f64 = members
                        .iter()
                        .map(|&i| {
                            let xs: Vec<f64> =
                                observations.iter().map(|o| f64::from(o[i])).collect();
                            sample_variance(&xs)
                        })
                        .sum();
                    let totals: Vec<f64> = observations
                        .iter()
                        .map(|o| members.iter().map(|&i| f64::from(o[i])).sum())
                        .collect();
                    let total_var = sample_variance(&totals);
                    (total_var > 0.0)
                        .then(|| k as f64 / (k - 1) as f64 * (1.0 - item_var / total_var))
                })
                .flatten();
            Reliability {
                construct: construct.clone(),
                statements: k,
                observations: observations.len(),
                alpha,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alpha_matches_a_hand_computation() {
        // Two statements over four observations: (1,2), (2,2), (3,4), (4,4).
        // var = 5/3 and 4/3, sums 3,4,7,8: var 17/3 → α = 2·(1 − 9/17) = 16/17.
        let table = ScoreTable {
            participants: vec![1, 2],
            conditions: vec!["a".into(), "b".into()],
            constructs: vec!["x".into()],
            items: vec!["i1".into(), "i2".into()],
            item_construct: vec![0, 0],
            item_scores: vec![vec![vec![1, 2], vec![2, 2]], vec![vec![3, 4], vec![4, 4]]],
            sums: vec![],
            scores: vec![],
        };
        let r = &reliability(&table)[0];
        assert_eq!((r.statements, r.observations), (2, 4));
        let alpha = r.alpha.expect("alpha");
        assert!((alpha - 16.0 / 17.0).abs() < 1e-12, "{alpha}");
    }
}
