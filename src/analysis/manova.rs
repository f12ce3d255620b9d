//! RQ1: the 2^k within-subjects MANOVA by the multivariate approach to repeated measures.
//!
//! Every effect (a non-empty set of factors: a main effect or an interaction) has one
//! contrast over the conditions, the product of ±1 (on/off) over its factors divided by
//! 2^(k−1): a main effect is the mean of the conditions with the factor on minus the mean of
//! those with it off. Each participant's contrast vector d over the p constructs is tested
//! against 0 by one-sample Hotelling's T² = n d̄ᵀ S⁻¹ d̄ (S the sample covariance of d);
//! with one hypothesis degree of freedom the four MANOVA statistics are functions of
//! λ = T²/(n − 1) and share the exact F = (n − p)/(p(n − 1))·T² on (p, n − p) df.

use std::collections::BTreeMap;

use crate::study::StudyDesign;

use super::distributions::{f_upper_tail, t_quantile};
use super::error::AnalysisError;
use super::linalg::{cholesky_solve, column_means, covariance};
use super::scores::ScoreTable;

/// Most factors a design may have (2^8 = 256 conditions).
pub const MAX_FACTORS: usize = 8;

/// The design as a factorial: each condition's factor levels as a bit mask.
#[derive(Clone, Debug, PartialEq)]
pub struct Factorial {
    pub factors: Vec<String>,
    /// Per condition (the design's order), bit f set when factor f is on.
    pub masks: Vec<u32>,
}

impl Factorial {
    /// The condition index with exactly the levels of `mask`.
    pub fn condition_of(&self, mask: u32) -> Option<usize> {
        self.masks.iter().position(|m| *m == mask)
    }
}

/// Checks that the conditions are a full 2^k factorial of the design's factors.
pub fn factorial(design: &StudyDesign) -> Result<Factorial, AnalysisError> {
    let factors = design.factors.clone();
    let fail = |problem: String| AnalysisError::NotFactorial {
        factors: if factors.is_empty() {
            "none".into()
        } else {
            factors.join(", ")
        },
        problem,
    };
    if factors.is_empty() {
        return Err(fail("the design has no factor".into()));
    }
    if factors.len() > MAX_FACTORS {
        return Err(fail(format!(
            "{} factors, more than the {MAX_FACTORS} supported",
            factors.len()
        )));
    }
    let mut masks = Vec::with_capacity(design.conditions.len());
    let mut seen: BTreeMap<u32, &str> = BTreeMap::new();
    for c in &design.conditions {
        let mut mask = 0u32;
        for (f, name) in factors.iter().enumerate() {
            match c.levels.get(name) {
                Some(true) => mask |= 1 << f,
                Some(false) => {}
                None => {
                    return Err(fail(format!(
                        "condition `{}` has no level for `{name}`",
                        c.condition
                    )));
                }
            }
        }
        if let Some(other) = seen.insert(mask, &c.condition) {
            return Err(fail(format!(
                "conditions `{other}` and `{}` have the same levels",
                c.condition
            )));
        }
        masks.push(mask);
    }
    let expected = 1usize << factors.len();
    if masks.len() != expected {
        let missing: Vec<String> = (0..expected as u32)
            .filter(|m| !seen.contains_key(m))
            .map(|m| {
                let levels: Vec<String> = factors
                    .iter()
                    .enumerate()
                    .map(|(f, name)| {
                        format!("{name} {}", if m & (1 << f) != 0 { "on" } else { "off" })
                    })
                    .collect();
                levels.join(", ")
            })
            .collect();
        return Err(fail(format!(
            "{} conditions where {expected} are needed; missing: {}",
            masks.len(),
            missing.join("; ")
        )));
    }
    Ok(Factorial { factors, masks })
}

/// One effect: a main effect (one factor) or an interaction (several).
#[derive(Clone, Debug, PartialEq)]
pub struct Effect {
    /// The factor's name, or the factors' names joined with `×` (e.g. `a×b`).
    pub name: String,
    /// The factors (bit f for factor f).
    pub mask: u32,
}

/// Every effect: main effects in the factors' order, then the two-way interactions, and so
/// on (within a size, in the factors' order).
pub fn effects(factorial: &Factorial) -> Vec<Effect> {
    let k = factorial.factors.len();
    let mut masks: Vec<u32> = (1..(1u32 << k)).collect();
    let members = |m: u32| -> Vec<usize> { (0..k).filter(|f| m & (1 << f) != 0).collect() };
    masks.sort_by_key(|&m| (m.count_ones(), members(m)));
    masks
        .into_iter()
        .map(|mask| Effect {
            name: members(mask)
                .iter()
                .map(|&f| factorial.factors[f].as_str())
                .collect::<Vec<_>>()
                .join("×"),
            mask,
        })
        .collect()
}

/// The contrast weight of a condition (levels `condition`) for `effect`: the product of
/// ±1 over the effect's factors, divided by 2^(k−1).
pub fn contrast_weight(effect: u32, condition: u32, factors: usize) -> f64 {
    let negatives = (effect & !condition).count_ones();
    let sign = if negatives.is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    sign / (1u64 << (factors - 1)) as f64
}

/// A univariate follow-up: the effect on one construct (a paired t test of the contrast,
/// reported as the repeated-measures ANOVA's F(1, n − 1) = t²).
#[derive(Clone, Debug, PartialEq)]
pub struct Univariate {
    pub construct: String,
    /// The mean contrast: for a main effect, mean score with the factor on minus off.
    pub mean_difference: f64,
    pub f: f64,
    pub df1: f64,
    pub df2: f64,
    pub p: f64,
    /// F/(F + df2).
    pub partial_eta2: f64,
}

