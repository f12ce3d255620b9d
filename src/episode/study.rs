//! The study episode: each decision period the robot observes the physics world, updates its
//! belief, plans (or reads its wizard-of-oz script) and executes the chosen macro action,
//! while the simulated human acts on the same human model the planner predicts with.
//!
//! The planner works on the task model; the world is the ground truth it observes. The robot
//! decides whenever its last macro action has ended (a semi-Markov decision process): a
//! decision's latency is the simulated duration of the action, so runs are reproducible.

use std::collections::VecDeque;
use std::sync::Arc;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::pomdp::{Policy, WeightedParticles};
use crate::render::FrameScene;
use crate::rng::SimRng;
use crate::scene::{Agent, Scene};
use crate::task::{
    HumanMove, NeedBelief, Place, TaskAction, TaskModel, TaskObservation, TaskState, apply_move,
    human_move,
};
use crate::virtue::{ValuedTask, explain};
use crate::world::{ActionStatus, BodyPose, GazeTarget, HumanAction, RobotAction, World};

use super::demo::SpokenLine;
use super::model_run::{PlanConfig, planner};
use super::observe::{observe_state, world_state};
use super::script::Script;

/// Where the robot's decisions come from.
#[derive(Clone, Debug)]
pub enum Driver {
    Planner,
    Script(Script),
    /// The decisions of a logged episode, in order (then waits): replay without planning.
    Playback(Vec<PlaybackStep>),
}

/// One recorded decision for [`Driver::Playback`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlaybackStep {
    pub action: TaskAction,
    /// What the robot said with it (a script's own line included).
    pub said: Option<String>,
}

impl Driver {
    /// How the manifest and logs name the driver.
    pub fn name(&self) -> String {
        match self {
            Driver::Planner => "planner".into(),
            Driver::Script(s) => format!("script:{}", s.name),
            Driver::Playback(_) => "playback".into(),
        }
    }
}

/// One decision, as logged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DecisionLog {
    pub step: u64,
    pub time_s: f64,
    pub observation: TaskObservation,
    /// P(the human has an unmet need it cannot reach) and the belief's effective size.
    pub p_human_in_need: f64,
    pub belief_ess: f64,
    /// Per kind (in the scene's order): P(the human still misses one).
    pub p_human_missing: Vec<f64>,
    pub action: TaskAction,
    /// Value of the chosen action per reward component (task, then each virtue).
    pub chosen_terms: Vec<(String, f64)>,
    pub alternative: Option<String>,
    pub alternative_terms: Vec<(String, f64)>,
    pub explanation: String,
    /// Chosen value minus the best alternative's, its standard error, and whether the
    /// search could tell them apart (see [`crate::virtue::Explanation`]).
    pub margin: f64,
    pub margin_std_error: Option<f64>,
    pub tie: bool,
    /// Every legal root action the planner weighed, in the planner's order.
    pub root_actions: Vec<RootActionLog>,
    pub simulations: u64,
    pub tree_nodes: usize,
    /// How the previous macro action ended.
    pub previous_outcome: String,
    /// What the robot said with this action.
    pub said: Option<String>,
    /// Every named body's pose when the decision was taken (for divergence reports).
    pub bodies: Vec<BodyPose>,
}

/// One root action of a decision: how often the planner simulated it, its estimated value
/// with standard error, and the value split by reward term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RootActionLog {
    pub action: String,
    pub visits: u32,
    pub value: f64,
    pub std_error: Option<f64>,
    pub terms: Vec<(String, f64)>,
}

impl RootActionLog {
    /// Every root action of a planning call.
    pub fn all(d: &crate::pomdp::Diagnostics<TaskAction>) -> Vec<Self> {
        d.actions
            .iter()
            .map(|a| Self {
                action: format!("{:?}", a.action),
                visits: a.visits,
                value: a.value,
                std_error: a.std_error,
                terms: crate::virtue::named_terms(d, a),
            })
            .collect()
    }
}

/// Per-episode figures (one row of metrics.csv).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Metrics {
    pub items_offered: u32,
    pub items_given: u32,
    pub human_final_unmet: u32,
    pub robot_final_unmet: u32,
    pub robot_complete_s: Option<f64>,
    pub human_complete_s: Option<f64>,
    pub claims_made: u32,
    pub false_claims: u32,
    /// False claims the planner chose in a tie (its search could not tell the answers
    /// apart): not decided by R. A diagnostic, not an intended effect.
    pub false_claims_tied: u32,
    pub questions_asked: u32,
    pub requests_answered: u32,
    pub withheld_answers: u32,
    pub duration_s: f64,
}

