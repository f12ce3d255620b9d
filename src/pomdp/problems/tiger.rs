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
        Self {
            listen_accuracy: 0.85,
            listen_reward: -1.0,
            tiger_reward: -100.0,
            escape_reward: 10.0,
            discount: 0.95,
        }
    }
}

fn random_tiger(rng: &mut SimRng) -> TigerState {
    if rng.chance(0.5) {
        TigerState::TigerLeft
    } else {
        TigerState::TigerRight
    }
}

impl Pomdp for Tiger {
    type State = TigerState;
    type Action = TigerAction;
    type Observation = TigerObservation;

    fn initial_state(&self, rng: &mut SimRng) -> TigerState {
        random_tiger(rng)
    }

    #[inline]
    fn step(
        &self,
        s: &TigerState,
        a: &TigerAction,
        rng: &mut SimRng,
    ) -> Step<TigerState, TigerObservation> {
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
                    (TigerAction::OpenLeft, TigerState::TigerLeft)
                        | (TigerAction::OpenRight, TigerState::TigerRight)
                );
                let r = if opened_tiger {
                    self.tiger_reward
                } else {
                    self.escape_reward
                };
                let next = random_tiger(rng);
                let o = if rng.chance(0.5) { HearLeft } else { HearRight };
                Step {
                    next_state: next,
                    observation: o,
                    reward: Reward::zero(2).with(1, r),
                    terminal: false,
                }
            }
        }
    }

    fn legal_actions(&self, _s: &TigerState, out: &mut Vec<TigerAction>) {
        out.extend([
            TigerAction::Listen,
            TigerAction::OpenLeft,
            TigerAction::OpenRight,
        ]);
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn reward_range(&self) -> (f64, f64) {
        (
            self.tiger_reward.min(self.listen_reward),
            self.escape_reward.max(self.listen_reward),
        )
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
                if hears_tiger {
                    self.listen_accuracy
                } else {
                    1.0 - self.listen_accuracy
                }
            }
            _ => 0.5,
        })
    }
}

/// Probability that the tiger is on the left under a belief.
pub fn prob_tiger_left(b: &crate::pomdp::WeightedParticles<TigerState>) -> f64 {
    b.probability(|s| *s == TigerState::TigerLeft)
        .unwrap_or(0.5)
}

/// A rollout policy that is a real (history-based) Tiger policy: listen until one side has
/// been heard twice more than the other, then open the other door; start over after opening
/// (this is the optimal Tiger policy for γ = 0.95: see the tests).
///
/// It is belief-aware: [`RolloutPolicy::begin_search`] turns the root belief into a net listen
/// count (log-odds in units of one listen), and it follows POMCP's tree
/// ([`RolloutPolicy::follows_tree`]), so a leaf's rollout continues from the net count of the
/// leaf's whole history instead of starting from scratch. It ignores the true state, so leaf
/// values are unbiased estimates.
///
/// Tree priors ([`RolloutPolicy::prior`]): with `prior_visits > 0`, a freshly expanded action
/// starts with `prior_visits` visits at the value of taking it and then following this
/// rollout policy (computed exactly from `model` over net counts). Without priors POMCP
/// must try every action of every new node once, and the forced door openings (≈ −45 each
/// under uncertainty) drag the mean backups 20–30 below the true values.
///
/// Leaf values ([`RolloutPolicy::leaf_value`], off by default, `leaf_values`): a leaf is
/// valued at the exact value of this policy from the leaf's net count instead of by a
/// simulated rollout. Same mean as the rollout (which ignores the true state), without the
/// ±100 of the doors it would open over some 90 steps.
#[derive(Clone, Debug)]
pub struct TigerRollout {
    net_left: i32,
    root_net: i32,
    /// The model the rollout reasons with (listen accuracy, rewards, discount).
    pub model: Tiger,
    /// `N_init` of the tree priors; 0 turns priors off.
    pub prior_visits: u32,
    /// Value leaves exactly instead of by simulated rollouts (see the type's docs).
    pub leaf_values: bool,
    /// Value of this policy at net counts −1, 0, 1 (computed on first use).
    values: Option<[f64; 3]>,
}

impl Default for TigerRollout {
    fn default() -> Self {
        Self::new(Tiger::default())
    }
}

impl TigerRollout {
    /// The rollout for `model`, with tree priors of 20 visits.
    pub fn new(model: Tiger) -> Self {
        Self {
            net_left: 0,
            root_net: 0,
            model,
            prior_visits: 20,
            leaf_values: false,
            values: None,
        }
    }

    /// Without tree priors (plain UCT expansion).
    pub fn without_priors(mut self) -> Self {
        self.prior_visits = 0;
        self
    }

    /// `P(tiger left)` after a net count of `net` listens heard left, from a uniform start.
    pub fn p_left(&self, net: i32) -> f64 {
        let a = self.model.listen_accuracy;
        let (l, r) = (
            crate::math::powi(a, net.clamp(-200, 200)),
            crate::math::powi(1.0 - a, net.clamp(-200, 200)),
        );
        if net >= 0 {
            1.0 / (1.0 + r / l)
        } else {
            l / (l + r)
        }
    }

    /// Expected reward of opening a door at net count `net`.
    pub fn open_reward(&self, net: i32, open_right: bool) -> f64 {
        let pl = self.p_left(net);
        let p_escape = if open_right { pl } else { 1.0 - pl };
        p_escape * self.model.escape_reward + (1.0 - p_escape) * self.model.tiger_reward
    }

