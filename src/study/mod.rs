//! The human study of the paper's section V-C, after the videos: a survey asset, the
//! counterbalanced orders, the static study folder a participant runs in a browser, the
//! response file, a local server that collects responses, and simulated participants.
//!
//! Value-neutral like the core: constructs and factors are names read from the survey file and
//! the render's manifest; nothing here knows which values a study is about.

pub mod captions;
pub mod design;
pub mod orders;
pub mod participants;
pub mod power;
pub mod responses;
pub mod server;
pub mod site;
pub mod survey;

pub use design::{ConditionVideo, Cue, StudyDesign};
pub use responses::{
    ResponseRow, ResponsesError, check_responses, parse_responses, read_responses, write_responses,
};
pub use survey::{Construct, Survey, SurveyError, SurveyItem};
