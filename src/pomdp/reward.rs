//! Rewards split into named components, and rewards that depend on the belief.

use crate::pomdp::belief::WeightedParticles;
use crate::pomdp::error::PomdpError;
use serde::ser::{Serialize, SerializeSeq, Serializer};

/// Most components a [`Reward`] can hold. Kept small so a reward is a `Copy` value on the stack.
pub const MAX_REWARD_COMPONENTS: usize = 8;

/// A reward as a short fixed vector of named components; the reward is their sum.
///
/// The names live in [`crate::pomdp::Pomdp::reward_component_names`]; component `i` of every
/// reward of a problem means the same term. A problem with one term uses [`Reward::scalar`]
/// and pays nothing for the split (every loop over components runs once).
///
/// Hazard: components are positional. Two rewards of different lengths add as if the shorter
/// one had zeros at the end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reward {
    parts: [f64; MAX_REWARD_COMPONENTS],
    len: u8,
}

impl Default for Reward {
    fn default() -> Self {
        Self::zero(1)
    }
}

impl Reward {
    /// A one-component reward.
    #[inline]
    pub fn scalar(value: f64) -> Self {
        let mut parts = [0.0; MAX_REWARD_COMPONENTS];
        parts[0] = value;
        Self { parts, len: 1 }
    }

    /// `len` zero components. Hazard: `len` is clamped to `1..=MAX_REWARD_COMPONENTS`.
    #[inline]
    pub fn zero(len: usize) -> Self {
        Self {
            parts: [0.0; MAX_REWARD_COMPONENTS],
            len: len.clamp(1, MAX_REWARD_COMPONENTS) as u8,
        }
    }

    /// A reward from its component values, or an error if there are too many.
    pub fn try_from_components(values: &[f64]) -> Result<Self, PomdpError> {
        if values.len() > MAX_REWARD_COMPONENTS {
            return Err(PomdpError::TooManyComponents {
                got: values.len(),
                max: MAX_REWARD_COMPONENTS,
            });
        }
        let mut r = Self::zero(values.len());
        r.parts[..values.len()].copy_from_slice(values);
        Ok(r)
    }

    /// A reward from its component values. Hazard: values past
    /// [`MAX_REWARD_COMPONENTS`] are silently dropped; use [`Reward::try_from_components`]
    /// to be told.
    pub fn from_components(values: &[f64]) -> Self {
        let n = values.len().min(MAX_REWARD_COMPONENTS);
        let mut r = Self::zero(n);
        r.parts[..n].copy_from_slice(&values[..n]);
        r
    }

    /// This reward with component `index` set to `value` (the length grows to cover it).
    /// Hazard: an `index` past the maximum is ignored.
    #[inline]
    pub fn with(mut self, index: usize, value: f64) -> Self {
        if index < MAX_REWARD_COMPONENTS {
            self.parts[index] = value;
            self.len = self.len.max(index as u8 + 1);
        }
        self
    }

    /// The reward: the sum of the components.
    #[inline]
    pub fn total(&self) -> f64 {
        self.parts[..self.len as usize].iter().sum()
    }

    /// The component values.
    #[inline]
    pub fn components(&self) -> &[f64] {
        &self.parts[..self.len as usize]
    }

    /// Number of components.
    #[inline]
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> usize {
        self.len as usize
    }

    /// `self += k * other`, componentwise.
    #[inline]
    pub fn add_scaled(&mut self, other: &Reward, k: f64) {
        let n = other.len as usize;
        for i in 0..n {
            self.parts[i] += k * other.parts[i];
        }
        self.len = self.len.max(other.len);
    }

    /// `self * k`, componentwise.
    #[inline]
    pub fn scaled(mut self, k: f64) -> Self {
        for p in &mut self.parts[..self.len as usize] {
            *p *= k;
        }
        self
    }

    /// Moves `self` a fraction `step` towards `target` (running-mean update).
    #[inline]
    pub(crate) fn move_towards(&mut self, target: &Reward, step: f64) {
        let n = self.len.max(target.len) as usize;
        for i in 0..n {
            self.parts[i] += (target.parts[i] - self.parts[i]) * step;
        }
        self.len = n as u8;
    }
}

impl std::ops::Add for Reward {
    type Output = Reward;
    fn add(mut self, rhs: Reward) -> Reward {
        self.add_scaled(&rhs, 1.0);
        self
    }
}

impl Serialize for Reward {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut seq = serializer.serialize_seq(Some(self.len()))?;
        for v in self.components() {
            seq.serialize_element(v)?;
        }
        seq.end()
    }
}

/// A reward on the belief, beside the state reward: the seed paper's `R(E_b[f(S)], a)`.
///
/// The value returned uses the problem's component layout
/// ([`crate::pomdp::Pomdp::reward_component_names`]); put the belief term in a component of its
/// own that the state reward leaves at zero, so diagnostics show it apart. It is added to the
/// state reward of taking `action` in belief `particles`:
/// `r(b, a) = E_{s~b}[R(s, a, s')] + belief_reward(b, a)`.
///
/// How each planner approximates it:
/// * [`crate::pomdp::Pftdpw`]: exact on the node's weighted particle belief, evaluated once per
///   (node, action) when the action is first tried. At the root that is the belief passed to
///   `decide`.
/// * [`crate::pomdp::Pomcp`]: at the root, exact on the belief passed to `decide`. Below the
///   root, evaluated on the unweighted bag of states that simulations carried into the node
///   (POMCP's implicit belief), re-evaluated each time the bag has doubled since the last
///   evaluation; a node reached once sees a one-particle belief, so deep values are biased
///   towards what a fully informed agent would earn.
/// * [`crate::pomdp::Simulator`]: exact on the particle filter's belief at every real step.
///
/// Rollouts (past the tree's leaves) do not include it.
pub trait BeliefReward<S, A> {
    /// The belief term for `action` taken in belief `particles` (never empty when called).
    fn belief_reward(&self, particles: &WeightedParticles<S>, action: &A) -> Reward;

    /// What rollouts that follow the belief reward rank actions by (see the planners'
    /// `belief_reward_in_rollouts`); the reward they add is still [`Self::belief_reward`].
    /// By default the belief reward itself. A term that accrues with an action's duration
    /// should rank by what the act changes, not by its total: otherwise the shortest action
    /// always ranks best, only because it lasts least.
    fn steering_reward(&self, particles: &WeightedParticles<S>, action: &A) -> Reward {
        self.belief_reward(particles, action)
    }

    /// Bounds of the belief term's total, added to the problem's reward range when the
    /// exploration constant is picked automatically. `None`: assumed `(0, 0)`.
    fn reward_range(&self) -> Option<(f64, f64)> {
        None
    }
}

impl<S, A, F> BeliefReward<S, A> for F
where
    F: Fn(&WeightedParticles<S>, &A) -> Reward,
{
    fn belief_reward(&self, particles: &WeightedParticles<S>, action: &A) -> Reward {
        self(particles, action)
    }
}
