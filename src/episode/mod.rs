//! Episodes: the loop that joins the world, the agents' decisions and the renderer.
//!
//! For now this holds the scripted demo (both agents follow [`DemoDriver`]'s fixed routine);
//! the planner-driven episode with logs and replay (issues 6 and 7) will sit beside it.
//!
//! [`DemoDriver`]: crate::world::DemoDriver

mod demo;
mod model_run;
pub mod observe;
mod script;
mod study;
mod study_output;

pub use demo::{DemoOutput, DemoTimeline, SpokenLine, render_demo, simulate_demo};
pub use model_run::{
    ModelEpisode, ModelStep, PlanConfig, initial_belief, planner, project, run_model_episode,
};
pub use script::{Script, ScriptError, ScriptStep};
pub use study::{
    DecisionLog, Driver, EpisodeConfig, EpisodeRun, Metrics, episode_frame, run_study_episode,
};
pub use study_output::{
    ConditionOutput, EpisodeLog, LOG_FORMAT_VERSION, Manifest, StudyOptions, metrics_csv,
    model_hash, render_condition, render_study,
};
