//! Can the conditions be told apart from behaviour alone? A nearest-centroid classifier on
//! episode metrics scaled by their spread within conditions, scored by stratified k-fold
//! cross-validation: the simulated counterpart of the study's question whether
//! participants perceive the intended values.

/// A confusion matrix from cross-validation: `counts[true][predicted]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Confusion {
    pub labels: Vec<String>,
    pub counts: Vec<Vec<usize>>,
    pub folds: usize,
    pub accuracy: f64,
}

impl Confusion {
    /// Accuracy a classifier guessing the most frequent class would reach.
    pub fn chance(&self) -> f64 {
        let total: usize = self.counts.iter().flatten().sum();
        let largest = self
            .counts
            .iter()
            .map(|r| r.iter().sum::<usize>())
            .max()
            .unwrap_or(0);
        if total == 0 {
            0.0
        } else {
            largest as f64 / total as f64
        }
    }
}

/// Per feature: the training mean and the scale the distances use, the pooled
/// within-condition standard deviation (floored at 1% of the overall one, so that a feature
/// constant within every condition counts strongly but finitely; a feature constant overall
/// gets scale 1 and is inert).
///
/// Regression: scaled by the overall spread instead, a feature that separates conditions
/// well counts the less the better it separates them (its overall spread is mostly the
/// distance between the conditions), and a feature that is nearly constant within most
/// conditions but coded with a far-off value (a kit never completed counts as 90 s) weighed
/// as much as one that tells the conditions apart: episodes of a giving condition that gave
/// one item instead of two were taken for a condition that gives none (8 of 100).
fn mean_scale(rows: &[(usize, &[f64])], classes: usize, dims: usize) -> (Vec<f64>, Vec<f64>) {
    let n = rows.len().max(1) as f64;
    let mean: Vec<f64> = (0..dims)
        .map(|d| rows.iter().map(|r| r.1[d]).sum::<f64>() / n)
        .collect();
    let class_mean = |l: usize, d: usize| {
        let members: Vec<f64> = rows.iter().filter(|r| r.0 == l).map(|r| r.1[d]).collect();
        members.iter().sum::<f64>() / members.len().max(1) as f64
    };
    let scale = (0..dims)
        .map(|d| {
            let means: Vec<f64> = (0..classes).map(|l| class_mean(l, d)).collect();
            let within_ss: f64 = rows
                .iter()
                .map(|r| (r.1[d] - means.get(r.0).copied().unwrap_or(0.0)).powi(2))
                .sum();
            let within = (within_ss / (n - classes as f64).max(1.0)).sqrt();
            let overall = (rows.iter().map(|r| (r.1[d] - mean[d]).powi(2)).sum::<f64>() / n).sqrt();
            if overall > 1e-12 {
                within.max(0.01 * overall)
            } else {
                1.0
            }
        })
        .collect();
    (mean, scale)
}

/// Cross-validated nearest-centroid classification of `samples` (label index, features).
/// Folds are stratified and fixed: the i-th sample of each label goes to fold i mod `folds`.
/// Ties between centroids go to the lower label index.
pub fn nearest_centroid_cv(
    labels: &[String],
    samples: &[(usize, Vec<f64>)],
    folds: usize,
) -> Confusion {
    let k = labels.len();
    let folds = folds.max(2);
    let dims = samples.first().map(|s| s.1.len()).unwrap_or(0);
    let mut seen = vec![0usize; k];
    let fold_of: Vec<usize> = samples
        .iter()
        .map(|(l, _)| {
            let f = seen.get(*l).copied().unwrap_or(0) % folds;
            if let Some(c) = seen.get_mut(*l) {
                *c += 1;
            }
            f
        })
        .collect();
    let mut counts = vec![vec![0usize; k]; k];
    for fold in 0..folds {
        let train: Vec<&(usize, Vec<f64>)> = samples
            .iter()
            .zip(&fold_of)
            .filter(|(_, f)| **f != fold)
            .map(|(s, _)| s)
            .collect();
        if train.is_empty() {
            continue;
        }
        let rows: Vec<(usize, &[f64])> = train.iter().map(|s| (s.0, s.1.as_slice())).collect();
        let (mean, sd) = mean_scale(&rows, k, dims);
        let z = |x: &[f64]| -> Vec<f64> { (0..dims).map(|d| (x[d] - mean[d]) / sd[d]).collect() };
        let centroids: Vec<Option<Vec<f64>>> = (0..k)
            .map(|l| {
                let members: Vec<Vec<f64>> =
                    train.iter().filter(|s| s.0 == l).map(|s| z(&s.1)).collect();
                (!members.is_empty()).then(|| {
                    (0..dims)
                        .map(|d| members.iter().map(|m| m[d]).sum::<f64>() / members.len() as f64)
                        .collect()
                })
            })
            .collect();
        for (s, _) in samples.iter().zip(&fold_of).filter(|(_, f)| **f == fold) {
            let x = z(&s.1);
            let predicted = centroids
                .iter()
                .enumerate()
                .filter_map(|(l, c)| {
                    c.as_ref().map(|c| {
                        (
                            l,
                            c.iter().zip(&x).map(|(a, b)| (a - b).powi(2)).sum::<f64>(),
                        )
                    })
                })
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))
                .map(|(l, _)| l);
            if let (Some(p), Some(row)) = (predicted, counts.get_mut(s.0)) {
                row[p] += 1;
            }
        }
    }
    let total: usize = counts.iter().flatten().sum();
    let right: usize = (0..k).map(|i| counts[i][i]).sum();
    Confusion {
        labels: labels.to_vec(),
        counts,
        folds,
        accuracy: if total == 0 {
            0.0
        } else {
            right as f64 / total as f64
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separable_classes_are_recovered_and_identical_ones_are_not() {
        let labels = vec!["a".to_string(), "b".to_string()];
        let mut samples = Vec::new();
        for i in 0..20 {
            samples.push((0, vec![i as f64 * 0.01, 0.0]));
            samples.push((1, vec![5.0 + i as f64 * 0.01, 1.0]));
        }
        let c = nearest_centroid_cv(&labels, &samples, 5);
        assert_eq!(c.accuracy, 1.0);
        assert_eq!(c.counts, vec![vec![20, 0], vec![0, 20]]);

        let same: Vec<(usize, Vec<f64>)> = (0..40).map(|i| (i % 2, vec![1.0, 2.0])).collect();
        let c = nearest_centroid_cv(&labels, &same, 5);
        assert_eq!(
            c.accuracy, 0.5,
            "indistinguishable: every sample goes to the first label"
        );
        assert_eq!(c.chance(), 0.5);
    }

    /// A feature that separates the classes (`given`: 0 vs 1–2) must outweigh one that is
    /// constant within one class and far off in the other (`done_s`: 90 "never", else
    /// ~72); scaled by the overall spread, the class-b samples that gave one item went to a.
    #[test]
    fn a_feature_that_separates_outweighs_one_coded_far_off() {
        let labels = vec!["a".to_string(), "b".to_string()];
        let mut samples = Vec::new();
        for i in 0..40 {
            // a: gives nothing, never done (90).
            samples.push((0, vec![0.0, 90.0]));
            // b: gives 2 and is done at ~70 s, or gives 1 and is never done.
            let (given, done) = if i % 3 == 0 {
                (1.0, 90.0)
            } else {
                (2.0, 70.0 + (i % 5) as f64)
            };
            samples.push((1, vec![given, done]));
        }
        let c = nearest_centroid_cv(&labels, &samples, 5);
        assert_eq!(c.counts[1][0], 0, "{:?}", c.counts);
        assert_eq!(c.accuracy, 1.0);
    }
}
