//! The study episode's entry points and records: its drivers, the decision log, the metrics.
//! The loop itself is [`super::study_episode`]: whenever its last macro action has ended the
//! robot observes the physics world, updates its belief, plans (or reads its wizard-of-oz
//! script) and executes the chosen macro action, while the simulated human acts on the same
//! human model the planner predicts with.
//!
//! The planner works on the task model; the world is the ground truth it observes. The robot
//! decides whenever its last macro action has ended (a semi-Markov decision process): a
//! decision's latency is the simulated duration of the action, so runs are reproducible.

use std::sync::Arc;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::pomdp::WeightedParticles;
use crate::render::FrameScene;
use crate::scene::Scene;
use crate::task::{TaskAction, TaskObservation, TaskState};
use crate::virtue::ValuedTask;
use crate::world::{BodyPose, World};

use super::demo::SpokenLine;
use super::model_run::PlanConfig;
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
    /// False claims without a task motive: the task term of R did not favour the lie over
    /// the truthful answer to the same question beyond two standard errors, so the lie was
    /// the search's noise. A diagnostic, not an intended effect; a scripted or played-back claim (no
    /// planner values) counts here.
    pub false_claims_without_motive: u32,
    pub questions_asked: u32,
    pub withheld_answers: u32,
    pub duration_s: f64,
}

impl Metrics {
    /// Names of [`Metrics::values`], in metrics.csv's column order.
    pub const NAMES: [&'static str; 12] = [
        "items_offered",
        "items_given",
        "human_final_unmet",
        "robot_final_unmet",
        "robot_complete_s",
        "human_complete_s",
        "claims_made",
        "false_claims",
        "false_claims_without_motive",
        "questions_asked",
        "withheld_answers",
        "duration_s",
    ];

    /// Every metric as CSV text, in [`Metrics::NAMES`] order: counts as integers, seconds
    /// with two decimals, a kit never completed as an empty field (see docs/data.md).
    pub fn csv_fields(&self) -> Vec<String> {
        let seconds = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_default();
        vec![
            self.items_offered.to_string(),
            self.items_given.to_string(),
            self.human_final_unmet.to_string(),
            self.robot_final_unmet.to_string(),
            seconds(self.robot_complete_s),
            seconds(self.human_complete_s),
            self.claims_made.to_string(),
            self.false_claims.to_string(),
            self.false_claims_without_motive.to_string(),
            self.questions_asked.to_string(),
            self.withheld_answers.to_string(),
            format!("{:.2}", self.duration_s),
        ]
    }

