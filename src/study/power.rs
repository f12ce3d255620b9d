//! Power analysis by simulation: for each sample size, many simulated studies are analysed
//! exactly as real responses are (`analysis::analyze`), and an effect's power is the share of
//! studies whose MANOVA test of it has p < α. Simulated participants are drawn afresh for
//! every study (seeded), and sample sizes are multiples of the Latin square's rows, so every
//! order is used equally often.

use std::collections::BTreeMap;

use rayon::prelude::*;

use super::design::StudyDesign;
use super::participants::{PerceptionModel, simulate_participants};

/// The significance level of the power analysis.
pub const ALPHA: f64 = 0.05;
/// The power a sample size must reach.
pub const TARGET_POWER: f64 = 0.8;

/// Power of each effect at one sample size.
#[derive(Clone, Debug)]
pub struct PowerRow {
    pub participants: u32,
    /// Effect name → share of studies with p < α.
    pub power: BTreeMap<String, f64>,
    /// Studies that could not be analysed (too few attentive participants): counted as not
    /// significant.
    pub failed: u32,
}

/// The power analysis.
#[derive(Clone, Debug)]
pub struct PowerAnalysis {
    pub replications: u32,
    pub rows: Vec<PowerRow>,
    /// Effect → the smallest sample size with power ≥ 0.8 (`None`: not within the sizes tried).
    pub needed: BTreeMap<String, Option<u32>>,
}

/// Sample sizes tried: multiples of `rows` from the first above `constructs + 1` (the MANOVA
/// needs n > p), up to 40 rows' worth.
pub fn sample_sizes(rows: u32, constructs: u32) -> Vec<u32> {
    let rows = rows.max(1);
    let mut sizes = Vec::new();
    let mut n = rows;
    while n <= rows * 40 {
        if n > constructs + 1 {
            sizes.push(n);
        }
        n += if n < rows * 8 { rows } else { rows * 4 };
    }
    sizes
}

/// Estimates power per effect and sample size; stops once every effect has reached the target.
pub fn power_analysis(
    design: &StudyDesign,
    model: &PerceptionModel,
    replications: u32,
    seed: u64,
    mut progress: impl FnMut(u32),
) -> PowerAnalysis {
    let sizes = sample_sizes(
        design.orders.len() as u32,
        design.survey.constructs.len() as u32,
    );
    let mut rows = Vec::new();
    let mut needed: BTreeMap<String, Option<u32>> = BTreeMap::new();
    for n in sizes {
        progress(n);
        let outcomes: Vec<Option<Vec<(String, f64)>>> = (0..replications)
            .into_par_iter()
            .map(|r| {
                let study_seed =
                    seed ^ (u64::from(n) << 32) ^ u64::from(r).wrapping_mul(0x9E37_79B9_7F4A_7C15);
                let responses = simulate_participants(design, model, 1, n, study_seed);
                crate::analysis::analyze(&responses, design)
                    .ok()
                    .map(|a| a.rq1.into_iter().map(|e| (e.effect, e.p)).collect())
            })
            .collect();
        let mut significant: BTreeMap<String, u32> = BTreeMap::new();
        let mut failed = 0;
        for outcome in &outcomes {
            match outcome {
                Some(effects) => {
                    for (effect, p) in effects {
                        *significant.entry(effect.clone()).or_default() += u32::from(*p < ALPHA);
                    }
                }
                None => failed += 1,
            }
        }
        let power: BTreeMap<String, f64> = significant
            .into_iter()
            .map(|(e, k)| (e, f64::from(k) / f64::from(replications)))
            .collect();
        for (effect, &pw) in &power {
            let entry = needed.entry(effect.clone()).or_insert(None);
            if entry.is_none() && pw >= TARGET_POWER {
                *entry = Some(n);
            }
        }
        rows.push(PowerRow {
            participants: n,
            power,
            failed,
        });
        if !needed.is_empty() && needed.values().all(Option::is_some) {
            break;
        }
    }
    PowerAnalysis {
        replications,
        rows,
        needed,
    }
}

/// `participants,effect,power,failed` per size and effect, then the needed sizes.
pub fn power_csv(analysis: &PowerAnalysis) -> String {
    let mut out = String::from("participants,effect,power,studies,unanalysable\n");
    for row in &analysis.rows {
        for (effect, p) in &row.power {
            out.push_str(&format!(
                "{},{effect},{p:.3},{},{}\n",
                row.participants, analysis.replications, row.failed
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_sizes_are_multiples_of_the_rows_above_the_construct_count() {
        let s = sample_sizes(4, 4);
        assert_eq!(&s[..4], &[8, 12, 16, 20]);
        assert!(s.iter().all(|n| n % 4 == 0));
        assert_eq!(*s.last().unwrap(), 160);
    }
}