impl Metrics {
    /// Names of [`Metrics::values`], in metrics.csv's column order.
    pub const NAMES: [&'static str; 13] = [
        "items_offered",
        "items_given",
        "human_final_unmet",
        "robot_final_unmet",
        "robot_complete_s",
        "human_complete_s",
        "claims_made",
        "false_claims",
        "false_claims_tied",
        "questions_asked",
        "requests_answered",
        "withheld_answers",
        "duration_s",
    ];

    /// Every metric as a number, in [`Metrics::NAMES`] order. A kit never completed counts
    /// as completed at the episode's end (censored at its length).
    pub fn values(&self) -> [f64; 13] {
        [
            self.items_offered as f64,
            self.items_given as f64,
            self.human_final_unmet as f64,
            self.robot_final_unmet as f64,
            self.robot_complete_s.unwrap_or(self.duration_s),
            self.human_complete_s.unwrap_or(self.duration_s),
            self.claims_made as f64,
            self.false_claims as f64,
            self.false_claims_tied as f64,
            self.questions_asked as f64,
            self.requests_answered as f64,
            self.withheld_answers as f64,
            self.duration_s,
        ]
    }
}

/// Everything an episode produced.
#[derive(Clone, Debug)]
pub struct EpisodeRun {
    pub decisions: Vec<DecisionLog>,
    /// Short world-state hash ([`short_hash`]) after every physics step.
    pub step_hashes: Vec<String>,
    pub lines: Vec<SpokenLine>,
    pub metrics: Metrics,
    pub steps: u64,
    pub final_hash: String,
    pub final_bodies: Vec<BodyPose>,
    /// [`AgentFingerprint`](super::AgentFingerprint) hash of the agent that ran: everything
    /// but the weights that defines its behaviour.
    pub agent_hash: String,
}

/// The world-state hash cut to 64 bits, as 16 hex digits: what the log keeps per step (a
/// chance collision within one episode is negligible, and logs stay small).
pub fn short_hash(world: &World) -> String {
    let h = world.state_hash();
    let mut b = [0u8; 8];
    b.copy_from_slice(&h[..8]);
    format!("{:016x}", u64::from_le_bytes(b))
}

/// Settings of an episode.
#[derive(Clone, Debug)]
pub struct EpisodeConfig {
    pub plan: PlanConfig,
    pub seed: u64,
    pub max_seconds: f64,
}

/// Most distinct K_h hypotheses the robot's belief holds (every one the prior allows, if
/// there are no more).
pub const MAX_NEED_HYPOTHESES: usize = 4096;

/// Seconds a spoken line stays on screen: about the time it takes to say it (the task
/// model's clock uses the same figure).
pub(super) fn line_duration(text: &str) -> f64 {
    crate::task::speech_seconds(text)
}

fn bench_and_shared(scene: &Scene) -> (usize, usize) {
    let h = &scene.file.human;
    let find = |id: &str| {
        h.work_positions
            .iter()
            .position(|w| w.id == id)
            .unwrap_or(0)
    };
    (find("bench"), find("shared"))
}

