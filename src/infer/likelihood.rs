//! Maximum likelihood of weights and rationality from decisions, with profile-likelihood
//! intervals.
//!
//! The model (Boltzmann rationality): at each decision the agent takes action `a` with
//! probability `exp(β·Q_w(a)) / Σ_a' exp(β·Q_w(a'))`, where `Q_w` is the value under weights
//! `w` ([`DecisionValues::values_under`]) and `β ≥ 0` says how reliably it takes the best
//! action (0: at random). The log-likelihood is concave in β for fixed `w`, so β is found
//! by golden-section search for every `w` of a grid; the grid's best point is the estimate.
//! The values are themselves search estimates with a standard error: a decision whose values
//! are uncertain counts as a less confident choice ([`effective_beta`]), so that a choice
//! the re-plan ranks second by less than its noise is not taken as strong evidence.
//!
//! Intervals: the profile likelihood of each weight (the best log-likelihood with that
//! weight fixed, over the other weights and β) against its maximum, kept where
//! `2·(ℓ̂ − ℓ_profile) ≤ χ²₁(0.95) = 3.841` (Wilks). A weight is called *on* when its
//! interval excludes 0, i.e. the likelihood-ratio test rejects `w_i = 0` at 5%.
//!
//! Hazard: the intervals are only as fine as the grid, and they end at the grid's ends: a
//! weight whose interval reaches the top of its range is "at least" its lower end (more of
//! it would change no decision seen).

use rayon::prelude::*;
use serde::Serialize;

use super::values::{DecisionValues, ReferenceGrid};

/// χ²₁'s 95% quantile: the profile-likelihood drop that bounds a 95% interval.
pub const CHI2_1_95: f64 = 3.841_458_820_694_124;

/// Golden-section iterations for β (the bracket shrinks by 0.618 each: 10⁻¹³ of it after 60).
const BETA_ITERATIONS: usize = 60;

/// One weighed term's search range.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SearchAxis {
    pub name: String,
    /// Grid values, increasing.
    pub values: Vec<f64>,
}

/// Settings of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    pub axes: Vec<SearchAxis>,
    /// The reference weightings the decisions' values were planned at.
    pub references: ReferenceGrid,
    /// Largest β tried (per unit of value).
    pub beta_max: f64,
}

/// One weight's estimate and profile.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WeightEstimate {
    pub name: String,
    pub estimate: f64,
    /// 95% profile-likelihood interval, on the grid.
    pub low: f64,
    pub high: f64,
    /// The interval reaches the range's top: the data only say "at least `low`".
    pub open_above: bool,
    /// `2·(ℓ̂ − ℓ_profile(0))`, when 0 is in the range: the likelihood-ratio statistic of
    /// "this weight is 0".
    pub statistic_at_zero: Option<f64>,
    /// The interval excludes 0.
    pub on: bool,
    /// Grid values and the profile log-likelihood at each (for plots and CSV).
    pub profile: Vec<(f64, f64)>,
}

/// The fit.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Fit {
    pub weights: Vec<WeightEstimate>,
    pub beta: f64,
    /// β reached `beta_max`: the decisions are all explained exactly by some weights.
    pub beta_at_bound: bool,
    pub log_likelihood: f64,
    /// The log-likelihood of choosing at random (β = 0), for comparison.
    pub log_likelihood_random: f64,
    /// Decisions with a choice (at least two actions).
    pub decisions: usize,
}

/// How much search noise widens a choice: the planner chose by its own estimates, and the
/// values here are another search's, each with standard error `s` per action; the value
/// difference between two actions is then off by noise of variance about `4·s²` (two
/// actions, two searches), and the logistic-normal approximation
/// `E[σ(β·(x + e))] ≈ σ(β·x / √(1 + π·β²·Var(e)/8))` gives this factor (π/2) on `β²·s²`.
const NOISE_WIDENING: f64 = std::f64::consts::FRAC_PI_2;

