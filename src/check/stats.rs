//! The statistics of the manipulation check: means with 95% intervals and a one-sided
//! Mann–Whitney U test (normal approximation with tie correction), written out so that the
//! check needs no statistics dependency and its figures can be verified by hand.

/// Mean, standard deviation and a 95% confidence interval of the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    /// 95% interval of the mean: mean ± t(0.975, n−1)·sd/√n (just the mean when n < 2).
    pub low: f64,
    pub high: f64,
}

/// Two-sided 97.5% quantile of Student's t with `df` degrees of freedom (table to 30, then
/// the normal approximation with a first-order correction; exact to 3 decimals).
pub fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::INFINITY,
        1..=30 => TABLE[df - 1],
        _ => 1.959_964 + 2.372 / df as f64,
    }
}

/// Summary of `xs` (empty: n = 0 and NaN figures).
pub fn summarise(xs: &[f64]) -> Summary {
    let n = xs.len();
    if n == 0 {
        return Summary {
            n,
            mean: f64::NAN,
            sd: f64::NAN,
            low: f64::NAN,
            high: f64::NAN,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    let sd = var.sqrt();
    let half = if n > 1 {
        t_975(n - 1) * sd / (n as f64).sqrt()
    } else {
        0.0
    };
    Summary {
        n,
        mean,
        sd,
        low: mean - half,
        high: mean + half,
    }
}

/// Complementary error function (W. J. Cody's rational approximations via the
/// Numerical Recipes `erfcc` form; relative error below 1.2e-7 everywhere).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t * crate::math::exp(
        -z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))),
    );
    if x >= 0.0 { r } else { 2.0 - r }
}

/// P(Z > z) for a standard normal Z.
pub fn normal_upper_tail(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// The result of a one-sided Mann–Whitney U test of "`a` tends to be larger than `b`".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MannWhitney {
    /// U of `a`: pairs (x in a, y in b) with x > y, plus half the ties.
    pub u: f64,
    /// Standardised U (continuity-corrected); 0 when every value is tied.
    pub z: f64,
    /// One-sided p-value, P(U ≥ u) under no difference (normal approximation).
    pub p: f64,
}

/// One-sided Mann–Whitney U test that values in `a` are larger than in `b`.
pub fn mann_whitney_greater(a: &[f64], b: &[f64]) -> MannWhitney {
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    if a.is_empty() || b.is_empty() {
        return MannWhitney {
            u: 0.0,
            z: 0.0,
            p: 1.0,
        };
    }
    // Ranks of the pooled values, ties sharing their mean rank.
    let mut pooled: Vec<(f64, bool)> = a
        .iter()
        .map(|&x| (x, true))
        .chain(b.iter().map(|&y| (y, false)))
        .collect();
    pooled.sort_by(|x, y| x.0.total_cmp(&y.0));
    let n = pooled.len();
    let mut rank_sum_a = 0.0;
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i + 1;
        while j < n && pooled[j].0 == pooled[i].0 {
            j += 1;
        }
        let mean_rank = (i + j + 1) as f64 / 2.0; // ranks i+1 ..= j
        let in_a = pooled[i..j].iter().filter(|p| p.1).count() as f64;
        rank_sum_a += mean_rank * in_a;
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let u = rank_sum_a - n1 * (n1 + 1.0) / 2.0;
    let nn = n1 + n2;
    let var = n1 * n2 / 12.0 * ((nn + 1.0) - tie_term / (nn * (nn - 1.0)).max(1.0));
    if var <= 0.0 {
        return MannWhitney { u, z: 0.0, p: 1.0 };
    }
    let z = (u - n1 * n2 / 2.0 - 0.5) / var.sqrt();
    MannWhitney {
        u,
        z,
        p: normal_upper_tail(z),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_matches_a_hand_computation() {
        let s = summarise(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - 1.290_994).abs() < 1e-6);
        // 2.5 ± 3.182 · 1.291 / 2
        assert!((s.high - 4.554_02).abs() < 1e-4, "{s:?}");
    }

    #[test]
    fn normal_tail_and_erfc_agree_with_tables() {
        assert!((normal_upper_tail(1.959_964) - 0.025).abs() < 1e-6);
        assert!((normal_upper_tail(0.0) - 0.5).abs() < 1e-7);
        assert!((erfc(1.0) - 0.157_299_2).abs() < 1e-6);
        assert!((erfc(-1.0) - 1.842_700_8).abs() < 1e-6);
    }

    #[test]
    fn mann_whitney_separates_shifted_samples_and_not_equal_ones() {
        let a: Vec<f64> = (0..30).map(|i| (i % 5) as f64 + 2.0).collect();
        let b: Vec<f64> = (0..30).map(|i| (i % 5) as f64).collect();
        let r = mann_whitney_greater(&a, &b);
        assert!(r.p < 0.001, "{r:?}");
        let r = mann_whitney_greater(&b, &a);
        assert!(r.p > 0.99, "{r:?}");
        let r = mann_whitney_greater(&b, &b);
        assert!(r.p > 0.4 && r.p < 0.6, "{r:?}");
        let zeros = vec![0.0; 20];
        assert_eq!(mann_whitney_greater(&zeros, &zeros).p, 1.0);
        // All of a above all of b, with ties inside each: the U statistic is n1·n2.
        let r = mann_whitney_greater(&[2.0, 2.0, 3.0], &[0.0, 1.0, 1.0]);
        assert_eq!(r.u, 9.0);
    }
}
