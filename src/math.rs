//! Transcendental functions for everything that reaches the simulation, the planner, the
//! belief or an output file: the `libm` crate's pure-Rust implementations, never the
//! platform's.
//!
//! Why: `f64::exp`, `f32::sin` and friends call the system libm. glibc picks one of several
//! implementations per CPU when the program starts (FMA, AVX2 and SSE2 variants, which may
//! round differently in the last bit), and LLVM may fold calls whose arguments it can see
//! with the compiler's own libm, so how much it folds depends on the optimisation level.
//! One ULP in a likelihood or a UCB score is enough to change which action an MCTS planner
//! prefers after 10,000 simulations, and then the whole episode (issue 13: golden logs that
//! replayed under the test profile diverged at decision #0 under the release profile).
//! `libm` uses only IEEE-754 basic operations, which are exactly rounded everywhere and which
//! Rust never contracts into fused multiply-adds, so these functions give the same bits in
//! every build on every CPU of an architecture. Rapier's `enhanced-determinism` makes the
//! same choice for the physics (and glam's `libm` feature, unified in by parry, for glam).
//!
//! Hazard: a new `.exp()`, `.ln()`, `.sin()` … outside `render/` and `video/` brings the
//! platform's libm back; `tests/deterministic_math.rs` fails on one and names the line.
//! `sqrt`, `abs`, `floor`, `round` and the like are exactly rounded, so std's are fine.

/// e^x.
#[inline]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// 2^x.
#[inline]
pub fn exp2(x: f64) -> f64 {
    libm::exp2(x)
}

/// Natural logarithm.
#[inline]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// x^y.
#[inline]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// x^n by repeated squaring in a fixed order (the same sequence of exactly rounded
/// multiplications in every build; `f64::powi`'s result is unspecified and may differ between
/// a folded constant and the runtime routine).
pub fn powi(mut x: f64, n: i32) -> f64 {
    let mut e = n.unsigned_abs();
    let mut r = 1.0;
    while e > 0 {
        if e & 1 == 1 {
            r *= x;
        }
        e >>= 1;
        if e > 0 {
            x *= x;
        }
    }
    if n < 0 { 1.0 / r } else { r }
}

/// Cosine (f64).
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x) for f32.
#[inline]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    libm::sincosf(x)
}

/// atan2(y, x) for f32.
#[inline]
pub fn atan2_f32(y: f32, x: f32) -> f32 {
    libm::atan2f(y, x)
}

/// x^y for f32.
#[inline]
pub fn pow_f32(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_matches_repeated_multiplication_and_handles_negative_exponents() {
        assert_eq!(powi(0.95, 0), 1.0);
        assert_eq!(powi(3.0, 4), 81.0);
        assert_eq!(powi(2.0, -3), 0.125);
        let mut by_hand = 1.0;
        for _ in 0..13 {
            by_hand *= 0.85;
        }
        assert!((powi(0.85, 13) - by_hand).abs() < 1e-15);
    }

    #[test]
    fn the_functions_agree_with_their_definitions() {
        assert!((exp(1.0) - std::f64::consts::E).abs() < 1e-15);
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(exp2(3.0), 8.0);
        assert_eq!(pow(2.0, 10.0), 1024.0);
        let (s, c) = sin_cos_f32(std::f32::consts::FRAC_PI_2);
        assert!((s - 1.0).abs() < 1e-7 && c.abs() < 1e-7);
        assert!((atan2_f32(1.0, 1.0) - std::f32::consts::FRAC_PI_4).abs() < 1e-7);
        assert_eq!(pow_f32(2.0, 2.4), libm::powf(2.0, 2.4));
    }
}
