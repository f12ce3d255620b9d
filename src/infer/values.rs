//! What the inference needs of one decision: for every action that could have been taken,
//! the value the planner finds for it, split into a fixed part and one part per weighed
//! term, under each of several reference weightings.
//!
//! Knows nothing of the task or its virtues: a term is an index.

use serde::{Deserialize, Serialize};

/// One reference plan's value of one action: `base` (the unweighted term, e.g. the task
/// reward) and `features[i]`, the discounted sum of term `i`'s *unweighted* reward along the
/// policy that plan found. Under weights `w` that policy is worth `base + Σ_i w_i·features[i]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolicyValue {
    pub base: f64,
    pub features: Vec<f64>,
    /// The search's standard error of the value (from its independent trees; 0 if unknown).
    #[serde(default)]
    pub std_error: f64,
}

impl PolicyValue {
    /// The policy's value under weights `w` (one per feature).
    #[inline]
    pub fn under(&self, w: &[f64]) -> f64 {
        self.base + self.features.iter().zip(w).map(|(f, w)| f * w).sum::<f64>()
    }
}

/// The reference weightings: per term its levels (increasing, at least two); the
/// weightings are every combination, the first term's level varying slowest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceGrid {
    pub levels: Vec<Vec<f64>>,
}

impl ReferenceGrid {
    /// Number of reference weightings.
    pub fn len(&self) -> usize {
        self.levels.iter().map(Vec::len).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The weighting with flat index `r`.
    pub fn weighting(&self, mut r: usize) -> Vec<f64> {
        let mut w = vec![0.0; self.levels.len()];
        for (i, l) in self.levels.iter().enumerate().rev() {
            w[i] = l[r % l.len()];
            r /= l.len();
        }
        w
    }

    /// The corners of the grid cell holding `w` (clamped to the grid) with their multilinear
    /// weights, which sum to 1 and are 1 at a reference itself. `out`: (flat index, weight).
    pub fn corners(&self, w: &[f64], out: &mut Vec<(usize, f64)>) {
        out.clear();
        out.push((0, 1.0));
        for (i, l) in self.levels.iter().enumerate() {
            let x = w.get(i).copied().unwrap_or(0.0);
            let j = (0..l.len() - 1)
                .find(|&j| x <= l[j + 1])
                .unwrap_or(l.len() - 2);
            let t = ((x - l[j]) / (l[j + 1] - l[j])).clamp(0.0, 1.0);
            let n = out.len();
            for c in 0..n {
                let (r, lambda) = out[c];
                out[c] = (r * l.len() + j, lambda * (1.0 - t));
                out.push((r * l.len() + j + 1, lambda * t));
            }
        }
        out.retain(|(_, lambda)| *lambda > 0.0);
    }
}

/// One decision: the actions weighed, which one was taken, and each action's value under
/// every reference plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DecisionValues {
    /// Where the decision comes from (log and index), for reports.
    pub origin: String,
    pub actions: Vec<String>,
    /// Index into `actions` of the action taken.
    pub chosen: usize,
    /// `values[a][r]`: action `a`'s value under reference plan `r` (in the grid's order);
    /// `None` where that plan did not try it. Every action has at least one.
    pub values: Vec<Vec<Option<PolicyValue>>>,
}

impl DecisionValues {
    /// Each action's value under weights `w`, into `out`: the reference plans of the grid
    /// cell holding `w`, each re-weighted to `w` (the value of the policy that plan found,
    /// exact for that policy), blended with multilinear weights. At a reference weighting it
    /// is that plan's own value; between references each corner's term is the first-order
    /// expansion of the optimal value around its reference (envelope theorem), so the error
    /// is second order in the distance to the references. A corner that did not try an
    /// action is left out of its blend; with none left, the nearest plan that tried it is
    /// used.
    ///
    /// `out` gets `(value, standard error)` per action, the error blended the same way.
    pub fn values_under(
        &self,
        grid: &ReferenceGrid,
        w: &[f64],
        corners: &mut Vec<(usize, f64)>,
        out: &mut Vec<(f64, f64)>,
    ) {
        grid.corners(w, corners);
        out.clear();
        out.extend(self.values.iter().map(|refs| {
            let (mut sum, mut se, mut mass) = (0.0, 0.0, 0.0);
            for &(r, lambda) in corners.iter() {
                if let Some(Some(v)) = refs.get(r) {
                    sum += lambda * v.under(w);
                    se += lambda * v.std_error;
                    mass += lambda;
                }
            }
            if mass > 0.0 {
                (sum / mass, se / mass)
            } else {
                nearest(grid, refs, w)
                    .map_or((f64::NEG_INFINITY, 0.0), |v| (v.under(w), v.std_error))
            }
        }));
    }