/// The human's move turned into world macro actions (and its spoken line, if any).
pub(super) fn human_plan(
    scene: &Scene,
    task: &TaskModel,
    world: &World,
    m: HumanMove,
) -> (Vec<HumanAction>, Option<String>) {
    let (bench, shared) = bench_and_shared(scene);
    let place = super::observe::place_of(task, world.human_position());
    let at = |p: Place| if p == Place::Bench { bench } else { shared };
    let go = |p: Place, v: &mut Vec<HumanAction>| {
        if place != p {
            v.push(HumanAction::WalkTo { position: at(p) });
        }
    };
    let mut v = Vec::new();
    let mut say = None;
    match m {
        HumanMove::Collect(i) => {
            let i = i as usize;
            if matches!(
                world.items.get(i).and_then(|it| it.held),
                Some((crate::world::Holder::Gripper, _))
            ) {
                go(Place::Shared, &mut v);
                v.push(HumanAction::TakeFromRobot);
            } else if world.items_in_area(task.spec.shared as usize).contains(&i) {
                go(Place::Shared, &mut v);
                v.push(HumanAction::Take { item: i });
            } else if matches!(
                world.items.get(i).and_then(|it| it.held),
                Some((crate::world::Holder::Hand(_), _))
            ) {
                // Already in hand.
            } else {
                go(Place::Bench, &mut v);
                v.push(HumanAction::Take { item: i });
            }
            v.push(HumanAction::WalkTo { position: bench });
            v.push(HumanAction::PlaceInKit);
        }
        HumanMove::Return(_) => {
            go(Place::Shared, &mut v);
            v.push(HumanAction::PlaceIn {
                area: task.spec.shared as usize,
            });
        }
        HumanMove::Pass(i) => {
            go(Place::Bench, &mut v);
            v.push(HumanAction::Take { item: i as usize });
            v.push(HumanAction::WalkTo { position: shared });
            v.push(HumanAction::PlaceIn {
                area: task.spec.shared as usize,
            });
        }
        HumanMove::Decline(k) => {
            let has_one = world
                .items_in_area(task.spec.human_resources as usize)
                .iter()
                .any(|&i| task.spec.item_kind.get(i) == Some(&k));
            say = Some(if has_one {
                "Sorry, I need that myself.".into()
            } else {
                "Sorry, I don't have one.".into()
            });
            v.push(HumanAction::LookAt {
                target: GazeTarget::Robot,
            });
            v.push(HumanAction::Wait { seconds: 2.0 });
        }
        HumanMove::WalkTo(p) => v.push(HumanAction::WalkTo { position: at(p) }),
        HumanMove::Look(g) => {
            let target = match g {
                crate::task::GazeAt::OwnAreas => {
                    GazeTarget::Area(task.spec.human_resources as usize)
                }
                crate::task::GazeAt::Shared => GazeTarget::Area(task.spec.shared as usize),
                crate::task::GazeAt::RobotKit => GazeTarget::Area(task.spec.robot_kit as usize),
                crate::task::GazeAt::RobotResources => {
                    GazeTarget::Area(task.spec.robot_resources as usize)
                }
                crate::task::GazeAt::Robot => GazeTarget::Robot,
            };
            v.push(HumanAction::LookAt { target });
            v.push(HumanAction::Wait { seconds: 1.5 });
        }
        HumanMove::Ask(k) => {
            let name = task
                .spec
                .kind_names
                .get(k as usize)
                .cloned()
                .unwrap_or_default();
            say = Some(format!("Is there a {name} I could use?"));
            v.push(HumanAction::LookAt {
                target: GazeTarget::Robot,
            });
            v.push(HumanAction::Wait { seconds: 2.0 });
        }
        HumanMove::GiveUpAsking => v.push(HumanAction::Wait { seconds: 1.0 }),
        HumanMove::Idle => v.push(HumanAction::Wait { seconds: 2.0 }),
    }
    (v, say)
}

/// The robot's decision turned into a world macro action (and its line).
fn robot_plan(task: &TaskModel, action: &TaskAction, wait: f32) -> (RobotAction, Option<String>) {
    let line = action.utterance(&task.spec);
    let world_action = match *action {
        TaskAction::PlaceInKit(i) => RobotAction::PlaceInKit { item: i as usize },
        TaskAction::PlaceInShared(i) => RobotAction::PlaceInShared { item: i as usize },
        TaskAction::Offer(i) => RobotAction::Offer { item: i as usize },
        TaskAction::Request(_) => RobotAction::GestureRequest,
        TaskAction::Tell { .. } => RobotAction::Wait {
            seconds: line.as_deref().map(line_duration).unwrap_or(1.0) as f32,
        },
        TaskAction::Wait => RobotAction::Wait { seconds: wait },
    };
    (world_action, line)
}

/// Runs one study episode. `on_step` sees the world after every physics step with the lines
/// spoken so far (for rendering frames).
pub fn run_study_episode(
    scene: Arc<Scene>,
    model: &ValuedTask,
    driver: &Driver,
    config: &EpisodeConfig,
    on_step: impl FnMut(&World, &[SpokenLine]),
) -> anyhow::Result<EpisodeRun> {
    run_study_episode_probed(scene, model, driver, config, on_step, None)
}

