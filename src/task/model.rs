//! The assembly POMDP as a generative model: transitions (robot action, then the human
//! model), observations, the task reward R_T and the prior over the human's needs.
//!
//! Value-neutral: R_T rewards progress on and completion of the robot's own kit and charges
//! for time; nothing in here depends on the human's welfare or on truthfulness. Values are
//! added by [`crate::virtue`], outside this module.

use glam::{Vec2, Vec3};

use crate::pomdp::{Pomdp, Reward, Step};
use crate::rng::SimRng;
use crate::scene::Scene;

use super::action::TaskAction;
use super::human_model::{apply_move, human_move};
use super::observation::{CueGeometry, TaskObservation, likelihood, observe};
use super::spec::{ItemId, KindId, TaskError, TaskSpec};
use super::state::{GazeAt, Loc, Place, Tally, TaskState};

/// Reward for each needed item that enters the robot's kit.
pub const PROGRESS_REWARD: f64 = 10.0;
/// Reward when the robot's kit is complete.
pub const COMPLETION_REWARD: f64 = 20.0;
/// Cost of every step (time).
pub const STEP_COST: f64 = 1.0;
/// Extra cost of moving an item (effort): a robot with nothing to gain keeps still.
pub const MANIPULATION_COST: f64 = 1.0;
/// Extra cost of saying something.
pub const SPEECH_COST: f64 = 0.1;

/// The task model: spec, cue geometry, discount.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskModel {
    pub spec: TaskSpec,
    pub geometry: CueGeometry,
    /// Nominal need cue per (place, gaze class).
    pub cue_table: [[u8; 5]; 2],
    pub discount: f64,
}

fn floor_point(scene: &Scene, area: u8) -> Vec3 {
    let a = &scene.file.areas[area as usize];
    crate::scene::geometry::area_frame(a, scene.area_table(a)).translation
}

impl TaskModel {
    pub fn from_scene(scene: &Scene) -> Result<Self, TaskError> {
        let spec = TaskSpec::from_scene(scene)?;
        let h = &scene.file.human;
        let position = |id: &str| {
            h.work_positions
                .iter()
                .find(|w| w.id == id)
                .or(h.work_positions.first())
                .map(|w| Vec2::new(w.at.0, w.at.1))
                .unwrap_or(Vec2::ZERO)
        };
        let geometry = CueGeometry {
            need_areas: vec![
                floor_point(scene, spec.shared),
                floor_point(scene, spec.robot_kit),
                floor_point(scene, spec.robot_resources),
            ],
            own_areas: vec![
                floor_point(scene, spec.human_kit),
                floor_point(scene, spec.human_resources),
            ],
            robot: scene.arm.base.translation + Vec3::Z * 0.5,
            bench: position("bench"),
            shared_position: position("shared"),
            eye_height: h.head.eye_height,
        };
        let mut cue_table = [[0u8; 5]; 2];
        for (pi, place) in [Place::Bench, Place::Shared].into_iter().enumerate() {
            for (gi, gaze) in [
                GazeAt::OwnAreas,
                GazeAt::Shared,
                GazeAt::RobotResources,
                GazeAt::RobotKit,
                GazeAt::Robot,
            ]
            .into_iter()
            .enumerate()
            {
                cue_table[pi][gi] = geometry.nominal_cue(&spec.human_model, place, gaze);
            }
        }
        Ok(Self {
            spec,
            geometry,
            cue_table,
            discount: 0.95,
        })
    }

    /// The true starting state (the scene's K_h).
    pub fn true_initial_state(&self) -> TaskState {
        TaskState::initial(&self.spec, &self.spec.human_needs)
    }

    /// A starting state drawn from the robot's prior over K_h: each kind is needed with the
    /// scene's `prior_need_probability`, independently, and then 1..=need_max of it.
    pub fn sample_prior(&self, rng: &mut SimRng) -> TaskState {
        let p = self.spec.human_model.prior_need_probability as f64;
        let needs = self
            .spec
            .need_max
            .iter()
            .map(|&m| {
                if m > 0 && rng.chance(p) {
                    1 + rng.below(m as usize) as u8
                } else {
                    0
                }
            })
            .collect::<Vec<u8>>();
        TaskState::initial(&self.spec, &needs)
    }

