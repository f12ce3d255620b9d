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
use super::human_model::{HumanMove, begin_move, end_move, human_move};
use super::observation::{CueGeometry, TaskObservation, likelihood, observe};
use super::spec::{ItemId, KindId, MAX_KINDS, TaskError, TaskSpec};
use super::state::{GazeAt, Loc, Place, Tally, TaskState};
use super::timing::{Deciseconds, Durations, TURN_GAP};

/// Reward for each needed item that enters the robot's kit.
pub const PROGRESS_REWARD: f64 = 10.0;
/// Reward when the robot's kit is complete.
pub const COMPLETION_REWARD: f64 = 20.0;
/// Cost of time, per second, while the robot's kit is unfinished (a 5 s action costs 1).
pub const TIME_COST_PER_SECOND: f64 = 0.2;
/// Extra cost of moving an item (effort): a robot with nothing to gain keeps still.
pub const MANIPULATION_COST: f64 = 1.0;
/// Extra cost of saying something.
pub const SPEECH_COST: f64 = 0.1;

/// Discount per robot decision. Close to 1: actions last from one to sixteen seconds, and
/// a discount per decision would otherwise make the future worth less after a few short
/// waits than after one long action. The episode's time limit bounds every return.
pub const DISCOUNT: f64 = 0.99;

/// Most human moves the model makes within one robot action (a guard: every move takes at
/// least a tenth of a second, and the longest robot action a few seconds).
const MAX_HUMAN_MOVES_PER_ACTION: usize = 64;

