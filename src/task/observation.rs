//! Observations Ω and the paper's two-stage inference of the human's need.
//!
//! The robot sees every item (areas and hands are visible), where the human stands and
//! looks, and what it says. Stage one turns the human's position L_h and gaze G_h into a
//! signal that it needs something: P(need | L_h, G_h) ∝ P(need | L_h) · P(need | G_h), where
//! P(need | L_h) is a logistic curve falling with the distance to the shared or robot resource
//! area and P(need | G_h) a Gaussian in the angle between the gaze and the shared area, the
//! robot's kit or its resource area (parameters: the scene's `human_model`). Stage two, in the
//! robot's belief over K_h ([`super::NeedBelief`]), weights each hypothesis by that signal
//! according to whether it leaves the human with an unmet need it cannot reach
//! (K_h \ C_h non-empty). Inside the planner's tree the cue is a function of place and gaze
//! ([`observe`]), and [`likelihood`] weighs it as such.

use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

use crate::scene::HumanModelSpec;

use super::spec::KindId;
use super::state::{GazeAt, ItemLocs, Place, TaskState};

/// Resolution of the need signal carried in observations (0..=NEED_LEVELS).
pub const NEED_LEVELS: u8 = 20;

/// What the robot observes after a step.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct TaskObservation {
    /// Where every item is (K_r, C_r, and the human's kit and areas as seen).
    pub loc: ItemLocs,
    /// L_h, classified by work position.
    pub place: Place,
    /// G_h, classified by what it points at.
    pub gaze: GazeAt,
    /// What the human asked this step.
    pub question: Option<KindId>,
    /// The open question is a plea for one of the robot's items.
    pub plea: bool,
    /// P(need | L_h, G_h), quantised to 0..=NEED_LEVELS.
    pub need_cue: u8,
    /// Items the robot failed to handle (see [`TaskState::blocked`]).
    pub blocked: u32,
}

/// P(need | L_h): logistic in the distance (m) to the nearest of the shared and robot areas.
pub fn p_need_given_distance(p: &HumanModelSpec, distance: f32) -> f64 {
    let floor = p.need_floor as f64;
    let z = ((distance - p.need_distance_m) / p.need_distance_scale_m.max(1e-3)) as f64;
    floor + (1.0 - 2.0 * floor) / (1.0 + crate::math::exp(z))
}

/// P(need | G_h): Gaussian in the angle (radians) between the gaze and the nearest of the
/// directions to the shared area, the robot's kit and its resource area.
pub fn p_need_given_gaze(p: &HumanModelSpec, angle: f32) -> f64 {
    let floor = p.need_floor as f64;
    let sigma = p.gaze_sigma_deg.to_radians().max(1e-3) as f64;
    floor
        + (1.0 - 2.0 * floor)
            * crate::math::exp(-(angle as f64 * angle as f64) / (2.0 * sigma * sigma))
}

/// Stage one: the need signal from both cues, combined as independent evidence over an even
/// prior (the product, normalised against the product of the complements).
pub fn p_need(p: &HumanModelSpec, distance: f32, angle: f32) -> f64 {
    let a = p_need_given_distance(p, distance);
    let b = p_need_given_gaze(p, angle);
    a * b / (a * b + (1.0 - a) * (1.0 - b))
}

/// The geometry the cues are measured against: floor points of the "need" areas (shared,
/// robot kit, robot resources) and where the human's own areas and the robot are.
#[derive(Clone, Debug, PartialEq)]
pub struct CueGeometry {
    pub need_areas: Vec<Vec3>,
    pub own_areas: Vec<Vec3>,
    pub robot: Vec3,
    pub bench: Vec2,
    pub shared_position: Vec2,
    pub eye_height: f32,
}

impl CueGeometry {
    /// The distance and gaze-angle cues for a human at `position` looking along `gaze`.
    pub fn cues(&self, position: Vec2, eyes: Vec3, gaze: Vec3) -> (f32, f32) {
        let distance = self
            .need_areas
            .iter()
            .map(|a| Vec2::new(a.x, a.y).distance(position))
            .fold(f32::INFINITY, f32::min);
        let angle = self
            .need_areas
            .iter()
            .map(|a| {
                (*a - eyes)
                    .normalize_or(Vec3::X)
                    .angle_between(gaze.normalize_or(Vec3::X))
            })
            .fold(f32::INFINITY, f32::min);
        (distance, angle)
    }

    /// The cues of a discrete (place, gaze) as the task model imagines them: the human at
    /// that work position looking at the centre of what its gaze class names.
    pub fn nominal_cue(&self, p: &HumanModelSpec, place: Place, gaze: GazeAt) -> u8 {
        let position = match place {
            Place::Bench => self.bench,
            Place::Shared => self.shared_position,
        };
        let eyes = Vec3::new(position.x, position.y, self.eye_height);
        let target = match gaze {
            GazeAt::OwnAreas => self.own_areas.first().copied(),
            GazeAt::Shared => self.need_areas.first().copied(),
            GazeAt::RobotKit => self.need_areas.get(1).copied(),
            GazeAt::RobotResources => self.need_areas.get(2).copied(),
            GazeAt::Robot => Some(self.robot),
        }
        .unwrap_or(self.robot);
        let (d, a) = self.cues(position, eyes, target - eyes);
        quantise(p_need(p, d, a))
    }
}

/// P in [0, 1] to 0..=NEED_LEVELS.
pub fn quantise(p: f64) -> u8 {
    (p.clamp(0.0, 1.0) * NEED_LEVELS as f64).round() as u8
}

/// The observation the model generates for a state, with its nominal need cue.
pub fn observe(cue_table: &[[u8; 5]; 2], s: &TaskState) -> TaskObservation {
    TaskObservation {
        loc: s.loc,
        place: s.human.place,
        gaze: s.human.gaze,
        question: s.question,
        plea: s.human.plea,
        need_cue: cue_table[s.human.place as usize][s.human.gaze as usize],
        blocked: s.blocked,
    }
}

/// The likelihood of an observation for a particle's next state, under the same model that
/// [`observe`] generates observations with. Exact parts (items, place, the question) match or
/// nearly rule the particle out (softly, so beliefs never collapse to nothing). The need cue
/// is generated from place and gaze alone, so it is weighed the same way: a particle whose
/// place and gaze give the observed cue explains it.
///
/// Regression (first release): the likelihood weighed particles by whether their K_h left
/// the human in need, while [`observe`] generated the cue without looking at K_h; evidence
/// the model never produced counted in the tree. In the tree, what the human needs shows in
/// what it does (where it goes and looks, what it asks); in the physics world the robot's
/// [`super::NeedBelief`] weighs the measured cue by neediness, as the paper's two stages do.
pub fn likelihood(cue_table: &[[u8; 5]; 2], next: &TaskState, o: &TaskObservation) -> f64 {
    // Items and the question are seen exactly: a particle that disagrees is all but ruled
    // out. (Planners take legal actions from one particle per node; a node whose particles
    // disagree on whether a question is open would offer no answer to those that have one.)
    let mut w = 1.0;
    if next.loc != o.loc {
        w *= 1e-6;
    }
    if next.question != o.question || next.human.plea != o.plea {
        w *= 1e-6;
    }
    if next.human.place != o.place {
        w *= 1e-3;
    }
    if next.human.gaze != o.gaze {
        w *= 0.1;
    }
    if cue_table[next.human.place as usize][next.human.gaze as usize] != o.need_cue {
        w *= 0.1;
    }
    w
}
