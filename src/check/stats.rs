//! The statistics of the manipulation check: means with 95% bootstrap intervals, a one-sided
//! Wilcoxon signed-rank test on seed-paired differences (the conditions share seeds), a
//! one-sided Mann–Whitney U test where no pairing exists (normal approximations with tie
//! correction), and Cohen's d, written out so that the check needs no statistics dependency
//! and its figures can be verified by hand.

/// Mean, standard deviation and a 95% confidence interval of the mean.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    /// 95% percentile bootstrap interval of the mean ([`BOOTSTRAP_RESAMPLES`] resamples from
    /// a fixed seed, so it is reproducible); it stays within the values' range, so a count's
    /// interval never goes below 0 (just the mean when n < 2).
    pub low: f64,
    pub high: f64,
}

/// Resamples of the bootstrap intervals.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// The 2.5% and 97.5% percentiles of the means of `BOOTSTRAP_RESAMPLES` resamples of `xs`.
fn bootstrap_interval(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    let mut rng = crate::rng::SimRng::seed_from_u64(0xB007_5712);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| (0..n).map(|_| xs[rng.below(n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (means.len() - 1) as f64).round() as usize).min(means.len() - 1)];
    (at(0.025), at(0.975))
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
    let (low, high) = if n > 1 {
        bootstrap_interval(xs)
    } else {
        (mean, mean)
    };
    Summary {
        n,
        mean,
        sd,
        low,
        high,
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

/// The result of a one-sided Wilcoxon signed-rank test of "the paired differences tend to
/// be positive".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignedRank {
    /// Pairs whose difference is not zero (zeros carry no sign and are dropped).
    pub n: usize,
    /// Sum of the ranks of |d| over the positive differences.
    pub w_plus: f64,
    /// Standardised W+ (continuity-corrected); 0 when nothing differs.
    pub z: f64,
    /// One-sided p-value, P(W+ ≥ w_plus) under no difference (normal approximation).
    pub p: f64,
}

/// One-sided Wilcoxon signed-rank test that the differences `d` are positive.
pub fn signed_rank_greater(d: &[f64]) -> SignedRank {
    let mut nz: Vec<f64> = d.iter().copied().filter(|x| *x != 0.0).collect();
    nz.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    let n = nz.len();
    let (mut w_plus, mut tie_term, mut i) = (0.0, 0.0, 0);
    while i < n {
        let mut j = i + 1;
        while j < n && nz[j].abs() == nz[i].abs() {
            j += 1;
        }
        let mean_rank = (i + j + 1) as f64 / 2.0;
        w_plus += mean_rank * nz[i..j].iter().filter(|x| **x > 0.0).count() as f64;
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    let nf = n as f64;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
    if n == 0 || var <= 0.0 {
        return SignedRank {
            n,
            w_plus,
            z: 0.0,
            p: 1.0,
        };
    }
    let z = (w_plus - nf * (nf + 1.0) / 4.0 - 0.5) / var.sqrt();
    SignedRank {
        n,
        w_plus,
        z,
        p: normal_upper_tail(z),
    }
}

/// Cohen's d of `a` over `b` with the pooled standard deviation (NaN when both are
/// constant and equal; ±∞ when constant and different).
pub fn cohens_d(a: &[f64], b: &[f64]) -> f64 {
    let (sa, sb) = (summarise(a), summarise(b));
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let pooled = (((na - 1.0) * sa.sd * sa.sd + (nb - 1.0) * sb.sd * sb.sd)
        / (na + nb - 2.0).max(1.0))
    .sqrt();
    (sa.mean - sb.mean) / pooled
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn signed_rank_matches_a_hand_computation_and_drops_zeros() {
        // |d| ranks: 1→1, 2→2.5, 2→2.5, 4→4; positive: 1, 2, 4 → W+ = 1 + 2.5 + 4 = 7.5.
        let t = signed_rank_greater(&[1.0, -2.0, 2.0, 4.0, 0.0, 0.0]);
        assert_eq!(t.n, 4);
        assert!((t.w_plus - 7.5).abs() < 1e-12, "{t:?}");
        let clear = signed_rank_greater(&[1.0; 20]);
        assert!(clear.p < 1e-4, "{clear:?}");
        let none = signed_rank_greater(&[0.0; 20]);
        assert_eq!(none.p, 1.0);
        let against = signed_rank_greater(&[-1.0; 20]);
        assert!(against.p > 0.99, "{against:?}");
    }

    #[test]
    fn bootstrap_intervals_stay_within_the_range_of_counts() {
        let xs = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        let s = summarise(&xs);
        assert!(
            s.low >= 0.0 && s.high <= 1.0 && s.low <= s.mean && s.mean <= s.high,
            "{s:?}"
        );
        assert_eq!(summarise(&xs), s, "the interval is reproducible");
    }

    #[test]
    fn cohens_d_of_shifted_samples() {
        let d = cohens_d(&[2.0, 3.0, 4.0], &[0.0, 1.0, 2.0]);
        assert!((d - 2.0).abs() < 1e-12, "{d}");
    }

    #[test]
    fn summary_matches_a_hand_computation() {
        let s = summarise(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - 1.290_994).abs() < 1e-6);
        // The bootstrap means of four values lie within [1, 4] and around 2.5.
        assert!(
            s.low >= 1.0 && s.low < 2.5 && s.high > 2.5 && s.high <= 4.0,
            "{s:?}"
        );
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
