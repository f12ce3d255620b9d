//! The fixed policies the planners are compared with: Tiger's optimal threshold policy and
//! listen-twice-then-open, RockSample's exit-immediately.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::Pomdp;
use crate::pomdp::policy::{Decision, Policy};
use crate::pomdp::problems::rock_sample::RockSample;
use crate::pomdp::problems::tiger::{
    Tiger, TigerAction, TigerObservation, TigerRollout, TigerState, prob_tiger_left,
};
use crate::rng::SimRng;

/// Tiger baseline: listen twice, then open the door opposite the tiger if both listens
/// agreed (the left door if they disagreed); repeat.
#[derive(Clone, Debug, Default)]
pub struct ListenTwiceThenOpen {
    heard: Vec<TigerObservation>,
}

impl Policy<Tiger> for ListenTwiceThenOpen {
    fn decide(
        &mut self,
        _b: &WeightedParticles<TigerState>,
        _rng: &mut SimRng,
    ) -> Result<Decision<TigerAction>, PomdpError> {
        use TigerObservation::*;
        let action = match self.heard.as_slice() {
            [HearLeft, HearLeft] => TigerAction::OpenRight,
            [HearRight, HearRight] => TigerAction::OpenLeft,
            [_, _] => TigerAction::OpenLeft,
            _ => TigerAction::Listen,
        };
        Ok(Decision {
            action,
            diagnostics: None,
        })
    }
    fn update(&mut self, a: &TigerAction, o: &TigerObservation) {
        if *a == TigerAction::Listen {
            self.heard.push(*o);
        } else {
            self.heard.clear();
        }
    }
    fn reset(&mut self) {
        self.heard.clear();
    }
    fn name(&self) -> String {
        "listen-twice-then-open".into()
    }
}

/// The optimal Tiger policy (γ = 0.95): open the door away from the side heard twice more
/// often than the other (net count from the belief, see [`TigerRollout::net_count`]), listen
/// otherwise. Its return measures the noise of the bench itself: with 1000 episodes of 100
/// steps its standard error is about 0.9 (a −100 door now and then, even at 97% certainty).
#[derive(Clone, Debug, Default)]
pub struct ThresholdTiger {
    counts: TigerRollout,
}

impl Policy<Tiger> for ThresholdTiger {
    fn decide(
        &mut self,
        b: &WeightedParticles<TigerState>,
        _rng: &mut SimRng,
    ) -> Result<Decision<TigerAction>, PomdpError> {
        let action = match self.counts.net_count(prob_tiger_left(b)) {
            n if n >= 2 => TigerAction::OpenRight,
            n if n <= -2 => TigerAction::OpenLeft,
            _ => TigerAction::Listen,
        };
        Ok(Decision {
            action,
            diagnostics: None,
        })
    }
    fn name(&self) -> String {
        "optimal".into()
    }
}

/// RockSample baseline: walk east to the exit.
#[derive(Clone, Debug, Default)]
pub struct ExitImmediately;

impl Policy<RockSample> for ExitImmediately {
    fn decide(
        &mut self,
        _b: &WeightedParticles<<RockSample as Pomdp>::State>,
        _rng: &mut SimRng,
    ) -> Result<Decision<<RockSample as Pomdp>::Action>, PomdpError> {
        Ok(Decision {
            action: crate::pomdp::problems::rock_sample::RockAction::East,
            diagnostics: None,
        })
    }
    fn name(&self) -> String {
        "exit-immediately".into()
    }
}
