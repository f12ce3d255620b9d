//! Tiger with `n` doors: the tiger is behind one door, uniformly. Listening costs 1 and
//! names the tiger's door with probability `accuracy` (each other door equally otherwise);
//! opening the tiger's door costs 100, any other pays 10, and an opening resets the tiger
//! uniformly (the observation after it is `None`). γ = 0.95. The episode never ends (the
//! bench runs 100 steps). With 3 doors and 0.85 accuracy the optimal value over 100 steps is
//! 37.63 (the exact dynamic program over reachable beliefs).
//!
//! Written only against the public [`Pomdp`] trait (it is a bench problem for planners that
//! were never shown it). Rewards: components `"listen"` and `"door"`.

use crate::pomdp::model::{Pomdp, Step};
use crate::pomdp::planner::mdp::{EnumerableStates, Transition};
use crate::pomdp::reward::Reward;
use crate::rng::SimRng;

/// An action: listen, or open door `i`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum DoorAction {
    Listen,
    Open(u8),
}

/// Tiger with `doors` doors (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct TigerDoors {
    /// Clamped to 2..=255 by [`TigerDoors::new`].
    pub doors: u8,
    pub accuracy: f64,
    pub listen_reward: f64,
    pub tiger_reward: f64,
    pub escape_reward: f64,
    pub discount: f64,
}

impl TigerDoors {
    /// `doors` doors with the standard rewards and 0.85 accuracy.
    pub fn new(doors: u8) -> Self {
        Self {
            doors: doors.max(2),
            accuracy: 0.85,
            listen_reward: -1.0,
            tiger_reward: -100.0,
            escape_reward: 10.0,
            discount: 0.95,
        }
    }

    /// Probability that a listen names door `heard` when the tiger is behind `tiger`.
    pub fn hear_probability(&self, tiger: u8, heard: u8) -> f64 {
        if heard == tiger {
            self.accuracy
        } else {
            (1.0 - self.accuracy) / (self.doors - 1) as f64
        }
    }

    fn door_reward(&self, tiger: u8, door: u8) -> f64 {
        if tiger == door {
            self.tiger_reward
        } else {
            self.escape_reward
        }
    }
}

impl Pomdp for TigerDoors {
    type State = u8;
    type Action = DoorAction;
    type Observation = Option<u8>;

    fn initial_state(&self, rng: &mut SimRng) -> u8 {
        rng.below(self.doors as usize) as u8
    }

    fn step(&self, s: &u8, a: &DoorAction, rng: &mut SimRng) -> Step<u8, Option<u8>> {
        match *a {
            DoorAction::Listen => {
                let heard = if rng.chance(self.accuracy) {
                    *s
                } else {
                    // One of the other doors, uniformly.
                    let k = rng.below(self.doors as usize - 1) as u8;
                    if k >= *s { k + 1 } else { k }
                };
                Step {
                    next_state: *s,
                    observation: Some(heard),
                    reward: Reward::scalar(self.listen_reward).with(1, 0.0),
                    terminal: false,
                }
            }
            DoorAction::Open(d) => Step {
                next_state: self.initial_state(rng),
                observation: None,
                reward: Reward::zero(2).with(1, self.door_reward(*s, d)),
                terminal: false,
            },
        }
    }

    fn legal_actions(&self, _s: &u8, out: &mut Vec<DoorAction>) {
        out.push(DoorAction::Listen);
        out.extend((0..self.doors).map(DoorAction::Open));
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn reward_range(&self) -> (f64, f64) {
        (self.tiger_reward, self.escape_reward)
    }

    fn reward_component_names(&self) -> &[&'static str] {
        &["listen", "door"]
    }

    fn observation_likelihood(
        &self,
        s: &u8,
        a: &DoorAction,
        _n: &u8,
        o: &Option<u8>,
    ) -> Option<f64> {
        Some(match (a, o) {
            (DoorAction::Listen, Some(h)) => self.hear_probability(*s, *h),
            (DoorAction::Open(_), None) => 1.0,
            _ => 0.0,
        })
    }
}

impl EnumerableStates for TigerDoors {
    fn states(&self) -> Vec<u8> {
        (0..self.doors).collect()
    }

    fn state_index(&self, s: &u8) -> Option<usize> {
        (*s < self.doors).then_some(*s as usize)
    }

    fn transitions(&self, s: &u8, a: &DoorAction) -> Option<Vec<Transition>> {
        Some(match *a {
            DoorAction::Listen => vec![Transition {
                next: *s as usize,
                probability: 1.0,
                reward: self.listen_reward,
                terminal: false,
            }],
            DoorAction::Open(d) => (0..self.doors)
                .map(|n| Transition {
                    next: n as usize,
                    probability: 1.0 / self.doors as f64,
                    reward: self.door_reward(*s, d),
                    terminal: false,
                })
                .collect(),
        })
    }
}

impl crate::pomdp::planner::point_based::EnumerableObservations for TigerDoors {
    fn observations(&self) -> Vec<Option<u8>> {
        std::iter::once(None)
            .chain((0..self.doors).map(Some))
            .collect()
    }
}
