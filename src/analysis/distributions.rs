//! The distributions the analysis needs, written out with `crate::math` (the same bits in
//! every build): ln Γ (Lanczos), the regularized incomplete beta function (continued
//! fraction), the F and Student t distributions, and quantiles by bisection.

use crate::math::{exp, ln};

/// ln Γ(x) for x > 0 (Lanczos, g = 7, 9 terms; relative error below 1e-14). NaN for x ≤ 0.
pub fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if !x.is_finite() || x <= 0.0 {
        return f64::NAN;
    }
    if x < 0.5 {
        // Γ(x) = Γ(x + 1) / x: no reflection (and no sine) needed for positive x.
        return ln_gamma(x + 1.0) - ln(x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (i, c) in C.iter().enumerate().skip(1) {
        sum += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * ln(2.0 * std::f64::consts::PI) + (x + 0.5) * ln(t) - t + ln(sum)
}

/// The continued fraction of the incomplete beta function (modified Lentz), for
/// x < (a + 1) / (a + b + 2) where it converges fast.
fn beta_fraction(a: f64, b: f64, x: f64) -> f64 {
    const EPS: f64 = 1e-16;
    const MAX_TERMS: usize = 20_000;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..=MAX_TERMS {
        let m = m as f64;
        let m2 = 2.0 * m;
        h *= lentz_step(m * (b - m) * x / ((qam + m2) * (a + m2)), &mut c, &mut d);
        let step = lentz_step(
            -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2)),
            &mut c,
            &mut d,
        );
        h *= step;
        if (step - 1.0).abs() < EPS {
            break;
        }
    }
    h
}

/// The regularized incomplete beta function I_x(a, b), for a, b > 0 and 0 ≤ x ≤ 1
/// (NaN outside).
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if !(a > 0.0 && b > 0.0 && (0.0..=1.0).contains(&x)) {
        return f64::NAN;
    }
    if x == 0.0 {
        return 0.0;
    }
    if x == 1.0 {
        return 1.0;
    }
    let front = exp(ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * ln(x) + b * ln(1.0 - x));
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_fraction(a, b, x) / a
    } else {
        1.0 - front * beta_fraction(b, a, 1.0 - x) / b
    }
}

/// P(X > f) for X ~ F(d1, d2); 1 for f ≤ 0, NaN for a NaN argument.
pub fn f_upper_tail(f: f64, d1: f64, d2: f64) -> f64 {
    if f.is_nan() || !(d1 > 0.0 && d2 > 0.0) {
        return f64::NAN;
    }
    if f <= 0.0 {
        return 1.0;
    }
    if f == f64::INFINITY {
        return 0.0;
    }
    incomplete_beta(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f))
}

/// P(T ≤ t) for T ~ t(ν).
pub fn t_cdf(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    let tail = 0.5 * incomplete_beta(df / 2.0, 0.5, df / (df + t * t));
    if t > 0.0 { 1.0 - tail } else { tail }
}

/// P(|T| ≥ |t|) for T ~ t(ν): the two-sided p-value of a t statistic.
pub fn t_two_sided(t: f64, df: f64) -> f64 {
    if t.is_nan() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    if t.is_infinite() {
        return 0.0;
    }
    incomplete_beta(df / 2.0, 0.5, df / (df + t * t))
}