/// The rationality that applies at a decision whose values carry search noise `s`: β
/// shrunk by the noise, never more confident than the search can be (≤ 1/(s·√(π/2))).
#[inline]
fn effective_beta(beta: f64, s: f64) -> f64 {
    beta / (1.0 + NOISE_WIDENING * beta * beta * s * s).sqrt()
}

/// Log-likelihood of the decisions' choices at rationality `beta`, given each decision's
/// action values in `q` (flattened; `spans[t]` is decision t's range in it and the action
/// taken) and its search noise `noise[t]`.
fn log_likelihood(q: &[f64], noise: &[f64], spans: &[(usize, usize, usize)], beta: f64) -> f64 {
    let mut total = 0.0;
    for (&(start, end, chosen), &s) in spans.iter().zip(noise) {
        let b = effective_beta(beta, s);
        let values = &q[start..end];
        let best = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = values
            .iter()
            .map(|v| crate::math::exp(b * (v - best)))
            .sum();
        total += b * (values[chosen] - best) - crate::math::ln(sum);
    }
    total
}

/// A decision's search noise: the root mean square of its actions' standard errors.
fn decision_noise(values: &[(f64, f64)]) -> f64 {
    let n = values.len().max(1) as f64;
    (values.iter().map(|v| v.1 * v.1).sum::<f64>() / n).sqrt()
}

/// The β in `[0, beta_max]` that maximises the (concave) log-likelihood, and that maximum.
fn best_beta(
    q: &[f64],
    noise: &[f64],
    spans: &[(usize, usize, usize)],
    beta_max: f64,
) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let f = |b: f64| log_likelihood(q, noise, spans, b);
    let (mut lo, mut hi) = (0.0, beta_max);
    let mut x1 = hi - INV_PHI * (hi - lo);
    let mut x2 = lo + INV_PHI * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..BETA_ITERATIONS {
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + INV_PHI * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - INV_PHI * (hi - lo);
            f1 = f(x1);
        }
    }
    // The ends themselves: the maximum may sit on the bracket's boundary.
    [(0.0, f(0.0)), (x1, f1), (x2, f2), (beta_max, f(beta_max))]
        .into_iter()
        .fold((0.0, f64::NEG_INFINITY), |best, c| {
            if c.1 > best.1 { c } else { best }
        })
}

/// The probability the model gives the action taken at decision `d` under weights `w` and
/// rationality `beta`, and the action it ranks best (for reports of which decisions drive a
/// fit).
pub fn choice_probability(
    d: &DecisionValues,
    grid: &ReferenceGrid,
    w: &[f64],
    beta: f64,
) -> (f64, usize) {
    let (mut corners, mut out) = (Vec::new(), Vec::new());
    d.values_under(grid, w, &mut corners, &mut out);
    let q: Vec<f64> = out.iter().map(|v| v.0).collect();
    let spans = [(0, q.len(), d.chosen)];
    let best = (0..q.len()).fold(0, |b, i| if q[i] > q[b] { i } else { b });
    let noise = [decision_noise(&out)];
    (
        crate::math::exp(log_likelihood(&q, &noise, &spans, beta)),
        best,
    )
}

/// The grid point with flat index `p` (the first axis varies slowest).
fn grid_point(axes: &[SearchAxis], mut p: usize) -> Vec<usize> {
    let mut idx = vec![0; axes.len()];
    for (i, axis) in axes.iter().enumerate().rev() {
        idx[i] = p % axis.values.len();
        p /= axis.values.len();
    }
    idx
}