    /// Number of weighed terms (features per value).
    pub fn terms(&self) -> usize {
        self.values
            .iter()
            .flatten()
            .flatten()
            .next()
            .map_or(0, |v| v.features.len())
    }

    /// True when the decision can tell weightings apart at all: at least two actions.
    pub fn is_a_choice(&self) -> bool {
        self.actions.len() >= 2
    }
}

/// The plan nearest to `w` (in units of each term's grid span) that tried the action.
fn nearest<'a>(
    grid: &ReferenceGrid,
    refs: &'a [Option<PolicyValue>],
    w: &[f64],
) -> Option<&'a PolicyValue> {
    let distance = |r: usize| -> f64 {
        grid.weighting(r)
            .iter()
            .zip(w)
            .zip(&grid.levels)
            .map(|((a, b), l)| {
                let span = (l[l.len() - 1] - l[0]).max(f64::MIN_POSITIVE);
                let x = (a - b) / span;
                x * x
            })
            .sum()
    };
    refs.iter()
        .enumerate()
        .filter_map(|(r, v)| v.as_ref().map(|v| (r, v)))
        .fold(None, |best: Option<(f64, &PolicyValue)>, (r, v)| {
            let d = distance(r);
            match best {
                Some((bd, _)) if bd <= d => best,
                _ => Some((d, v)),
            }
        })
        .map(|(_, v)| v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn value(base: f64, features: &[f64]) -> PolicyValue {
        PolicyValue {
            base,
            features: features.to_vec(),
            std_error: 0.5,
        }
    }

    fn values(out: &[(f64, f64)]) -> Vec<f64> {
        out.iter().map(|v| v.0).collect()
    }

    #[test]
    fn at_a_reference_its_own_plan_counts_and_between_the_corners_blend() {
        let grid = ReferenceGrid {
            levels: vec![vec![0.0, 1.0, 2.0]],
        };
        // Action `a` under the three reference plans: the plan at 0 found a policy worth 5
        // that earns nothing of the term, those at 1 and 2 one worth 1 + 2w.
        let d = DecisionValues {
            origin: "t".into(),
            actions: vec!["a".into(), "b".into()],
            chosen: 0,
            values: vec![
                vec![
                    Some(value(5.0, &[0.0])),
                    Some(value(1.0, &[2.0])),
                    Some(value(1.0, &[2.0])),
                ],
                vec![None, Some(value(3.0, &[-1.0])), None],
            ],
        };
        let (mut corners, mut out) = (Vec::new(), Vec::new());
        d.values_under(&grid, &[0.0], &mut corners, &mut out);
        // `b` was tried only by the plan at 1: the nearest that tried it.
        assert_eq!(values(&out), vec![5.0, 3.0]);
        d.values_under(&grid, &[1.0], &mut corners, &mut out);
        assert_eq!(values(&out), vec![3.0, 2.0]);
        // Halfway between 0 and 1: the plan at 0 re-weighted (5) and the plan at 1 (2).
        d.values_under(&grid, &[0.5], &mut corners, &mut out);
        assert_eq!(values(&out), vec![3.5, 2.5]);
        assert_eq!(out[0].1, 0.5);
        assert_eq!(d.terms(), 1);
    }

    #[test]
    fn corners_of_a_two_term_grid_have_multilinear_weights() {
        let grid = ReferenceGrid {
            levels: vec![vec![0.0, 1.0], vec![0.0, 10.0, 20.0]],
        };
        assert_eq!(grid.len(), 6);
        assert_eq!(grid.weighting(4), vec![1.0, 10.0]);
        let mut c = Vec::new();
        grid.corners(&[0.25, 15.0], &mut c);
        c.sort_by_key(|x| x.0);
        assert_eq!(c, vec![(1, 0.375), (2, 0.375), (4, 0.125), (5, 0.125)]);
        grid.corners(&[1.0, 10.0], &mut c);
        assert_eq!(c, vec![(4, 1.0)]);
    }
}
