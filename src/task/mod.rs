//! The tool-kit assembly POMDP of the seed paper (section V-B), value-neutral.
//!
//! * state ([`TaskState`]): S = S_r × S_h with S_i = (K_i, C_i) made concrete — where each
//!   item is (areas, kits, hands), the human's latent kit needs K_h, where it stands and
//!   looks, what it asked and was told, and the open question;
//! * actions ([`TaskAction`]): a1 place into own kit, a2 place into the shared area, a3 offer,
//!   a4 request, speech acts about availability, wait;
//! * transition: the robot's action, and the human's moves from the stochastic behaviour
//!   model in [`human_model`] for as long as the action takes in the world ([`timing`]; the
//!   same model drives the simulated human in the world);
//! * observations ([`TaskObservation`]): items, L_h, G_h, the question, and the two-stage
//!   need signal of [`observation`];
//! * the belief over K_h in the physics world ([`NeedBelief`]), updated per human move from
//!   the move's visible consequence ([`move_evidence`]) and the need cue;
//! * reward: R_T only (progress and completion of the robot's kit, a cost per second).

mod action;
pub mod human_model;
mod inline_vec;
mod model;
pub mod move_evidence;
mod need_belief;
pub mod observation;
mod rollout;
mod spec;
mod state;
pub mod timing;

pub use action::TaskAction;
pub use human_model::{HumanMove, apply_move, begin_move, end_move, human_move};
pub use inline_vec::InlineVec;
pub use model::{
    COMPLETION_REWARD, MANIPULATION_COST, PROGRESS_REWARD, SPEECH_COST, TIME_COST_PER_SECOND,
    TaskModel,
};
pub use need_belief::{MOVE_SAMPLES, NeedBelief};
pub use observation::{
    CueGeometry, NEED_LEVELS, TaskObservation, p_need, p_need_given_distance, p_need_given_gaze,
};
pub use rollout::TaskRollout;
pub use spec::{AreaId, ItemId, KindId, MAX_ITEMS, MAX_KINDS, TaskError, TaskSpec};
pub use state::{GazeAt, HumanState, ItemLocs, KindCounts, Loc, Place, Tally, TaskState};
pub use timing::{Deciseconds, Durations, TURN_GAP};