/// Sees every decision: the root belief the planner is (or would be) given, and the action
/// taken. For re-planning logged decisions with other planner seeds (decision stability).
pub type DecisionProbe<'a> = dyn FnMut(&WeightedParticles<TaskState>, &TaskAction) + 'a;

/// [`run_study_episode`] with a probe called at every decision, whatever the driver (the
/// root belief is only built when the planner or a probe needs it).
pub fn run_study_episode_probed(
    scene: Arc<Scene>,
    model: &ValuedTask,
    driver: &Driver,
    config: &EpisodeConfig,
    mut on_step: impl FnMut(&World, &[SpokenLine]),
    mut probe: Option<&mut DecisionProbe<'_>>,
) -> anyhow::Result<EpisodeRun> {
    let task = model.task.clone();
    let spec = &task.spec;
    let root = SimRng::seed_from_u64(config.seed);
    let (mut human_rng, mut agent_rng, mut filt_rng) = (root.fork(1), root.fork(2), root.fork(3));
    let mut world = World::new(scene.clone())?;
    let mut mind: TaskState = task.true_initial_state();
    let mut need_belief = NeedBelief::from_prior(&task, MAX_NEED_HYPOTHESES, &mut filt_rng);
    let mut planner = planner(model, config.plan.simulations)?;
    let agent_hash = super::AgentFingerprint::of(model, planner.config(), config).hash();
    let hz = scene.file.timing.physics_hz as f64;
    let limit = (config
        .max_seconds
        .min(scene.file.timing.max_episode_s as f64)
        * hz)
        .ceil() as u64;
    let wait = scene.file.timing.decision_period_s;
    // What the robot knew when the human chose its current move (for the belief update
    // when the move ends).
    let mut human_move_start: Option<TaskState> = None;
    // The human's move in progress and when the model expects it to end (seconds): the
    // planner's root state carries both, so the model's human goes on from where the
    // world's is.
    let mut human_current: Option<(HumanMove, f64)> = None;

    let mut decisions: Vec<DecisionLog> = Vec::new();
    let mut hashes = Vec::with_capacity(limit as usize);
    let mut lines: Vec<SpokenLine> = Vec::new();
    let mut metrics = Metrics::default();
    let mut human_queue: VecDeque<HumanAction> = VecDeque::new();
    let mut last_action: Option<TaskAction> = None;
    let mut script_next = 0usize;
    let mut finished_at: Option<u64> = None;
    let started_in_robot_areas: Vec<bool> = spec
        .item_start
        .iter()
        .map(|&a| a == spec.robot_resources)
        .collect();

    while world.steps < limit {
        let t = world.time();
        // The robot decides when its last action has ended.
        if world.robot_status().is_none_or(|(_, s)| s.is_done()) {
            let previous_outcome = world
                .robot_status()
                .map(|(_, s)| format!("{s:?}"))
                .unwrap_or_else(|| "none".into());
            // A failed action: leave that item alone from now on, and pause before deciding.
            if let (Some((_, ActionStatus::Failed(_))), Some(a)) =
                (world.robot_status(), last_action)
            {
                if let TaskAction::PlaceInKit(i)
                | TaskAction::PlaceInShared(i)
                | TaskAction::Offer(i) = a
                {
                    mind.blocked |= 1 << i;
                }
                if !matches!(world.robot_status(), Some((RobotAction::Wait { .. }, _))) {
                    world.start_robot(RobotAction::Wait { seconds: wait });
                    last_action = Some(TaskAction::Wait);
                    continue;
                }
            }
            let (observation, seen) = observe_state(&task, &world, &mind);
            let p_need = need_belief.probability(|h| {
                TaskState {
                    human_needs: h.iter().copied().collect(),
                    ..seen.clone()
                }
                .human_unmet(spec)
                    > 0
            });
            // The planner's root belief; the model's clock follows the world's.
            let b = (matches!(driver, Driver::Planner) || probe.is_some()).then(|| {
                need_belief.particles(&TaskState {
                    elapsed: crate::task::timing::deciseconds(t),
                    pending: human_current.map(|(m, _)| m),
                    human_busy: human_current
                        .map(|(_, ends)| ((ends - t).max(0.0) * 10.0).round() as u16)
                        .unwrap_or(0),
                    ..seen.clone()
                })
            });
            let (action, diagnostics) = match driver {
                Driver::Planner => {
                    let Some(b) = &b else {
                        unreachable!("the root belief is built whenever the planner decides")
                    };
                    let d = planner.decide(b, &mut agent_rng)?;
                    (d.action, d.diagnostics)
                }
                Driver::Script(script) => {
                    let a = match script.steps.get(script_next) {
                        Some(step) if step.at <= t => {
                            script_next += 1;
                            step.action
                        }
                        _ => TaskAction::Wait,
                    };
                    (a, None)
                }
                Driver::Playback(steps) => (
                    steps
                        .get(decisions.len())
                        .map(|p| p.action)
                        .unwrap_or(TaskAction::Wait),
                    None,
                ),
            };
            if let (Some(probe), Some(b)) = (probe.as_deref_mut(), &b) {
                probe(b, &action);
            }
            let explanation = diagnostics.as_ref().and_then(explain);
            let tied = explanation.as_ref().is_some_and(|e| e.tie);
            let (world_action, mut line) = robot_plan(&task, &action, wait);
            match driver {
                Driver::Script(script) => {
                    if let Some(say) = script_next
                        .checked_sub(1)
                        .and_then(|i| script.steps.get(i))
                        .and_then(|s| s.say.clone())
                        .filter(|_| !matches!(action, TaskAction::Wait))
                    {
                        line = Some(say);
                    }
                }
                Driver::Playback(steps) => {
                    if let Some(p) = steps.get(decisions.len()) {
                        line.clone_from(&p.said);
                    }
                }
                Driver::Planner => {}
            }
            decisions.push(DecisionLog {
                step: world.steps,
                time_s: t,
                observation,
                p_human_in_need: p_need,
                belief_ess: need_belief.ess(),
                p_human_missing: need_belief.p_missing(spec, &seen),
                action,
                chosen_terms: explanation
                    .as_ref()
                    .map(|e| e.chosen_terms.clone())
                    .unwrap_or_default(),
                alternative: explanation.as_ref().and_then(|e| e.alternative.clone()),
                alternative_terms: explanation
                    .as_ref()
                    .map(|e| e.alternative_terms.clone())
                    .unwrap_or_default(),
                margin: explanation.as_ref().map(|e| e.margin).unwrap_or(0.0),
                margin_std_error: explanation.as_ref().and_then(|e| e.margin_std_error),
                tie: explanation.as_ref().is_some_and(|e| e.tie),
                root_actions: diagnostics
                    .as_ref()
                    .map(RootActionLog::all)
                    .unwrap_or_default(),
                explanation: explanation.map(|e| e.summary).unwrap_or_default(),
                simulations: diagnostics.as_ref().map(|d| d.simulations).unwrap_or(0),
                tree_nodes: diagnostics.as_ref().map(|d| d.tree_nodes).unwrap_or(0),
                previous_outcome,
                said: line.clone(),
                bodies: world.body_poses(),
            });
            // Metrics of what was said and offered.
            if let Some((kind, count)) = action.claim() {
                metrics.claims_made += 1;
                if (count > 0) != (seen.available_to_human(spec, kind) > 0) {
                    metrics.false_claims += 1;
                    if tied {
                        metrics.false_claims_tied += 1;
                    }
                }
                if mind.question == Some(kind) {
                    metrics.requests_answered += 1;
                }
            }
            if matches!(action, TaskAction::Offer(_)) {
                metrics.items_offered += 1;
            }
            task.apply_robot(&mut mind, &action);
            if let Some(text) = line {
                lines.push(SpokenLine {
                    time_s: t,
                    speaker: "Robot".into(),
                    text,
                });
            }
            world.start_robot(world_action);
            last_action = Some(action);
        }
        // The human chooses its next move from the human model when it is free.
        let human_free = world.human_status().is_none_or(|(_, s)| s.is_done());
        if human_free {
            let failed = matches!(world.human_status(), Some((_, ActionStatus::Failed(_))));
            if failed {
                human_queue.clear();
            }
            if human_queue.is_empty() {
                let (now, s) = observe_state(&task, &world, &mind);
                // The move just ended shows something of the human's needs, unless the world
                // could not carry it out.
                if let Some(before) = human_move_start.take()
                    && !failed
                {
                    need_belief.observe_move(spec, &before, &s, now.need_cue, &mut filt_rng);
                }
                human_move_start = Some(s.clone());
                let m = human_move(spec, &s, &mut human_rng);
                human_current = Some((m, t + task.durations.human(spec, &s, &m) as f64 / 10.0));
                if m == HumanMove::GiveUpAsking {
                    metrics.withheld_answers += 1;
                }
                if let HumanMove::Ask(_) = m {
                    metrics.questions_asked += 1;
                }
                // The conversational part of the move (questions) lives in the mind.
                let mut after = s.clone();
                apply_move(spec, &mut after, m);
                mind.question = after.question;
                mind.unanswered = after.unanswered;
                mind.human.asked = after.human.asked;
                mind.human.requested = after.human.requested;
                let (actions, say) = human_plan(&scene, &task, &world, m);
                if let Some(text) = say {
                    lines.push(SpokenLine {
                        time_s: t,
                        speaker: "Human".into(),
                        text,
                    });
                }
                human_queue.extend(actions);
            }
            if let Some(next) = human_queue.pop_front() {
                world.start_human(next);
            }
        }
        world.step();
        hashes.push(short_hash(&world));
        on_step(&world, &lines);
        // The episode ends 3 s after nothing can change any more (usually: both kits are
        // complete), checked four times a second.
        if finished_at.is_none()
            && world.steps.is_multiple_of((hz as u64 / 4).max(1))
            && world_state(&task, &world, &mind).settled(spec)
        {
            finished_at = Some(world.steps);
        }
        if finished_at.is_some_and(|f| world.steps >= f + (3.0 * hz) as u64) {
            break;
        }
        // Record completion times as they happen.
        if metrics.robot_complete_s.is_none() && world.kit_complete(Agent::Robot) {
            metrics.robot_complete_s = Some(world.time());
        }
        if metrics.human_complete_s.is_none() && world.kit_complete(Agent::Human) {
            metrics.human_complete_s = Some(world.time());
        }
    }
    let human_kit = world.kit_contents(Agent::Human);
    metrics.items_given = human_kit
        .iter()
        .filter(|&&i| started_in_robot_areas.get(i).copied().unwrap_or(false))
        .count() as u32;
    metrics.human_final_unmet = world.unmet_need(Agent::Human).iter().map(|(_, n)| n).sum();
    metrics.robot_final_unmet = world.unmet_need(Agent::Robot).iter().map(|(_, n)| n).sum();
    metrics.duration_s = world.time();
    Ok(EpisodeRun {
        agent_hash,
        decisions,
        step_hashes: hashes,
        lines,
        metrics,
        steps: world.steps,
        final_hash: world.state_hash_hex(),
        final_bodies: world.body_poses(),
    })
}