/// The x in [0, 1] with I_x(a, b) = p (bisection to the last bit: deterministic, and
/// monotone in p).
pub fn beta_quantile(p: f64, a: f64, b: f64) -> f64 {
    if !(a > 0.0 && b > 0.0 && (0.0..=1.0).contains(&p)) {
        return f64::NAN;
    }
    if p == 0.0 {
        return 0.0;
    }
    if p == 1.0 {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..1100 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if incomplete_beta(a, b, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The q-quantile of t(ν), 0 < q < 1.
pub fn t_quantile(q: f64, df: f64) -> f64 {
    if !(q > 0.0 && q < 1.0 && df > 0.0) {
        return f64::NAN;
    }
    if q == 0.5 {
        return 0.0;
    }
    // P(|T| ≥ t) = I_{ν/(ν+t²)}(ν/2, 1/2) = 2·min(q, 1 − q).
    let two_tail = 2.0 * q.min(1.0 - q);
    let x = beta_quantile(two_tail, df / 2.0, 0.5);
    let t = (df * (1.0 - x) / x).sqrt();
    if q > 0.5 { t } else { -t }
}

/// The exact (Clopper–Pearson) interval of a binomial proportion `successes / trials` at
/// confidence `1 − alpha`.
pub fn clopper_pearson(successes: u64, trials: u64, alpha: f64) -> (f64, f64) {
    if trials == 0 || successes > trials {
        return (f64::NAN, f64::NAN);
    }
    let (x, n) = (successes as f64, trials as f64);
    let low = if successes == 0 {
        0.0
    } else {
        beta_quantile(alpha / 2.0, x, n - x + 1.0)
    };
    let high = if successes == trials {
        1.0
    } else {
        beta_quantile(1.0 - alpha / 2.0, x + 1.0, n - x)
    };
    (low, high)
}

/// Lentz's floor: a denominator closer to 0 than this is replaced by it.
const TINY: f64 = 1e-300;

/// One step of the modified Lentz algorithm for the continued fraction with partial
/// numerator `aa`: updates `c` and `d` (kept away from 0) and returns the factor d·c.
fn lentz_step(aa: f64, c: &mut f64, d: &mut f64) -> f64 {
    *d = 1.0 + aa * *d;
    if d.abs() < TINY {
        *d = TINY;
    }
    *c = 1.0 + aa / *c;
    if c.abs() < TINY {
        *c = TINY;
    }
    *d = 1.0 / *d;
    *d * *c
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * b.abs().max(1.0)
    }

    #[test]
    fn ln_gamma_matches_known_values() {
        // Γ(1/2) = √π, Γ(5) = 24, Γ(10.5), Γ(0.1).
        assert!(close(ln_gamma(0.5), 0.572_364_942_924_700_1, 1e-14));
        assert!(close(ln_gamma(5.0), crate::math::ln(24.0), 1e-14));
        assert!(close(ln_gamma(1.0), 0.0, 1e-14));
        assert!(close(ln_gamma(10.5), 13.940_625_219_403_763, 1e-13));
        assert!(close(ln_gamma(0.1), 2.252_712_651_734_206, 1e-13));
        assert!(ln_gamma(0.0).is_nan() && ln_gamma(-1.0).is_nan());
    }

    #[test]
    fn incomplete_beta_matches_closed_forms() {
        // I_0.5(2, 3) = 11/16; I_x(1, 1) = x; I_x(a, 1) = x^a; symmetry.
        assert!(close(incomplete_beta(2.0, 3.0, 0.5), 0.6875, 1e-14));
        assert!(close(incomplete_beta(1.0, 1.0, 0.3), 0.3, 1e-14));
        assert!(close(
            incomplete_beta(3.5, 1.0, 0.7),
            crate::math::pow(0.7, 3.5),
            1e-13
        ));
        let (a, b, x) = (4.5, 7.25, 0.61);
        assert!(close(
            incomplete_beta(a, b, x),
            1.0 - incomplete_beta(b, a, 1.0 - x),
            1e-13
        ));
        assert!(incomplete_beta(0.0, 1.0, 0.5).is_nan());
        assert!(incomplete_beta(1.0, 1.0, 1.5).is_nan());
    }

    #[test]
    fn f_tail_matches_tables() {
        // F(2, 10) critical value at 5%: 4.102821; F(4, 17) at 1%: 4.668968; F(1, 20) at 5%: 4.351244.
        assert!(close(f_upper_tail(4.102_821, 2.0, 10.0), 0.05, 1e-6));
        assert!(close(f_upper_tail(4.668_968, 4.0, 17.0), 0.01, 1e-5));
        assert!(close(f_upper_tail(4.351_244, 1.0, 20.0), 0.05, 1e-6));
        assert_eq!(f_upper_tail(0.0, 3.0, 5.0), 1.0);
    }

    #[test]
    fn t_distribution_matches_tables() {
        assert!(close(t_quantile(0.975, 9.0), 2.262_157, 1e-6));
        assert!(close(t_quantile(0.975, 20.0), 2.085_963, 1e-6));
        assert!(close(t_quantile(0.995, 3.0), 5.840_909, 1e-6));
        assert!(close(t_quantile(0.025, 9.0), -2.262_157, 1e-6));
        assert!(close(t_cdf(2.262_157, 9.0), 0.975, 1e-7));
        assert!(close(t_cdf(0.0, 5.0), 0.5, 1e-15));
        assert!(close(t_two_sided(2.085_963, 20.0), 0.05, 1e-6));
        // The square of t is F(1, ν).
        assert!(close(
            t_two_sided(1.7, 12.0),
            f_upper_tail(1.7 * 1.7, 1.0, 12.0),
            1e-13
        ));
    }

    #[test]
    fn clopper_pearson_matches_known_intervals() {
        // 7/10: [0.3475471, 0.9332605]; 0/10: [0, 0.3084971]; 10/10: [0.6915029, 1].
        let (lo, hi) = clopper_pearson(7, 10, 0.05);
        assert!(
            close(lo, 0.347_547_1, 1e-6) && close(hi, 0.933_260_5, 1e-6),
            "{lo} {hi}"
        );
        let (lo, hi) = clopper_pearson(0, 10, 0.05);
        assert!(lo == 0.0 && close(hi, 0.308_497_1, 1e-6));
        let (lo, hi) = clopper_pearson(10, 10, 0.05);
        assert!(close(lo, 0.691_502_9, 1e-6) && hi == 1.0);
        assert!(clopper_pearson(1, 0, 0.05).0.is_nan());
    }
}
