//! A generic POMDP core: generative models, particle beliefs, online planners (POMCP and
//! PFT-DPW) with rewards split into named components and optional belief-dependent rewards,
//! an episode simulator, and the Tiger and RockSample benchmarks that validate it.
//!
//! The pieces are kept apart as in POMDPs.jl:
//! * problem: [`Pomdp`] (a generative model; [`Reward`] holds named components),
//! * belief and updater: [`WeightedParticles`], [`ParticleFilter`] (reports depletion in an
//!   [`UpdateReport`] instead of failing),
//! * solvers / policies: [`Pomcp`], [`Pftdpw`], [`PlaybackPolicy`], [`RandomPolicy`], all
//!   behind [`Policy`]; a planner returns a [`Decision`] with serialisable [`Diagnostics`]
//!   (per root action: visits, value, value per reward component),
//! * simulator: [`Simulator`] records a [`History`].
//!
//! Determinism: every random draw comes from the `&mut SimRng` passed in; with
//! [`Budget::Simulations`] the same seed gives the same decisions and histories. Only
//! [`Budget::WallTime`] depends on the machine.
//!
//! Belief-dependent rewards (`R(E_b[f(S)], a)`): implement [`BeliefReward`] and pass it to a
//! planner's `with_belief_reward` and to [`Simulator::with_belief_reward`]; its docs say how
//! each planner approximates it (exact per node in PFT-DPW).
//!
//! # Defining a problem and planning with it
//!
//! ```rust
//! use virtuesim::pomdp::{Pomdp, Pomcp, PomcpConfig, Policy, Reward, Step, WeightedParticles};
//! use virtuesim::rng::SimRng;
//!
//! /// A coin lies heads or tails. Peeking costs 1 and is right 90% of the time;
//! /// guessing right pays 10, wrong costs 20, and either guess ends the episode.
//! struct Coin;
//!
//! #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
//! enum Act { Peek, Guess(bool) }
//!
//! impl Pomdp for Coin {
//!     type State = bool; // heads?
//!     type Action = Act;
//!     type Observation = Option<bool>; // what a peek showed
//!     fn initial_state(&self, rng: &mut SimRng) -> bool { rng.chance(0.5) }
//!     fn step(&self, s: &bool, a: &Act, rng: &mut SimRng) -> Step<bool, Option<bool>> {
//!         let (o, r, end) = match *a {
//!             Act::Peek => (Some(if rng.chance(0.9) { *s } else { !*s }), Reward::zero(2).with(0, -1.0), false),
//!             Act::Guess(g) => (None, Reward::zero(2).with(1, if g == *s { 10.0 } else { -20.0 }), true),
//!         };
//!         Step { next_state: *s, observation: o, reward: r, terminal: end }
//!     }
//!     fn legal_actions(&self, _s: &bool, out: &mut Vec<Act>) {
//!         out.extend([Act::Peek, Act::Guess(true), Act::Guess(false)]);
//!     }
//!     fn discount(&self) -> f64 { 0.95 }
//!     fn reward_range(&self) -> (f64, f64) { (-20.0, 10.0) }
//!     fn reward_component_names(&self) -> &[&'static str] { &["effort", "outcome"] }
//! }
//!
//! let mut rng = SimRng::seed_from_u64(7);
//! let belief = WeightedParticles::from_sampler(500, &mut rng, |r| Coin.initial_state(r));
//! let mut planner = Pomcp::new(Coin, PomcpConfig::with_simulations(2000)).unwrap();
//! let decision = planner.decide(&belief, &mut rng).unwrap();
//! // Unsure of the coin, the planner peeks first.
//! assert_eq!(decision.action, Act::Peek);
//! let diag = decision.diagnostics.unwrap();
//! for a in &diag.actions {
//!     // `components` follows `component_names` and sums to `value`.
//!     let sum: f64 = a.components.iter().sum();
//!     assert!((sum - a.value).abs() < 1e-9, "{:?}", a);
//! }
//! ```

// `!(x > 0.0)` is deliberate throughout: it is true for NaN, which must count as "no mass".
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod belief;
pub mod bench;
pub mod diagnostics;
pub mod error;
pub mod model;
pub mod planner;
pub mod policy;
pub mod problems;
pub mod reward;
pub mod simulate;

pub use belief::{
    CumulativeSampler, FilterMethod, ParticleFilter, Perturbation, Reinvigoration, UpdateMethod,
    UpdateReport, WeightedParticles,
};
pub use diagnostics::{ActionStats, Diagnostics};
pub use error::PomdpError;
pub use model::{Pomdp, Step};
pub use planner::bounds::{
    BlindDefault, DefaultPolicy, FnDefault, MdpUpper, ModeDefault, QmdpDefault, QmdpUpper,
    RandomDefault, TrivialUpper, UpperBound,
};
pub use planner::despot::{Despot, DespotConfig};
pub use planner::mdp::{EnumerableStates, FnRollout, MdpLeaf, MdpValue, Transition};
pub use planner::pft_dpw::{Backup, PftDpwConfig, Pftdpw, RootAllocation};
pub use planner::point_based::{AlphaDefault, AlphaVectors, EnumerableObservations, PerseusConfig};
pub use planner::pomcp::{Pomcp, PomcpConfig};
pub use planner::qmdp_leaf::QmdpBeliefLeaf;
pub use planner::rollout::{RolloutPolicy, UniformRollout};
pub use planner::{Budget, auto_exploration, horizon_depth};
pub use policy::{Decision, FnPolicy, PlaybackPolicy, Policy, RandomPolicy};
pub use reward::{BeliefReward, MAX_REWARD_COMPONENTS, Reward};
pub use simulate::{
    BeliefFeatures, BeliefSummary, History, HistoryStep, InitialBelief, Simulator, mean_and_se,
};
