//! Episodes: the loop that joins the world, the agents' decisions and the renderer.
//!
//! * [`run_study_episode`]: the study's episode (planner, wizard-of-oz script or playback of
//!   a log driving the robot; the human model driving the human), with its log;
//! * [`render_study`]: every condition to video, manifest and metrics;
//! * [`replay`]: a logged episode re-simulated headless and compared step by step;
//! * [`run_model_episode`]: episodes on the task model alone (no physics);
//! * [`render_demo`]: the scripted demo routine of the world;
//! * [`task_model`]: the task model on the clock measured in the world ([`measure_durations`]).

mod agent;
mod demo;
mod durations;
pub mod legibility;
mod log;
mod macro_actions;
mod model_run;
pub mod observe;
mod out_lock;
mod record;
mod replay;
mod replay_checks;
mod script;
mod study;
mod study_episode;
mod study_folder;
mod study_output;

pub use agent::{
    AgentFingerprint, NeutralityError, PROGRAM_REVISION, preflight_value_neutral,
    verify_value_neutral,
};
pub use demo::{DemoOutput, DemoTimeline, SpokenLine, render_demo, simulate_demo};
pub use durations::{DurationError, measure_durations, task_model};
pub use log::{EpisodeLog, LOG_FORMAT_VERSION, LogError};
pub use model_run::{
    ModelEpisode, ModelStep, PlanConfig, initial_belief, planner, project, run_model_episode,
};
pub use out_lock::{LOCK_FILE, LockError, OutputLock};
pub use record::record_episode;
pub use replay::{
    DecisionStability, Divergence, ReplayMode, ReplayReport, checked_model, config_for_log,
    decision_stability, model_for_log, playback_driver, replay, stability_summary,
};
pub use script::{Script, ScriptError, ScriptStep};
pub use study::{
    DecisionLog, DecisionProbe, Driver, EpisodeConfig, EpisodeRun, MAX_NEED_HYPOTHESES, Metrics,
    PlaybackStep, RootActionLog, add_speech_bubbles, episode_frame, id_columns, id_fields,
    run_study_episode, run_study_episode_probed, sample_lines, short_hash,
};
pub use study_folder::{STAGING_PREFIX, publish, staging_folder};
pub use study_output::{
    ConditionOutput, FrameRecorder, Manifest, StudyOptions, action_name, encode_episode,
    metrics_csv, model_hash, render_condition, render_study, write_atomically,
};
