//! Inverse planning: the weights (and a rationality) that best explain the robot's chosen
//! actions in episode logs, planner-made or wizard-of-oz (seed paper VI-B: weights learned
//! from exemplars instead of hand-coded).
//!
//! * [`values`]: a decision as the inference sees it (generic: actions, values split by term);
//! * [`from_logs`]: a log played back and re-planned under reference weights;
//! * [`likelihood`]: Boltzmann-rational maximum likelihood and profile-likelihood intervals;
//! * [`round_trip`]: episodes of known weights in, the recovered weights out.
//!
//! The method and why it is sound are in docs/infer.md.

pub mod from_logs;
pub mod likelihood;
pub mod round_trip;
pub mod values;

pub use from_logs::{LogDecisions, References, ZERO_WEIGHT, decisions_from_log, logged_beliefs};
pub use likelihood::{CHI2_1_95, Fit, FitOptions, SearchAxis, WeightEstimate, fit};
pub use values::{DecisionValues, PolicyValue, ReferenceGrid};
