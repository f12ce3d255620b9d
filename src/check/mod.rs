//! The manipulation check (`virtuesim check`): before running the study, show across many
//! seeds that the conditions differ as intended and can be told apart from behaviour.

mod classify;
mod plot;
mod report;
mod run;
pub mod stats;
pub mod sweep;
mod targets;

pub use classify::{Confusion, nearest_centroid_cv};
pub use plot::{PLOTTED, write_confusion_plot, write_dose_plot, write_plot};
pub use run::{
    ALPHA, CheckOptions, CheckReport, ConditionSummary, EffectStatistic, EffectTest, EpisodeResult,
    FOLDS, NOT_FEATURES, run_check, run_episode,
};
pub use targets::{Target, study_targets, targets_table};