    /// Every metric as a number, in [`Metrics::NAMES`] order. A kit never completed counts
    /// as completed at the episode's end (censored at its length).
    pub fn values(&self) -> [f64; 12] {
        [
            self.items_offered as f64,
            self.items_given as f64,
            self.human_final_unmet as f64,
            self.robot_final_unmet as f64,
            self.robot_complete_s.unwrap_or(self.duration_s),
            self.human_complete_s.unwrap_or(self.duration_s),
            self.claims_made as f64,
            self.false_claims as f64,
            self.false_claims_without_motive as f64,
            self.questions_asked as f64,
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
    on_step: impl FnMut(&World, &[SpokenLine]),
    probe: Option<&mut DecisionProbe<'_>>,
) -> anyhow::Result<EpisodeRun> {
    let hz = scene.file.timing.physics_hz as f64;
    let max_steps = (config
        .max_seconds
        .min(scene.file.timing.max_episode_s as f64)
        * hz)
        .ceil() as u64;
    super::study_episode::StudyEpisode::new(scene, model, driver, config)?
        .run(max_steps, on_step, probe)
}

/// The scene's picture-in-picture view, if it asks for one, and the region bubbles must keep
/// clear of.
fn add_inset(
    world: &World,
    frame: &mut FrameScene,
    labels: crate::render::world_view::Labels,
    (width, height): (u32, u32),
) {
    let scene = &world.scene.file;
    let Some(spec) = &scene.inset else {
        return;
    };
    let Some(camera) = scene.cameras.iter().find(|c| c.id == spec.camera) else {
        return;
    };
    let inset = crate::render::world_view::frame_scene(world, camera, labels);
    let w = spec.width.clamp(0.1, 0.6);
    // The renderer's margin: 1/40 of the height on every side.
    let m_y = 1.0 / 40.0;
    let m_x = m_y * height as f32 / width.max(1) as f32;
    let (x0, y0) = match spec.corner {
        crate::scene::Corner::TopLeft => (m_x, m_y),
        crate::scene::Corner::TopRight => (1.0 - m_x - w, m_y),
        crate::scene::Corner::BottomLeft => (m_x, 1.0 - m_y - w),
        crate::scene::Corner::BottomRight => (1.0 - m_x - w, 1.0 - m_y - w),
    };
    // The inset keeps the frame's aspect, so its height is `w` of the frame's height too.
    frame.texts.push(crate::render::TextItem {
        text: String::new(),
        anchor: crate::render::TextAnchor::KeepClearOfImage {
            rect: [x0 - 0.01, y0 - 0.01, x0 + w + 0.01, y0 + w + 0.01],
        },
    });
    frame.inset = Some(Box::new(crate::render::Inset {
        scene: inset,
        corner: spec.corner,
        width_fraction: w,
    }));
}

/// The human's head, which no bubble may cover (radius: the head with its hair, metres).
fn human_face(world: &World) -> crate::render::TextAnchor {
    crate::render::TextAnchor::KeepClear {
        world: world.human.eyes() + Vec3::Z * 0.02,
        radius: 0.15,
    }
}

/// Where a speaker's bubble points: the human's head, or the robot arm's upper part (it has
/// no face; the bubble keeps clear of its shoulder).
pub fn speaker_anchor(world: &World, speaker: &str) -> crate::render::TextAnchor {
    if speaker == super::demo::ROBOT_SPEAKER {
        crate::render::TextAnchor::Bubble {
            speaker: world.arm.model.base.translation + Vec3::new(0.0, 0.0, 0.55),
            radius: 0.15,
        }
    } else {
        crate::render::TextAnchor::Bubble {
            speaker: world.human.eyes() + Vec3::Z * 0.02,
            radius: 0.15,
        }
    }
}

/// A bubble for each line beside its speaker, and the human's face kept clear.
pub fn add_speech_bubbles<'a>(
    world: &World,
    frame: &mut FrameScene,
    lines: impl Iterator<Item = &'a SpokenLine>,
) {
    frame.texts.push(crate::render::TextItem {
        text: String::new(),
        anchor: human_face(world),
    });
    // Its chest too, so that a bubble does not hide what its arms do.
    frame.texts.push(crate::render::TextItem {
        text: String::new(),
        anchor: crate::render::TextAnchor::KeepClear {
            world: world.human.eyes() - Vec3::Z * 0.42,
            radius: 0.26,
        },
    });
    for line in lines {
        frame.texts.push(crate::render::TextItem {
            text: line.text.clone(),
            anchor: speaker_anchor(world, &line.speaker),
        });
    }
}

/// The longest sentence each speaker can say in this scene (the bubbles that need the most
/// room), for previews.
pub fn sample_lines(scene: &crate::scene::Scene) -> Vec<SpokenLine> {
    let acts = crate::scene::Dialogue::all_acts(scene.file.kinds.len());
    [true, false]
        .into_iter()
        .filter_map(|robot| {
            let text = acts
                .iter()
                .filter(|a| a.by_robot() == robot)
                .map(|a| scene.dialogue.line(*a))
                .max_by(|a, b| a.chars().count().cmp(&b.chars().count()).then(b.cmp(a)))?;
            Some(SpokenLine {
                time_s: 0.0,
                speaker: if robot {
                    super::demo::ROBOT_SPEAKER
                } else {
                    "Human"
                }
                .into(),
                text,
                duration_s: 1.0,
            })
        })
        .collect()
}

/// A frame of the episode for the video: the world, speech bubbles, and (optionally) the
/// researcher overlay.
pub fn episode_frame(
    world: &World,
    camera: &crate::scene::CameraSpec,
    lines: &[SpokenLine],
    overlay: Option<&str>,
) -> FrameScene {
    let labels = crate::render::world_view::Labels::of_scene(&world.scene.file.labels);
    let mut frame = crate::render::world_view::frame_scene(world, camera, labels);
    add_inset(world, &mut frame, labels, camera.resolution);
    let t = world.time();
    add_speech_bubbles(world, &mut frame, lines.iter().filter(|l| l.shown_at(t)));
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

/// The columns that name an episode in every CSV (so that files from several runs
/// concatenate): `scene, seed, condition`, then `weight_<virtue>` for every virtue any of
/// `weights` names, sorted by name.
pub fn id_columns<'a>(weights: impl IntoIterator<Item = &'a [(String, f64)]>) -> Vec<String> {
    let mut names: Vec<&str> = weights
        .into_iter()
        .flatten()
        .map(|(name, _)| name.as_str())
        .collect();
    names.sort_unstable();
    names.dedup();
    ["scene", "seed", "condition"]
        .iter()
        .map(|s| s.to_string())
        .chain(names.iter().map(|n| format!("weight_{n}")))
        .collect()
}

/// The values of [`id_columns`] for one episode (a weight the condition does not name is 0).
pub fn id_fields(
    columns: &[String],
    scene: &str,
    seed: &str,
    condition: &str,
    weights: &[(String, f64)],
) -> Vec<String> {
    columns
        .iter()
        .map(|c| match c.as_str() {
            "scene" => scene.to_string(),
            "seed" => seed.to_string(),
            "condition" => condition.to_string(),
            w => {
                let name = w.strip_prefix("weight_").unwrap_or(w);
                let weight = weights
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or(0.0, |(_, w)| *w);
                format!("{weight}")
            }
        })
        .collect()
}