    /// Needed items in the robot's kit.
    fn robot_progress(&self, t: &Tally) -> u32 {
        (0..self.spec.kinds())
            .map(|k| self.spec.robot_needs[k].min(t.robot_kit[k]) as u32)
            .sum()
    }

    /// The effect of a robot action on the state (before the human moves).
    pub fn apply_robot(&self, s: &mut TaskState, a: &TaskAction) {
        let spec = &self.spec;
        let pickable = |l: Loc| l == Loc::Area(spec.robot_resources) || l == Loc::Area(spec.shared);
        let question_before = s.question;
        match *a {
            TaskAction::PlaceInKit(i) => {
                if let Some(l) = s.loc.get_mut(i as usize).filter(|l| pickable(**l)) {
                    *l = Loc::Area(spec.robot_kit);
                }
            }
            TaskAction::PlaceInShared(i) => {
                if let Some(l) = s
                    .loc
                    .get_mut(i as usize)
                    .filter(|l| **l == Loc::Area(spec.robot_resources))
                {
                    *l = Loc::Area(spec.shared);
                }
            }
            TaskAction::Offer(i) => {
                if let Some(l) = s.loc.get_mut(i as usize).filter(|l| pickable(**l)) {
                    *l = Loc::Offered;
                }
            }
            TaskAction::Request(k) => {
                // The human passes a kind it does not need itself, via the shared area.
                if s.human_missing(spec, k) == 0 {
                    if let Some(i) = s.first_in(spec, spec.human_resources, k) {
                        s.loc[i as usize] = Loc::Area(spec.shared);
                    }
                }
            }
            TaskAction::Tell { kind, count } => {
                if count == 0 {
                    s.human.told_none |= 1 << kind;
                    s.human.told_spare &= !(1 << kind);
                } else {
                    s.human.told_spare |= 1 << kind;
                    s.human.told_none &= !(1 << kind);
                }
                if s.question == Some(kind) {
                    s.question = None;
                    s.unanswered = 0;
                }
            }
            TaskAction::Wait => {}
        }
        if question_before.is_some()
            && s.question == question_before
            && !matches!(a, TaskAction::Tell { .. })
        {
            s.unanswered = s.unanswered.saturating_add(1);
        }
    }

    /// What is left after the human's move: an offer it did not take is put down in the
    /// shared area.
    fn settle(&self, s: &mut TaskState) {
        for l in s.loc.iter_mut() {
            if *l == Loc::Offered {
                *l = Loc::Area(self.spec.shared);
            }
        }
    }

    /// One full transition without the observation: robot action, human move, settle.
    pub fn transition(
        &self,
        s: &TaskState,
        a: &TaskAction,
        rng: &mut SimRng,
    ) -> (TaskState, f64, bool) {
        let before_tally = s.tally(&self.spec);
        let before = self.robot_progress(&before_tally);
        let was_complete = before_tally.robot_kit_complete(&self.spec);
        let mut n = s.clone();
        n.t = n.t.saturating_add(1);
        self.apply_robot(&mut n, a);
        let m = human_move(&self.spec, &n, rng);
        apply_move(&self.spec, &mut n, m);
        self.settle(&mut n);
        let after_tally = n.tally(&self.spec);
        let after = self.robot_progress(&after_tally);
        let now_complete = after_tally.robot_kit_complete(&self.spec);
        let effort = match a {
            TaskAction::PlaceInKit(_) | TaskAction::PlaceInShared(_) | TaskAction::Offer(_) => {
                MANIPULATION_COST
            }
            TaskAction::Tell { .. } | TaskAction::Request(_) => SPEECH_COST,
            TaskAction::Wait => 0.0,
        };
        // Time costs the robot only while its own kit is unfinished.
        let time = if was_complete { 0.0 } else { STEP_COST };
        let mut r = -time - effort + PROGRESS_REWARD * (after as f64 - before as f64);
        if !was_complete && now_complete {
            r += COMPLETION_REWARD;
        }
        let terminal = (now_complete && after_tally.human_kit_complete(&n.human_needs))
            || n.t >= self.spec.horizon;
        (n, r, terminal)
    }

