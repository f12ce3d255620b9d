//! The Tiger problem (Kaelbling, Littman & Cassandra 1998).
//!
//! A tiger is behind the left or right door. Listening costs 1 and reports the tiger's side
//! correctly with probability 0.85; opening the tiger's door costs 100, the other door pays
//! 10, and either opening resets the tiger uniformly (the problem never terminates). γ = 0.95.
//! V*(b0) ≈ 19.37 (infinite horizon), ≈ 19.26 over 100 steps.

use crate::pomdp::model::{Pomdp, Step};
use crate::pomdp::reward::Reward;
use crate::rng::SimRng;
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum TigerState {
    TigerLeft,
    TigerRight,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum TigerAction {
    Listen,
    OpenLeft,
    OpenRight,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
pub enum TigerObservation {
    HearLeft,
    HearRight,
}

/// Tiger with the standard parameters (see the module docs). Rewards are split into two
/// components: `"listen"` (listening costs) and `"door"` (door outcomes).
#[derive(Clone, Debug, PartialEq)]
pub struct Tiger {
    pub listen_accuracy: f64,
    pub listen_reward: f64,
    pub tiger_reward: f64,
    pub escape_reward: f64,
    pub discount: f64,
}

impl Default for Tiger {
    fn default() -> Self {
        Self { listen_accuracy: 0.85, listen_reward: -1.0, tiger_reward: -100.0, escape_reward: 10.0, discount: 0.95 }
    }
}

fn random_tiger(rng: &mut SimRng) -> TigerState {
    if rng.chance(0.5) { TigerState::TigerLeft } else { TigerState::TigerRight }
}

impl Pomdp for Tiger {
    type State = TigerState;
    type Action = TigerAction;
    type Observation = TigerObservation;

    fn initial_state(&self, rng: &mut SimRng) -> TigerState {
        random_tiger(rng)
    }

    #[inline]
    fn step(&self, s: &TigerState, a: &TigerAction, rng: &mut SimRng) -> Step<TigerState, TigerObservation> {
        use TigerObservation::*;
        match a {
            TigerAction::Listen => {
                let correct = rng.chance(self.listen_accuracy);
                let left = (*s == TigerState::TigerLeft) == correct;
                Step {
                    next_state: *s,
                    observation: if left { HearLeft } else { HearRight },
                    reward: Reward::scalar(self.listen_reward).with(1, 0.0),
                    terminal: false,
                }
            }
            open => {
                let opened_tiger = matches!(
                    (open, s),
                    (TigerAction::OpenLeft, TigerState::TigerLeft) | (TigerAction::OpenRight, TigerState::TigerRight)
                );
                let r = if opened_tiger { self.tiger_reward } else { self.escape_reward };
                let next = random_tiger(rng);
                let o = if rng.chance(0.5) { HearLeft } else { HearRight };
                Step { next_state: next, observation: o, reward: Reward::zero(2).with(1, r), terminal: false }
            }
        }
    }

    fn legal_actions(&self, _s: &TigerState, out: &mut Vec<TigerAction>) {
        out.extend([TigerAction::Listen, TigerAction::OpenLeft, TigerAction::OpenRight]);
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn reward_range(&self) -> (f64, f64) {
        (self.tiger_reward.min(self.listen_reward), self.escape_reward.max(self.listen_reward))
    }

    fn reward_component_names(&self) -> &[&'static str] {
        &["listen", "door"]
    }

    fn observation_likelihood(
        &self,
        _s: &TigerState,
        a: &TigerAction,
        next: &TigerState,
        o: &TigerObservation,
    ) -> Option<f64> {
        Some(match a {
            TigerAction::Listen => {
                let hears_tiger = matches!(
                    (o, next),
                    (TigerObservation::HearLeft, TigerState::TigerLeft)
                        | (TigerObservation::HearRight, TigerState::TigerRight)
                );
                if hears_tiger { self.listen_accuracy } else { 1.0 - self.listen_accuracy }
            }
            _ => 0.5,
        })
    }
}

/// Probability that the tiger is on the left under a belief.
pub fn prob_tiger_left(b: &crate::pomdp::WeightedParticles<TigerState>) -> f64 {
    b.probability(|s| *s == TigerState::TigerLeft).unwrap_or(0.5)
}

/// A rollout policy that is a real (history-based) Tiger policy: listen until one side has
/// been heard twice more than the other, then open the other door; start over after opening.
/// It ignores the true state, so leaf values are honest estimates.
#[derive(Clone, Debug, Default)]
pub struct TigerRollout {
    net_left: i32,
}

impl crate::pomdp::planner::rollout::RolloutPolicy<TigerState, TigerAction, TigerObservation> for TigerRollout {
    fn start(&mut self, _s: &TigerState) {
        self.net_left = 0;
    }
    fn rollout_action(&mut self, _s: &TigerState, _legal: &[TigerAction], _rng: &mut SimRng) -> TigerAction {
        match self.net_left {
            n if n >= 2 => TigerAction::OpenRight,
            n if n <= -2 => TigerAction::OpenLeft,
            _ => TigerAction::Listen,
        }
    }
    fn observe(&mut self, a: &TigerAction, o: &TigerObservation) {
        if *a == TigerAction::Listen {
            self.net_left += if *o == TigerObservation::HearLeft { 1 } else { -1 };
        } else {
            self.net_left = 0;
        }
    }
}