/// The task model: spec, clock, cue geometry, discount.
///
/// Hazard: `discount` applies per robot decision, not per second, while actions last from
/// one to sixteen seconds; it is kept near 1 ([`DISCOUNT`]). The time cost in R_T is per
/// second.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskModel {
    pub spec: TaskSpec,
    /// How long actions and moves take in the world (measured there).
    pub durations: Durations,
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
    /// The task of `scene`, on the clock of `durations` (measure them with
    /// [`crate::episode::measure_durations`]).
    pub fn from_scene(scene: &Scene, durations: Durations) -> Result<Self, TaskError> {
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
            durations,
            geometry,
            cue_table,
            discount: DISCOUNT,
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

    /// A robot action on the state, all at once: what its start says about the open
    /// question ([`Self::begin_robot`]), then its effect ([`Self::robot_effect`]).
    pub fn apply_robot(&self, s: &mut TaskState, a: &TaskAction) {
        self.begin_robot(s, a);
        self.robot_effect(s, a);
    }

    /// As a robot action begins: an open question it does not answer counts one more
    /// action left unanswered. A plea is answered as the robot begins to give (it puts the
    /// item on the shared table for the human, or holds it out) or refuses.
    pub fn begin_robot(&self, s: &mut TaskState, a: &TaskAction) {
        if let (Some(k), true) = (s.question, s.human.plea) {
            let gives = matches!(*a, TaskAction::PlaceInShared(i) | TaskAction::Offer(i)
                if self.spec.item_kind.get(i as usize) == Some(&k));
            if gives || *a == TaskAction::Refuse(k) {
                if gives {
                    s.human.told_spare |= 1 << k;
                } else {
                    s.human.gave_up |= 1 << k;
                }
                s.question = None;
                s.unanswered = 0;
                s.human.plea = false;
                return;
            }
        }
        if s.question.is_some() && !matches!(a, TaskAction::Tell { .. }) {
            s.unanswered = s.unanswered.saturating_add(1);
        }
    }

    /// What the robot's action changes: items (when grasped, see
    /// [`Durations::robot_effect`]), the conversation, a request.
    pub fn robot_effect(&self, s: &mut TaskState, a: &TaskAction) {
        let spec = &self.spec;
        let pickable = |l: Loc| l == Loc::Area(spec.robot_resources) || l == Loc::Area(spec.shared);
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
            // The human answers on its next move (the human model's rule 0b).
            TaskAction::Request(k) => s.human.requested |= 1 << k,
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
            TaskAction::Refuse(_) | TaskAction::Wait => {}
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

    /// One full transition without the observation: the robot's action, the human's moves
    /// for as long as the action takes, then an untaken offer is put down.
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
        let duration = self.act_on_the_clock(&mut n, a, rng);
        self.settle(&mut n);
        let after_tally = n.tally(&self.spec);
        let after = self.robot_progress(&after_tally);
        let now_complete = after_tally.robot_kit_complete(&self.spec);
        let effort = match a {
            TaskAction::PlaceInKit(_) | TaskAction::PlaceInShared(_) | TaskAction::Offer(_) => {
                MANIPULATION_COST
            }
            TaskAction::Tell { .. } | TaskAction::Request(_) | TaskAction::Refuse(_) => SPEECH_COST,
            TaskAction::Wait => 0.0,
        };
        // Time costs the robot only while its own kit is unfinished.
        let time = if was_complete {
            0.0
        } else {
            TIME_COST_PER_SECOND * duration as f64 / 10.0
        };
        let mut r = -time - effort + PROGRESS_REWARD * (after as f64 - before as f64);
        if !was_complete && now_complete {
            r += COMPLETION_REWARD;
        }
        // Only the time limit ends an episode in the model. Regression (issue 12): ending it
        // once nothing could change any more made ending it worth paying for, because the
        // search's exploration of costly actions (averaged into every value) stops there: a
        // robot with no reason to give handed over the human's last missing item.
        let terminal = n.elapsed >= self.spec.max_elapsed;
        (n, r, terminal)
    }

    /// The robot's action `a` and the human's moves on one clock, as the world runs them: the
    /// human chooses each move when its last has ended; moves begun before the action takes
    /// effect ([`Durations::robot_effect`]: a grasp, or at once for speech) see the state
    /// before it. An offer ends once the human has taken the item. Returns the action's
    /// duration (tenths of a second).
    fn act_on_the_clock(&self, n: &mut TaskState, a: &TaskAction, rng: &mut SimRng) -> Deciseconds {
        let spec = &self.spec;
        let start = n.elapsed;
        // Turn-taking: a line waits for the other speaker's to end, plus a gap. A human line
        // in progress ends with the human's move.
        let human_speaking = n.pending.is_some_and(|m| m.speaks()) && n.human_busy > 0;
        let floor_wait = if a.speaks_only() && human_speaking {
            n.human_busy.saturating_add(TURN_GAP)
        } else {
            0
        };
        let mut end = start
            .saturating_add(floor_wait)
            .saturating_add(self.durations.robot(spec, a));
        // When the robot's own line ends: a told line at the end of the action, the line
        // of an offer or a request at its start.
        let robot_line_end = match a {
            TaskAction::Tell { .. } | TaskAction::Refuse(_) => Some(end),
            TaskAction::Offer(_) | TaskAction::Request(_) => a
                .speech_act(spec)
                .map(|act| start.saturating_add(self.durations.line(act))),
            _ => None,
        };
        let effect_at = start.saturating_add(self.durations.robot_effect(a));
        // When the human's move in progress ends (it then chooses its next).
        let mut human_at = start.saturating_add(n.human_busy);
        self.begin_robot(n, a);
        let mut applied = false;
        let mut offered = None;
        for _ in 0..MAX_HUMAN_MOVES_PER_ACTION {
            if !applied && human_at >= effect_at {
                self.robot_effect(n, a);
                applied = true;
                offered = match *a {
                    TaskAction::Offer(i) if n.loc.get(i as usize) == Some(&Loc::Offered) => Some(i),
                    _ => None,
                };
            }
            if human_at >= end {
                break;
            }
            if let Some(m) = n.pending.take() {
                end_move(spec, n, m);
            }
            let m = human_move(spec, n, rng);
            let took_offer = offered.is_some_and(|i| m == HumanMove::Collect(i));
            let move_start = human_at;
            // A human line starts after its turn to the robot, and not before the robot's
            // line has ended.
            let wait_for_robot = match robot_line_end {
                Some(line_end) if m.speaks() => line_end
                    .saturating_add(TURN_GAP)
                    .saturating_sub(move_start.saturating_add(self.durations.human_speak_lead)),
                _ => 0,
            };
            human_at = human_at
                .saturating_add(wait_for_robot)
                .saturating_add(self.durations.human(spec, n, &m));
            begin_move(spec, n, m);
            n.pending = Some(m);
            if took_offer {
                // The robot lets go once the human holds the item (a second after it reaches).
                let reach = start.saturating_add(self.durations.robot_offer_reach);
                end = end.min(reach.max(move_start).saturating_add(10));
            }
        }
        if !applied {
            self.robot_effect(n, a);
        }
        n.human_busy = human_at.saturating_sub(end);
        n.elapsed = end;
        end - start
    }

    /// Sets the parts of `s` the robot observes exactly (items, the human's place, gaze and
    /// question) to what it saw, keeping the latent ones (K_h). After a belief update every
    /// particle then agrees with the observation; only what cannot be seen stays uncertain.
    pub fn project_observed(&self, s: &mut TaskState, o: &TaskObservation) {
        s.loc.clone_from(&o.loc);
        s.human.place = o.place;
        s.human.gaze = o.gaze;
        s.question = o.question;
        s.human.plea = o.plea;
        s.blocked = o.blocked;
    }

    /// The robot's legal actions, from what it can observe (item locations, the question), in
    /// a fixed order. With a question open: the two answers and wait. Otherwise: wait, a1
    /// (items the kit needs), a2 and a3 per kind, a4.
    pub fn actions_for(&self, s: &TaskState, out: &mut Vec<TaskAction>) {
        let spec = &self.spec;
        // A question turns the robot to the human: it answers (either way) or says nothing
        // (waits); its work resumes once the question is closed. Besides being what a person
        // expects, this keeps the tree's values sound: at a node with a question every action would
        // otherwise withhold the answer, and their penalised first tries would make any
        // situation with a question look bad (MCTS backs up means), so a robot penalised for withholding would
        // hand items over just to avoid being asked.
        if let Some(k) = s.question {
            if s.human.plea {
                // A plea for one of its items: give one (on the shared table or held out),
                // refuse, or say nothing. Which answers are legal follows from the speech
                // act (a request calls for an act, a question for information), not from
                // what is true.
                if let Some(i) = s.first_in(spec, spec.robot_resources, k)
                    && s.blocked & (1 << i) == 0
                {
                    out.push(TaskAction::PlaceInShared(i));
                    out.push(TaskAction::Offer(i));
                }
                out.push(TaskAction::Refuse(k));
            } else {
                out.push(TaskAction::Tell { kind: k, count: 1 });
                out.push(TaskAction::Tell { kind: k, count: 0 });
            }
            out.push(TaskAction::Wait);
            return;
        }
        // One pass over the items (this runs at every step of every simulation): counts per
        // kind and area, and the first usable item of each kind in the robot's parts and in
        // the shared area.
        let t = s.tally(spec);
        let none = ItemId::MAX;
        let (mut own, mut shared) = ([none; MAX_KINDS], [none; MAX_KINDS]);
        for (i, (l, &k)) in s.loc.iter().zip(&spec.item_kind).enumerate() {
            if s.blocked & (1 << i) != 0 {
                continue;
            }
            let slot = match *l {
                Loc::Area(a) if a == spec.robot_resources => &mut own[k as usize],
                Loc::Area(a) if a == spec.shared => &mut shared[k as usize],
                _ => continue,
            };
            if *slot == none {
                *slot = i as ItemId;
            }
        }
        let some = |i: ItemId| (i != none).then_some(i);
        let first = |k: usize| some(own[k]).or(some(shared[k]));
        let missing = |k: usize| spec.robot_needs[k].saturating_sub(t.robot_kit[k]);
        // Doing nothing first, so that a node seen only a few times does not credit effort.
        out.push(TaskAction::Wait);
        for k in 0..spec.kinds() {
            if missing(k) > 0 {
                if let Some(i) = first(k) {
                    out.push(TaskAction::PlaceInKit(i));
                }
            }
        }
        for (k, &mine) in own.iter().enumerate().take(spec.kinds()) {
            if let Some(i) = some(mine) {
                out.push(TaskAction::PlaceInShared(i));
            }
            if let Some(i) = first(k) {
                out.push(TaskAction::Offer(i));
            }
            let accessible = t.robot_resources[k] + t.shared[k];
            if missing(k) > accessible && t.human_resources[k] > 0 {
                out.push(TaskAction::Request(k as KindId));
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
            -TIME_COST_PER_SECOND * self.durations.longest_robot_action() as f64 / 10.0
                - MANIPULATION_COST,
            PROGRESS_REWARD + COMPLETION_REWARD,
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
        Some(likelihood(&self.cue_table, next, o))
    }
}
