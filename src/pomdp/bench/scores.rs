//! Exact-belief scores of a recorded episode: a low-variance estimate of its expected
//! return, and (Tiger) its regret against the optimal policy.
//!
//! Tiger, Tiger with `n` doors and RockSample have beliefs that can be tracked exactly from
//! the history (Tiger: one probability; `n` doors: one per door; RockSample: one independent
//! probability per rock), so the bench can score an episode by what the agent could expect
//! from each step instead of what the world drew.
//!
//! **Belief-expected return** `Σ_t γ^t r(b_t, a_t)`, with `b_t` the exact posterior before
//! step `t` and `r(b, a) = E_{s~b}[R(s, a)]`. It has the same mean as the realised return
//! `Σ_t γ^t R(s_t, a_t)` (conditional Monte Carlo: the action depends on the history and the
//! agent's own random stream only, so `E[R(s_t, a_t) | h_t, a_t] = r(b_t, a_t)`), but not the
//! noise of the draw behind each door: on Tiger the realised return's standard deviation is
//! about 29 per episode (a −100 door now and then, even at 97% certainty), the
//! belief-expected one's about 4, so 1000 episodes resolve a tenth of a point instead of a
//! whole one.
//!
//! **Regret** (Tiger): `Σ_t γ^t (V*(b_t) − Q*(b_t, a_t))`, with the optimal values of the
//! listen-until-net-±2 policy. By the performance-difference lemma its mean is
//! `V*(b0) − V^π(b0)` (over an infinite horizon), so it says how much of a planner's loss
//! to the optimum comes from which decisions, without the world's noise at all.

use crate::pomdp::problems::rock_sample::{RockAction, RockObservation, RockSample, RockState};
use crate::pomdp::problems::tiger::{
    Tiger, TigerAction, TigerObservation, TigerRollout, TigerState,
};
use crate::pomdp::problems::tiger_n::{DoorAction, TigerDoors};
use crate::pomdp::simulate::History;

/// What the exact-belief scoring says of one episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeScore {
    /// `Σ_t γ^t r(b_t, a_t)` (see the module docs).
    pub belief_expected_return: f64,
    /// Discounted regret against the optimal policy, where the problem has one.
    pub regret: Option<f64>,
    /// Decisions whose action was not an optimal one.
    pub suboptimal_decisions: u64,
}

/// Scores a Tiger episode with the exact belief (net listen count since the last opening).
pub fn score_tiger(
    tiger: &Tiger,
    h: &History<TigerState, TigerAction, TigerObservation>,
) -> EpisodeScore {
    let mut optimal = TigerRollout::new(tiger.clone());
    let mut net: i32 = 0;
    let mut disc = 1.0;
    let (mut expected, mut regret, mut wrong) = (0.0, 0.0, 0u64);
    for step in &h.steps {
        let a = step.action;
        expected += disc
            * match a {
                TigerAction::Listen => tiger.listen_reward,
                TigerAction::OpenLeft => optimal.open_reward(net, false),
                TigerAction::OpenRight => optimal.open_reward(net, true),
            };
        let q = optimal.action_value(net, a);
        let best = [
            TigerAction::Listen,
            TigerAction::OpenLeft,
            TigerAction::OpenRight,
        ]
        .map(|b| optimal.action_value(net, b))
        .into_iter()
        .fold(f64::NEG_INFINITY, f64::max);
        // Ties (none at the standard parameters) count as optimal.
        if best - q > 1e-9 {
            wrong += 1;
            regret += disc * (best - q);
        }
        net = match (a, step.observation) {
            (TigerAction::Listen, TigerObservation::HearLeft) => net + 1,
            (TigerAction::Listen, TigerObservation::HearRight) => net - 1,
            _ => 0,
        };
        disc *= tiger.discount;
    }
    EpisodeScore {
        belief_expected_return: expected,
        regret: Some(regret),
        suboptimal_decisions: wrong,
    }
}

/// Scores an episode of Tiger with `n` doors with the exact belief over the doors (Bayes'
/// rule on each listen, uniform again after an opening). No regret: the optimal policy of
/// the `n`-door problem is not built in.
pub fn score_tiger_doors(
    tiger: &TigerDoors,
    h: &History<u8, DoorAction, Option<u8>>,
) -> EpisodeScore {
    let n = tiger.doors as usize;
    let uniform = vec![1.0 / n as f64; n];
    let mut b = uniform.clone();
    let mut disc = 1.0;
    let mut expected = 0.0;
    for step in &h.steps {
        match (step.action, step.observation) {
            (DoorAction::Listen, heard) => {
                expected += disc * tiger.listen_reward;
                if let Some(heard) = heard {
                    for (door, p) in b.iter_mut().enumerate() {
                        *p *= tiger.hear_probability(door as u8, heard);
                    }
                    let z: f64 = b.iter().sum();
                    if z > 0.0 {
                        b.iter_mut().for_each(|p| *p /= z);
                    }
                }
            }
            (DoorAction::Open(d), _) => {
                let p = b.get(d as usize).copied().unwrap_or(0.0);
                expected += disc * (p * tiger.tiger_reward + (1.0 - p) * tiger.escape_reward);
                b.clone_from(&uniform);
            }
        }
        disc *= tiger.discount;
    }
    EpisodeScore {
        belief_expected_return: expected,
        regret: None,
        suboptimal_decisions: 0,
    }
}

/// Scores a RockSample episode with the exact belief (one independent `P(good)` per rock,
/// updated by Bayes' rule on each check and set to 0 by a sample).
pub fn score_rock_sample(
    rock: &RockSample,
    h: &History<RockState, RockAction, RockObservation>,
) -> EpisodeScore {
    let mut p = vec![0.5; rock.rocks.len()];
    let mut disc = 1.0;
    let mut expected = 0.0;
    for step in &h.steps {
        let (x, y) = (step.state.x, step.state.y);
        match step.action {
            RockAction::East if x + 1 >= rock.size => expected += disc * 10.0,
            RockAction::Sample => {
                if let Some(i) = rock.rock_at(x, y) {
                    expected += disc * (10.0 * p[i] - 10.0 * (1.0 - p[i]));
                    p[i] = 0.0;
                }
            }
            RockAction::Check(i) if (i as usize) < p.len() => {
                let i = i as usize;
                let acc = rock.check_accuracy(x, y, i);
                let (if_good, if_bad) = match step.observation {
                    RockObservation::Good => (acc, 1.0 - acc),
                    RockObservation::Bad => (1.0 - acc, acc),
                    RockObservation::Nothing => (1.0, 1.0),
                };
                let z = p[i] * if_good + (1.0 - p[i]) * if_bad;
                if z > 0.0 {
                    p[i] = p[i] * if_good / z;
                }
            }
            _ => {}
        }
        disc *= rock.discount;
    }
    EpisodeScore {
        belief_expected_return: expected,
        regret: None,
        suboptimal_decisions: 0,
    }
}