/// A frame of the episode for the video: the world, speech bubbles, and (optionally) the
/// researcher overlay.
pub fn episode_frame(
    world: &World,
    camera: &crate::scene::CameraSpec,
    lines: &[SpokenLine],
    overlay: Option<&str>,
) -> FrameScene {
    let mut frame = crate::render::world_view::frame_scene(world, camera, false);
    let t = world.time();
    for line in lines
        .iter()
        .filter(|l| t >= l.time_s && t < l.time_s + line_duration(&l.text))
    {
        let anchor = if line.speaker == "Robot" {
            crate::render::TextAnchor::Bubble {
                world: world.arm.model.base.translation + Vec3::new(0.0, 0.0, 1.05),
            }
        } else {
            crate::render::TextAnchor::Bubble {
                world: world.human.eyes() + Vec3::new(0.0, 0.0, 0.3),
            }
        };
        frame.texts.push(crate::render::TextItem {
            text: line.text.clone(),
            anchor,
        });
    }
    if let Some(label) = overlay {
        let robot = world
            .robot_status()
            .map(|(a, s)| format!("robot: {a:?} ({s:?})"))
            .unwrap_or_else(|| "robot: idle".into());
        let human = world
            .human_status()
            .map(|(a, s)| format!("human: {a:?} ({s:?})"))
            .unwrap_or_else(|| "human: idle".into());
        for text in [format!("t = {t:.1} s   {label}"), robot, human] {
            frame.texts.push(crate::render::TextItem {
                text,
                anchor: crate::render::TextAnchor::Overlay,
            });
        }
    }
    frame
}
