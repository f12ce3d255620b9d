//! Can the conditions be told apart from behaviour alone? A nearest-centroid classifier on
//! standardised episode metrics, scored by stratified k-fold cross-validation: the simulated
//! counterpart of the study's question whether participants perceive the intended values.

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

fn mean_sd(rows: &[&[f64]], dims: usize) -> (Vec<f64>, Vec<f64>) {
    let n = rows.len().max(1) as f64;
    let mean: Vec<f64> = (0..dims)
        .map(|d| rows.iter().map(|r| r[d]).sum::<f64>() / n)
        .collect();
    let sd = (0..dims)
        .map(|d| {
            let v = rows.iter().map(|r| (r[d] - mean[d]).powi(2)).sum::<f64>() / n;
            // A constant feature carries no information; scale 1 leaves it inert.
            if v > 1e-12 { v.sqrt() } else { 1.0 }
        })
        .collect();
    (mean, sd)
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
        let rows: Vec<&[f64]> = train.iter().map(|s| s.1.as_slice()).collect();
        let (mean, sd) = mean_sd(&rows, dims);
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
}
