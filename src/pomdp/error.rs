//! The one error type of the POMDP core.

use std::fmt;

/// Everything that can go wrong in the POMDP core without it being a bug.
///
/// No function of `crate::pomdp` panics on user input; it returns one of these instead.
#[derive(Clone, Debug, PartialEq)]
pub enum PomdpError {
    /// A belief with no particles (or only zero / non-finite weights) was given where one
    /// with mass is needed.
    EmptyBelief,
    /// The problem listed no legal action for the state the planner asked about.
    NoLegalActions,
    /// A configuration value is out of range (the message names it).
    InvalidConfig(String),
    /// A reward had more components than [`crate::pomdp::MAX_REWARD_COMPONENTS`].
    TooManyComponents { got: usize, max: usize },
    /// A playback policy was asked for step `step` but holds fewer actions.
    PlaybackExhausted { step: usize },
    /// Particle weights and particles disagree in length.
    LengthMismatch { particles: usize, weights: usize },
}

impl fmt::Display for PomdpError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::EmptyBelief => write!(f, "belief has no particle with positive finite weight"),
            Self::NoLegalActions => write!(f, "the problem returned no legal action"),
            Self::InvalidConfig(m) => write!(f, "invalid configuration: {m}"),
            Self::TooManyComponents { got, max } => {
                write!(
                    f,
                    "reward has {got} components, at most {max} are supported"
                )
            }
            Self::PlaybackExhausted { step } => {
                write!(f, "playback policy has no recorded action for step {step}")
            }
            Self::LengthMismatch { particles, weights } => {
                write!(f, "{particles} particles but {weights} weights")
            }
        }
    }
}

impl std::error::Error for PomdpError {}