/// Fits weights and β to the decisions. Decisions without a choice are left out. Errors: no
/// decision with a choice, an empty axis, or decisions whose term count differs from the
/// axes'.
pub fn fit(decisions: &[DecisionValues], options: &FitOptions) -> Result<Fit, String> {
    let axes = &options.axes;
    if let Some(a) = axes.iter().find(|a| a.values.is_empty()) {
        return Err(format!("the search range of `{}` has no values", a.name));
    }
    let used: Vec<&DecisionValues> = decisions.iter().filter(|d| d.is_a_choice()).collect();
    if used.is_empty() {
        return Err("no decision with a choice between two or more actions".into());
    }
    if options.references.levels.len() != axes.len() {
        return Err(format!(
            "{} reference terms, the search has {}",
            options.references.levels.len(),
            axes.len()
        ));
    }
    if let Some(d) = used.iter().find(|d| d.terms() != axes.len()) {
        return Err(format!(
            "{}: {} weighed terms, the search has {}",
            d.origin,
            d.terms(),
            axes.len()
        ));
    }
    let mut spans = Vec::with_capacity(used.len());
    let mut at = 0;
    for d in &used {
        spans.push((at, at + d.actions.len(), d.chosen));
        at += d.actions.len();
    }
    let points: usize = axes.iter().map(|a| a.values.len()).product();
    // `collect` keeps the grid's order whatever the threads' timing.
    let per_point: Vec<(f64, f64)> = (0..points)
        .into_par_iter()
        .map(|p| {
            let w: Vec<f64> = grid_point(axes, p)
                .iter()
                .zip(axes)
                .map(|(&i, a)| a.values[i])
                .collect();
            let mut q = Vec::with_capacity(at);
            let mut noise = Vec::with_capacity(used.len());
            let (mut one, mut corners) = (Vec::new(), Vec::new());
            for d in &used {
                d.values_under(&options.references, &w, &mut corners, &mut one);
                q.extend(one.iter().map(|v| v.0));
                noise.push(decision_noise(&one));
            }
            best_beta(&q, &noise, &spans, options.beta_max)
        })
        .collect();
    // The first best point in grid order: ties resolve the same way in every run.
    let (best, &(beta, ll)) = per_point
        .iter()
        .enumerate()
        .fold(
            None,
            |acc: Option<(usize, &(f64, f64))>, (p, v)| match acc {
                Some((_, b)) if b.1 >= v.1 => acc,
                _ => Some((p, v)),
            },
        )
        .ok_or("an empty grid")?;
    let best_idx = grid_point(axes, best);
    let weights = axes
        .iter()
        .enumerate()
        .map(|(i, axis)| profile(axis, i, axes, &per_point, ll, best_idx[i]))
        .collect();
    let random = {
        let zeros = vec![0.0; at];
        log_likelihood(&zeros, &vec![0.0; spans.len()], &spans, 0.0)
    };
    Ok(Fit {
        weights,
        beta,
        beta_at_bound: beta >= options.beta_max * (1.0 - 1e-9),
        log_likelihood: ll,
        log_likelihood_random: random,
        decisions: used.len(),
    })
}