/// The multivariate test of one effect.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectTest {
    pub effect: String,
    /// The factors of the effect (one: a main effect).
    pub factors: Vec<String>,
    /// Participants.
    pub n: usize,
    /// Hotelling's T² = n d̄ᵀ S⁻¹ d̄.
    pub t2: f64,
    /// λ/(1 + λ), λ = T²/(n − 1).
    pub pillai: f64,
    /// 1/(1 + λ).
    pub wilks: f64,
    /// λ.
    pub hotelling_lawley: f64,
    /// Roy's largest root: λ (the one non-zero eigenvalue of E⁻¹H).
    pub roy: f64,
    /// (n − p)/(p(n − 1))·T², exact for all four statistics here.
    pub f: f64,
    pub df1: f64,
    pub df2: f64,
    pub p: f64,
    /// Per construct, in the survey's order.
    pub univariate: Vec<Univariate>,
}

/// Tests every effect of the factorial on the table's constructs. Needs n > p.
pub fn test_effects(
    table: &ScoreTable,
    factorial: &Factorial,
) -> Result<Vec<EffectTest>, AnalysisError> {
    let n = table.participants.len();
    let p = table.constructs.len();
    let k = factorial.factors.len();
    let mut out = Vec::new();
    for effect in effects(factorial) {
        let weights: Vec<f64> = factorial
            .masks
            .iter()
            .map(|&m| contrast_weight(effect.mask, m, k))
            .collect();
        let d: Vec<Vec<f64>> = table
            .scores
            .iter()
            .map(|per_condition| {
                (0..p)
                    .map(|j| {
                        per_condition
                            .iter()
                            .zip(&weights)
                            .map(|(s, w)| w * s[j])
                            .sum()
                    })
                    .collect()
            })
            .collect();
        let mean = column_means(&d, p);
        let s = covariance(&d, &mean);
        let x = cholesky_solve(&s, &mean).map_err(|e| AnalysisError::Singular {
            effect: effect.name.clone(),
            construct: table.constructs[e.pivot].clone(),
        })?;
        let (nf, pf) = (n as f64, p as f64);
        let t2 = nf * mean.iter().zip(&x).map(|(a, b)| a * b).sum::<f64>();
        let lambda = t2 / (nf - 1.0);
        let f = (nf - pf) / (pf * (nf - 1.0)) * t2;
        let (df1, df2) = (pf, nf - pf);
        let univariate = (0..p)
            .map(|j| {
                let f = nf * mean[j] * mean[j] / s[j][j];
                let df2 = nf - 1.0;
                Univariate {
                    construct: table.constructs[j].clone(),
                    mean_difference: mean[j],
                    f,
                    df1: 1.0,
                    df2,
                    p: f_upper_tail(f, 1.0, df2),
                    partial_eta2: f / (f + df2),
                }
            })
            .collect();
        out.push(EffectTest {
            factors: (0..k)
                .filter(|f| effect.mask & (1 << f) != 0)
                .map(|f| factorial.factors[f].clone())
                .collect(),
            effect: effect.name,
            n,
            t2,
            pillai: lambda / (1.0 + lambda),
            wilks: 1.0 / (1.0 + lambda),
            hotelling_lawley: lambda,
            roy: lambda,
            f,
            df1,
            df2,
            p: f_upper_tail(f, df1, df2),
            univariate,
        });
    }
    Ok(out)
}

/// The mean score of one construct in one condition, with its 95% t interval.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionMean {
    pub condition: String,
    pub construct: String,
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1).
    pub sd: f64,
    /// mean ∓ t(0.975, n − 1)·sd/√n.
    pub low: f64,
    pub high: f64,
}

/// Means per condition × construct (conditions in the design's order, then constructs).
pub fn condition_means(table: &ScoreTable) -> Vec<ConditionMean> {
    let n = table.participants.len();
    let nf = n as f64;
    let t = if n >= 2 {
        t_quantile(0.975, nf - 1.0)
    } else {
        f64::NAN
    };
    let mut out = Vec::new();
    for (c, condition) in table.conditions.iter().enumerate() {
        for (j, construct) in table.constructs.iter().enumerate() {
            let xs: Vec<f64> = table.scores.iter().map(|p| p[c][j]).collect();
            let mean = xs.iter().sum::<f64>() / nf;
            let sd = (xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (nf - 1.0)).sqrt();
            let half = t * sd / nf.sqrt();
            out.push(ConditionMean {
                condition: condition.clone(),
                construct: construct.clone(),
                n,
                mean,
                sd,
                low: mean - half,
                high: mean + half,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contrasts_of_a_two_by_two() {
        // Conditions 00, 01 (a on), 10 (b on), 11; main effect a = mean(a on) − mean(a off).
        let w: Vec<f64> = [0u32, 1, 2, 3]
            .iter()
            .map(|&c| contrast_weight(0b01, c, 2))
            .collect();
        assert_eq!(w, vec![-0.5, 0.5, -0.5, 0.5]);
        let w: Vec<f64> = [0u32, 1, 2, 3]
            .iter()
            .map(|&c| contrast_weight(0b11, c, 2))
            .collect();
        assert_eq!(w, vec![0.5, -0.5, -0.5, 0.5]);
        let f = Factorial {
            factors: vec!["a".into(), "b".into(), "c".into()],
            masks: (0..8).collect(),
        };
        let names: Vec<String> = effects(&f).into_iter().map(|e| e.name).collect();
        assert_eq!(names, ["a", "b", "c", "a×b", "a×c", "b×c", "a×b×c"]);
    }
}