    fn policy_values(&mut self) -> [f64; 3] {
        if let Some(v) = self.values {
            return v;
        }
        let g = self.model.discount;
        let a = self.model.listen_accuracy;
        let mut v = [0.0f64; 3];
        for _ in 0..2000 {
            let v0 = v[1];
            let val = |n: i32, v: &[f64; 3]| -> f64 {
                if n >= 2 {
                    self.open_reward(n, true) + g * v0
                } else if n <= -2 {
                    self.open_reward(n, false) + g * v0
                } else {
                    v[(n + 1) as usize]
                }
            };
            let mut nv = [0.0; 3];
            for (i, n) in (-1..=1).enumerate() {
                let pl = self.p_left(n);
                let ph = pl * a + (1.0 - pl) * (1.0 - a);
                nv[i] = self.model.listen_reward
                    + g * (ph * val(n + 1, &v) + (1.0 - ph) * val(n - 1, &v));
            }
            v = nv;
        }
        self.values = Some(v);
        v
    }

    /// Value of this policy at net count `net`.
    pub fn policy_value(&mut self, net: i32) -> f64 {
        let v = self.policy_values();
        let g = self.model.discount;
        if net >= 2 {
            self.open_reward(net, true) + g * v[1]
        } else if net <= -2 {
            self.open_reward(net, false) + g * v[1]
        } else {
            v[(net + 1) as usize]
        }
    }

    /// Value of taking `a` at net count `net`, then following this policy.
    pub fn action_value(&mut self, net: i32, a: TigerAction) -> f64 {
        let g = self.model.discount;
        match a {
            TigerAction::OpenRight => self.open_reward(net, true) + g * self.policy_value(0),
            TigerAction::OpenLeft => self.open_reward(net, false) + g * self.policy_value(0),
            TigerAction::Listen => {
                let acc = self.model.listen_accuracy;
                let pl = self.p_left(net);
                let ph = pl * acc + (1.0 - pl) * (1.0 - acc);
                self.model.listen_reward
                    + g * (ph * self.policy_value(net + 1)
                        + (1.0 - ph) * self.policy_value(net - 1))
            }
        }
    }

    /// Net listen count (left minus right) equivalent to `P(tiger left) = p_left`.
    pub fn net_count(&self, p_left: f64) -> i32 {
        let unit = crate::math::ln(self.model.listen_accuracy / (1.0 - self.model.listen_accuracy));
        if !(unit.is_finite() && unit > 0.0) {
            return 0;
        }
        let p = p_left.clamp(1e-9, 1.0 - 1e-9);
        (crate::math::ln(p / (1.0 - p)) / unit)
            .round()
            .clamp(-50.0, 50.0) as i32
    }
}

impl crate::pomdp::planner::rollout::RolloutPolicy<TigerState, TigerAction, TigerObservation>
    for TigerRollout
{
    fn begin_search(&mut self, belief: &crate::pomdp::WeightedParticles<TigerState>) {
        self.root_net = self.net_count(prob_tiger_left(belief));
    }
    fn follows_tree(&self) -> bool {
        true
    }
    fn prior(&mut self, _s: &TigerState, a: &TigerAction) -> Option<(u32, f64)> {
        if self.prior_visits == 0 {
            return None;
        }
        Some((self.prior_visits, self.action_value(self.net_left, *a)))
    }
    fn start(&mut self, _s: &TigerState) {
        self.net_left = self.root_net;
    }
    fn leaf_value(&mut self, _s: &TigerState, _depth: usize, _max_depth: usize) -> Option<f64> {
        self.leaf_values.then(|| self.policy_value(self.net_left))
    }
    fn rollout_action(
        &mut self,
        _s: &TigerState,
        _legal: &[TigerAction],
        _rng: &mut SimRng,
    ) -> TigerAction {
        match self.net_left {
            n if n >= 2 => TigerAction::OpenRight,
            n if n <= -2 => TigerAction::OpenLeft,
            _ => TigerAction::Listen,
        }
    }
    fn observe(&mut self, a: &TigerAction, o: &TigerObservation) {
        if *a == TigerAction::Listen {
            self.net_left += if *o == TigerObservation::HearLeft {
                1
            } else {
                -1
            };
        } else {
            self.net_left = 0;
        }
    }
}

impl crate::pomdp::planner::mdp::EnumerableStates for Tiger {
    fn states(&self) -> Vec<TigerState> {
        vec![TigerState::TigerLeft, TigerState::TigerRight]
    }

    fn state_index(&self, s: &TigerState) -> Option<usize> {
        Some(match s {
            TigerState::TigerLeft => 0,
            TigerState::TigerRight => 1,
        })
    }

    /// Exact: listening keeps the tiger; opening a door resets it uniformly (one sampled
    /// step would put it behind one door for good).
    fn transitions(
        &self,
        s: &TigerState,
        a: &TigerAction,
    ) -> Option<Vec<crate::pomdp::planner::mdp::Transition>> {
        use crate::pomdp::planner::mdp::Transition;
        let here = self.state_index(s)?;
        let opened_tiger = matches!(
            (a, s),
            (TigerAction::OpenLeft, TigerState::TigerLeft)
                | (TigerAction::OpenRight, TigerState::TigerRight)
        );
        Some(match a {
            TigerAction::Listen => vec![Transition {
                next: here,
                probability: 1.0,
                reward: self.listen_reward,
                terminal: false,
            }],
            _ => (0..2)
                .map(|next| Transition {
                    next,
                    probability: 0.5,
                    reward: if opened_tiger {
                        self.tiger_reward
                    } else {
                        self.escape_reward
                    },
                    terminal: false,
                })
                .collect(),
        })
    }
}

impl crate::pomdp::planner::point_based::EnumerableObservations for Tiger {
    fn observations(&self) -> Vec<TigerObservation> {
        vec![TigerObservation::HearLeft, TigerObservation::HearRight]
    }
}