/// Axis `i`'s profile log-likelihood and its 95% interval.
fn profile(
    axis: &SearchAxis,
    i: usize,
    axes: &[SearchAxis],
    per_point: &[(f64, f64)],
    best_ll: f64,
    best_at: usize,
) -> WeightEstimate {
    let mut prof = vec![f64::NEG_INFINITY; axis.values.len()];
    for (p, &(_, ll)) in per_point.iter().enumerate() {
        let j = grid_point(axes, p)[i];
        prof[j] = prof[j].max(ll);
    }
    let inside: Vec<usize> = (0..prof.len())
        .filter(|&j| 2.0 * (best_ll - prof[j]) <= CHI2_1_95)
        .collect();
    // The best point is always inside, so `inside` is never empty.
    let (lo_j, hi_j) = (
        *inside.first().unwrap_or(&best_at),
        *inside.last().unwrap_or(&best_at),
    );
    let statistic_at_zero = (axis.values[0] == 0.0).then(|| 2.0 * (best_ll - prof[0]));
    WeightEstimate {
        name: axis.name.clone(),
        estimate: axis.values[best_at],
        low: axis.values[lo_j],
        high: axis.values[hi_j],
        open_above: hi_j + 1 == axis.values.len(),
        on: statistic_at_zero.is_some_and(|s| s > CHI2_1_95),
        statistic_at_zero,
        profile: axis.values.iter().copied().zip(prof).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::infer::values::PolicyValue;
    use crate::rng::SimRng;

    /// Decisions between a "term" action (base 0, feature 1) and a "task" action (base
    /// `gain`, feature 0), chosen by a Boltzmann agent with weight `w` and rationality `beta`.
    fn synthetic(w: f64, beta: f64, n: usize, rng: &mut SimRng) -> Vec<DecisionValues> {
        (0..n)
            .map(|t| {
                let gain = 0.2 + 1.6 * (t % 9) as f64 / 8.0;
                let q_term = w;
                let p_term = 1.0 / (1.0 + crate::math::exp(beta * (gain - q_term)));
                DecisionValues {
                    origin: format!("d{t}"),
                    actions: vec!["term".into(), "task".into()],
                    chosen: if rng.chance(p_term) { 0 } else { 1 },
                    values: vec![
                        vec![
                            Some(PolicyValue {
                                base: 0.0,
                                features: vec![1.0],
                                std_error: 0.0,
                            });
                            2
                        ],
                        vec![
                            Some(PolicyValue {
                                base: gain,
                                features: vec![0.0],
                                std_error: 0.0,
                            });
                            2
                        ],
                    ],
                }
            })
            .collect()
    }

    fn options() -> FitOptions {
        FitOptions {
            axes: vec![SearchAxis {
                name: "x".into(),
                values: (0..=40).map(|i| i as f64 * 0.05).collect(),
            }],
            references: ReferenceGrid {
                levels: vec![vec![0.0, 2.0]],
            },
            beta_max: 100.0,
        }
    }

    #[test]
    fn recovers_a_planted_weight_and_its_interval_covers_it() {
        let mut rng = SimRng::seed_from_u64(3);
        let fit = fit(&synthetic(1.0, 8.0, 400, &mut rng), &options()).unwrap();
        let w = &fit.weights[0];
        assert!((w.estimate - 1.0).abs() <= 0.1, "{w:?}");
        assert!(
            w.low <= 1.0 && 1.0 <= w.high && w.high - w.low < 0.5,
            "{w:?}"
        );
        assert!(w.on, "{w:?}");
        assert!((fit.beta - 8.0).abs() < 3.0, "beta {}", fit.beta);
        assert!(fit.log_likelihood > fit.log_likelihood_random);
    }

    #[test]
    fn a_weight_of_zero_is_not_called_on() {
        let mut rng = SimRng::seed_from_u64(4);
        let fit = fit(&synthetic(0.0, 8.0, 200, &mut rng), &options()).unwrap();
        let w = &fit.weights[0];
        assert_eq!(w.low, 0.0, "{w:?}");
        assert!(!w.on, "{w:?}");
    }

    #[test]
    fn random_choices_give_a_wide_interval_and_a_small_beta() {
        let mut rng = SimRng::seed_from_u64(5);
        let fit = fit(&synthetic(1.0, 0.0, 100, &mut rng), &options()).unwrap();
        let w = &fit.weights[0];
        assert!(w.high - w.low > 1.0, "{w:?}");
        assert!(fit.beta < 2.0, "beta {}", fit.beta);
    }

    #[test]
    fn a_choice_against_values_within_their_noise_is_weak_evidence() {
        // One decision: the action taken is worth 1 less than the other.
        let q = [0.0, 1.0];
        let spans = [(0, 2, 0)];
        let certain = log_likelihood(&q, &[0.0], &spans, 10.0);
        let noisy = log_likelihood(&q, &[2.0], &spans, 10.0);
        assert!(certain < -9.0, "{certain}");
        assert!(noisy > -1.0 && noisy < -0.69, "{noisy}");
        // However large β, a noisy decision's rationality stays bounded.
        assert!(effective_beta(1e9, 2.0) < 0.5);
        assert_eq!(effective_beta(3.0, 0.0), 3.0);
    }

    #[test]
    fn no_choice_is_an_error_not_a_panic() {
        let d = DecisionValues {
            origin: "only".into(),
            actions: vec!["wait".into()],
            chosen: 0,
            values: vec![vec![Some(PolicyValue {
                base: 0.0,
                features: vec![0.0],
                std_error: 0.0,
            })]],
        };
        assert!(fit(&[d], &options()).is_err());
    }
}
