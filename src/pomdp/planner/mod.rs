//! Online planners: POMCP, PFT-DPW and AR-DESPOT, and what they share (budgets, UCB,
//! generic leaf estimates and bounds in [`mdp`] and [`bounds`]).

pub mod bounds;
pub mod despot;
#[cfg(test)]
mod despot_lazy_tests;
pub(crate) mod despot_tree;
pub mod mdp;
pub mod pft_dpw;
pub mod point_based;
mod point_based_trials;
pub mod pomcp;
pub mod qmdp_leaf;
pub mod rollout;

use crate::pomdp::error::PomdpError;
use crate::pomdp::model::Pomdp;
use crate::pomdp::reward::BeliefReward;
use std::time::{Duration, Instant};

/// How much search one decision gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// A fixed number of simulations: deterministic given the seed.
    Simulations(u64),
    /// Search until this much wall time has passed (checked every 16 simulations; at least
    /// one simulation runs). Hazard: the number of simulations, hence the decision, then
    /// depends on machine load: not reproducible.
    WallTime(Duration),
}

impl Budget {
    pub(crate) fn validate(&self) -> Result<(), PomdpError> {
        match self {
            Budget::Simulations(0) => {
                Err(PomdpError::InvalidConfig("Budget::Simulations(0)".into()))
            }
            _ => Ok(()),
        }
    }

    #[inline]
    pub(crate) fn exhausted(&self, done: u64, start: Instant) -> bool {
        match *self {
            Budget::Simulations(n) => done >= n,
            Budget::WallTime(d) => done > 0 && done.is_multiple_of(16) && start.elapsed() >= d,
        }
    }
}

/// UCB1 over the action nodes `first..first + n` of a node visited `parent_visits` times:
/// the first untried one (visits 0) if any, else the one of highest
/// `q + c·sqrt(ln N / visits)`; ties keep the lower index. `stats(i)` gives (visits, q).
#[inline]
pub(crate) fn ucb1(
    first: u32,
    n: u32,
    parent_visits: u32,
    c: f64,
    stats: impl Fn(u32) -> (u32, f64),
) -> u32 {
    let logn = crate::math::ln(parent_visits.max(1) as f64);
    let mut best = first;
    let mut best_u = f64::NEG_INFINITY;
    for i in first..first + n {
        let (visits, q) = stats(i);
        if visits == 0 {
            return i;
        }
        let u = q + c * (logn / visits as f64).sqrt();
        if u > best_u {
            best_u = u;
            best = i;
        }
    }
    best
}

/// Adds return `x` to an action's running mean `q` and sum of squared deviations `m2`
/// (Welford); `n` is the visit count including `x`. The mean's update is the planners'
/// historic `q += (x − q)·(1/n)`, so adding the spread changed no value.
#[inline]
pub(crate) fn push_return(n: u32, q: &mut f64, m2: &mut f64, x: f64) {
    let delta = x - *q;
    *q += delta * (1.0 / n as f64);
    *m2 += delta * (x - *q);
}

/// Standard error of a mean of `n` returns with squared-deviation sum `m2`; `None` below two
/// returns. Hazard: tree returns are not independent draws (the policy below an action
/// improves while it is sampled), so this is the spread of what was seen, a yardstick for
/// ties rather than an exact interval.
pub fn std_error(n: u32, m2: f64) -> Option<f64> {
    (n >= 2).then(|| (m2.max(0.0) / (n - 1) as f64 / n as f64).sqrt())
}

/// Default exploration constant: `c = (max − min)` of the problem's one-step reward range
/// plus the belief reward's range (Silver & Veness 2010 use the range of returns seen;
/// the one-step span is a cheap, problem-scaled stand-in). Falls back to 1 when the range is
/// empty or not finite.
pub fn auto_exploration<P: Pomdp>(
    problem: &P,
    belief_reward: Option<&dyn BeliefReward<P::State, P::Action>>,
) -> f64 {
    let (lo, hi) = problem.reward_range();
    let mut c = hi - lo;
    if let Some((blo, bhi)) = belief_reward.and_then(|b| b.reward_range()) {
        c += bhi - blo;
    }
    if c.is_finite() && c > 0.0 { c } else { 1.0 }
}

/// Default search depth: the smallest `d` with `γ^d < epsilon` (capped to 1..=1000; 100 for
/// γ = 1).
pub fn horizon_depth(gamma: f64, epsilon: f64) -> usize {
    if !(gamma > 0.0 && gamma < 1.0 && epsilon > 0.0 && epsilon < 1.0) {
        return 100;
    }
    ((crate::math::ln(epsilon) / crate::math::ln(gamma)).ceil() as usize).clamp(1, 1000)
}
