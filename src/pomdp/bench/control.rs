//! A control variate for a bench row: the true start state's MDP value.
//!
//! Much of a row's spread is the world's start, not the planner: a RockSample episode whose
//! rocks are mostly good is worth more to any policy than one whose rocks are mostly bad.
//! `x = V_MDP(s_0)`, the value of the episode's start state with full information, tracks
//! that part, and its mean `μ = E[V_MDP(s_0)]` over the problem's initial distribution can
//! be computed without running the planner (many draws of `initial_state`). The regression
//! estimator
//!
//! `ŷ_cv = ȳ − β̂ (x̄ − μ)`, `β̂ = Σ(x−x̄)(y−ȳ) / Σ(x−x̄)²`
//!
//! estimates the same mean as `ȳ` (the row's return) with the variance that `x` explains
//! removed: a factor `1 − ρ²` on the variance, `ρ` the correlation of `x` and `y`. It
//! needs nothing of the problem beyond what the MDP bounds already need (listable states).
//!
//! Hazards: `β̂` is estimated from the same episodes, which biases `ŷ_cv` by `O(1/n)`
//! (negligible at the bench's hundreds of episodes, and the standard error below counts
//! the slope's uncertainty); `μ` is itself an estimate, and its error enters the standard
//! error as `β̂² · var(μ̂)`. Where `x` does not vary (the 3-door Tiger: every door's MDP
//! value is the same) there is no estimate (`None`).

use serde::Serialize;

/// The row's returns adjusted by the start state's MDP value (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ControlVariate {
    /// `μ`, the mean of `V_MDP(s_0)` over the initial distribution, and its standard error.
    pub control_mean: (f64, f64),
    /// Draws of the initial state behind `μ`.
    pub control_draws: usize,
    /// The realised return, adjusted: mean, standard error, and `ρ` with the control.
    pub realised: Adjusted,
    /// The belief-expected return, adjusted.
    pub belief_expected: Adjusted,
}

/// One return's regression estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Adjusted {
    pub mean: f64,
    pub standard_error: f64,
    /// Correlation of the return with `V_MDP(s_0)` over the episodes.
    pub correlation: f64,
    /// `β̂`.
    pub slope: f64,
}

/// The regression estimate of `E[y]` given paired controls `x` with known mean `mu` (whose
/// own variance is `mu_var`). `None` with fewer than 3 pairs, unequal lengths, or a control
/// that does not vary.
pub fn regression_estimate(y: &[f64], x: &[f64], mu: f64, mu_var: f64) -> Option<Adjusted> {
    let n = y.len();
    if n < 3 || x.len() != n {
        return None;
    }
    let nf = n as f64;
    let (ym, xm) = (y.iter().sum::<f64>() / nf, x.iter().sum::<f64>() / nf);
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (&yi, &xi) in y.iter().zip(x) {
        sxx += (xi - xm) * (xi - xm);
        sxy += (xi - xm) * (yi - ym);
        syy += (yi - ym) * (yi - ym);
    }
    // A control that is constant up to rounding explains nothing.
    if sxx <= 1e-12 * (1.0 + xm * xm) * nf {
        return None;
    }
    let slope = sxy / sxx;
    let residual = (syy - slope * sxy).max(0.0) / (nf - 2.0);
    let d = xm - mu;
    let var = residual * (1.0 / nf + d * d / sxx) + slope * slope * mu_var;
    Some(Adjusted {
        mean: ym - slope * d,
        standard_error: var.sqrt(),
        correlation: if syy > 0.0 {
            sxy / (sxx * syy).sqrt()
        } else {
            0.0
        },
        slope,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SimRng;

    /// `y = 2x + noise` with `x` uniform on 0..10 (mean 5): the adjusted mean is the true
    /// mean 10 and its standard error is the noise's alone, far below the raw one.
    #[test]
    fn a_correlated_control_removes_the_variance_it_explains() {
        let mut rng = SimRng::seed_from_u64(7);
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for _ in 0..400 {
            let xi = 10.0 * rng.next_f64();
            x.push(xi);
            y.push(2.0 * xi + 2.0 * rng.next_f64() - 1.0);
        }
        let raw = crate::pomdp::simulate::mean_and_se(&y);
        let a = regression_estimate(&y, &x, 5.0, 0.0).expect("x varies");
        assert!((a.slope - 2.0).abs() < 0.05, "slope {}", a.slope);
        assert!((a.mean - 10.0).abs() < 4.0 * a.standard_error, "{a:?}");
        // Noise uniform on ±1: s.d. 0.577, so s.e. ≈ 0.029 with 400 pairs; raw ≈ 0.29.
        assert!(a.standard_error < 0.04 && raw.1 > 0.25, "{a:?} {raw:?}");
        assert!(a.correlation > 0.99);
    }

    /// A wrong `μ` moves the estimate by `β̂ · error`: the control's mean is what the
    /// estimate rests on, so a planted error must show.
    #[test]
    fn the_estimate_moves_with_the_controls_stated_mean() {
        let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
        let y: Vec<f64> = x.iter().map(|v| 3.0 * v + 1.0).collect();
        let right = regression_estimate(&y, &x, 24.5, 0.0).expect("varies");
        let wrong = regression_estimate(&y, &x, 25.5, 0.0).expect("varies");
        assert!((right.mean - (3.0 * 24.5 + 1.0)).abs() < 1e-9);
        assert!((wrong.mean - right.mean - 3.0).abs() < 1e-9);
        // The control's own uncertainty enters the standard error.
        let uncertain = regression_estimate(&y, &x, 24.5, 0.01).expect("varies");
        assert!(
            (uncertain.standard_error - 0.3).abs() < 1e-9,
            "{uncertain:?}"
        );
    }

    #[test]
    fn a_constant_control_or_too_few_pairs_give_no_estimate() {
        let y = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(regression_estimate(&y, &[5.0; 4], 5.0, 0.0), None);
        assert_eq!(regression_estimate(&y[..2], &[1.0, 2.0], 1.5, 0.0), None);
        assert_eq!(regression_estimate(&y, &[1.0, 2.0], 1.5, 0.0), None);
    }
}