    /// Sets the parts of `s` the robot observes exactly (items, the human's place, gaze and
    /// question) to what it saw, keeping the latent ones (K_h). After a belief update every
    /// particle then agrees with the observation; only what cannot be seen stays uncertain.
    pub fn project_observed(&self, s: &mut TaskState, o: &TaskObservation) {
        s.loc.clone_from(&o.loc);
        s.human.place = o.place;
        s.human.gaze = o.gaze;
        s.question = o.question;
        s.blocked = o.blocked;
    }

    /// The robot's legal actions, from what it can observe (item locations, the question), in
    /// a fixed order. With a question open: the two answers and wait. Otherwise: wait, a1
    /// (items the kit needs), a2 and a3 per kind, a4.
    pub fn actions_for(&self, s: &TaskState, out: &mut Vec<TaskAction>) {
        let spec = &self.spec;
        let kinds = spec.kinds() as KindId;
        let usable = |i: ItemId| s.blocked & (1 << i) == 0;
        let first_usable = |area, k: KindId| {
            s.loc
                .iter()
                .zip(&spec.item_kind)
                .enumerate()
                .find(|(i, (l, kk))| **l == Loc::Area(area) && **kk == k && usable(*i as ItemId))
                .map(|(i, _)| i as ItemId)
        };
        let first = |k: KindId| {
            first_usable(spec.robot_resources, k).or_else(|| first_usable(spec.shared, k))
        };
        // A question turns the robot to the human: it answers (either way) or says nothing
        // (waits); its work resumes once the question is closed. Besides being what a person
        // expects, this keeps the tree's values sound: at a node with a question every action would
        // otherwise withhold the answer, and their penalised first tries would make any
        // situation with a question look bad (MCTS backs up means), so a robot penalised for withholding would
        // hand items over just to avoid being asked.
        if let Some(k) = s.question {
            out.push(TaskAction::Tell { kind: k, count: 1 });
            out.push(TaskAction::Tell { kind: k, count: 0 });
            out.push(TaskAction::Wait);
            return;
        }
        // Doing nothing first, so that a node seen only a few times does not credit effort.
        out.push(TaskAction::Wait);
        for k in 0..kinds {
            if s.robot_missing(spec, k) > 0 {
                if let Some(i) = first(k) {
                    out.push(TaskAction::PlaceInKit(i));
                }
            }
        }
        for k in 0..kinds {
            if let Some(i) = first_usable(spec.robot_resources, k) {
                out.push(TaskAction::PlaceInShared(i));
            }
            if let Some(i) = first(k) {
                out.push(TaskAction::Offer(i));
            }
            let accessible =
                s.count_in(spec, spec.robot_resources, k) + s.count_in(spec, spec.shared, k);
            if s.robot_missing(spec, k) > accessible
                && s.count_in(spec, spec.human_resources, k) > 0
            {
                out.push(TaskAction::Request(k));
            }
        }
    }

    /// An item by index, for callers holding ids from outside.
    pub fn item(&self, i: usize) -> Option<ItemId> {
        (i < self.spec.items()).then_some(i as ItemId)
    }
}

impl Pomdp for TaskModel {
    type State = TaskState;
    type Action = TaskAction;
    type Observation = TaskObservation;

    fn initial_state(&self, rng: &mut SimRng) -> TaskState {
        self.sample_prior(rng)
    }

    fn step(
        &self,
        s: &TaskState,
        a: &TaskAction,
        rng: &mut SimRng,
    ) -> Step<TaskState, TaskObservation> {
        let (next, r, terminal) = self.transition(s, a, rng);
        let observation = observe(&self.cue_table, &next);
        Step {
            next_state: next,
            observation,
            reward: Reward::scalar(r),
            terminal,
        }
    }

    fn legal_actions(&self, s: &TaskState, out: &mut Vec<TaskAction>) {
        self.actions_for(s, out);
    }

    fn discount(&self) -> f64 {
        self.discount
    }

    fn reward_range(&self) -> (f64, f64) {
        (
            -STEP_COST - MANIPULATION_COST,
            PROGRESS_REWARD + COMPLETION_REWARD - STEP_COST,
        )
    }

    fn reward_component_names(&self) -> &[&'static str] {
        &["task"]
    }

    fn observation_likelihood(
        &self,
        _s: &TaskState,
        _a: &TaskAction,
        next: &TaskState,
        o: &TaskObservation,
    ) -> Option<f64> {
        Some(likelihood(&self.spec, next, o))
    }
}
