//! `virtuesim analyze`: the statistics of the video study (the paper's section V-C).
//!
//! Exclusions by the attention check, construct scores (reverse coding applied), Cronbach's α,
//! RQ1 — the 2^k within-subjects MANOVA by the multivariate approach to repeated measures,
//! with univariate follow-ups and means with 95% intervals — and RQ2 — the confusion matrix
//! of intended × perceived conditions with the accuracy and its exact interval. Generic:
//! factors, constructs and conditions come from the study's files. See docs/analysis.md.

mod analyze;
pub mod confusion;
pub mod distributions;
mod error;
pub mod linalg;
pub mod manova;
mod output;
mod plots;
mod report;
pub mod scores;
pub mod tables;

pub use analyze::{Analysis, analyze, analyze_named};
pub use confusion::{Perception, Rq2};
pub use error::AnalysisError;
pub use manova::{ConditionMean, EffectTest, Univariate};
pub use output::{OUTPUT_FILES, check_out, write_outputs};
pub use report::{report_html, summary};
pub use scores::{Reliability, ScoreTable};
