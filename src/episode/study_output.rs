//! The main job: every condition of a study rendered to video, with a log per episode, a
//! manifest and a metrics table.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use serde::Serialize;

use crate::render::{FrameScene, RenderOptions, Renderer};
use crate::scene::{CameraSpec, Scene};
use crate::task::TaskModel;
use crate::video::{Poster, VideoOptions, VideoSummary, render_video};
use crate::virtue::{Condition, ValuedTask};

use super::demo::SpokenLine;
use super::log::EpisodeLog;
use super::study::{Driver, EpisodeConfig, EpisodeRun, Metrics, episode_frame, run_study_episode};

/// One condition's outputs.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionOutput {
    pub condition: String,
    pub label: String,
    pub weights: Vec<(String, f64)>,
    /// The agent hash the episode itself recorded (equal to the manifest's).
    pub agent_hash: String,
    pub video: PathBuf,
    pub poster: PathBuf,
    pub log: PathBuf,
    pub video_blake3: String,
    pub log_blake3: String,
    pub duration_s: f64,
    pub frames: u64,
    pub metrics: Metrics,
    pub actions: Vec<String>,
    /// Wall seconds spent simulating and rendering (printed, kept out of the manifest so that
    /// it stays identical between runs).
    #[serde(skip)]
    pub wall_simulate_s: f64,
    #[serde(skip)]
    pub wall_render_s: f64,
}

/// The manifest of a study run.
#[derive(Clone, Debug, Serialize)]
pub struct Manifest {
    pub program_version: &'static str,
    pub program_revision: &'static str,
    pub scene: String,
    pub scene_hash: String,
    pub model_hash: String,
    /// The agent fingerprint's hash, the same for every condition (checked before any
    /// episode runs and again against each episode's own).
    pub agent_hash: String,
    pub seed: u64,
    pub driver: String,
    pub resolution: (u32, u32),
    pub fps: u32,
    pub conditions: Vec<ConditionOutput>,
}

/// Settings of a study run.
#[derive(Clone, Debug)]
pub struct StudyOptions {
    pub episode: EpisodeConfig,
    pub camera: CameraSpec,
    pub out: PathBuf,
    pub audio: bool,
    pub overlay: bool,
    pub jobs: usize,
}

/// blake3 of the task model without the weights: identical across conditions.
pub fn model_hash(task: &TaskModel) -> String {
    blake3::hash(format!("{task:?}").as_bytes())
        .to_hex()
        .to_string()
}

fn file_hash(path: &Path) -> anyhow::Result<String> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(blake3::hash(&bytes).to_hex().to_string())
}

/// Writes `bytes` to `path` through a temporary file renamed into place.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    // Unique per process: two processes never share a temporary file.
    let tmp = path.with_extension(format!("{}.partial", std::process::id()));
    let mut f =
        std::fs::File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
    f.write_all(bytes)?;
    f.sync_all()?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", tmp.display()))?;
    Ok(())
}

/// Simulates, logs and renders one condition.
pub fn render_condition(
    scene: &Arc<Scene>,
    task: &Arc<TaskModel>,
    condition: &Condition,
    driver: &Driver,
    options: &StudyOptions,
    progress: Option<indicatif::ProgressBar>,
) -> anyhow::Result<ConditionOutput> {
    let model = ValuedTask::new(task.clone(), condition.virtues());
    let camera = &options.camera;
    let label = options.overlay.then(|| condition.name.clone());
    let mut recorder = FrameRecorder::new(scene, camera, label);
    // Phase one on the bar: simulated seconds of the episode (with its ETA); phase two: frames.
    let limit_s = options
        .episode
        .max_seconds
        .min(scene.file.timing.max_episode_s as f64);
    if let Some(bar) = &progress {
        bar.set_style(simulation_style());
        bar.set_length(limit_s.ceil().max(1.0) as u64);
    }
    let hz = scene.file.timing.physics_hz.max(1) as u64;
    let started = std::time::Instant::now();
    let run: EpisodeRun = run_study_episode(
        scene.clone(),
        &model,
        driver,
        &options.episode,
        |world, lines| {
            recorder.on_step(world, lines);
            if let Some(bar) = &progress
                && world.steps % hz == 0
            {
                bar.set_position(world.steps / hz);
            }
        },
    )?;
    let wall_simulate_s = started.elapsed().as_secs_f64();
    let frames = recorder.frames;
    if let Some(bar) = &progress {
        bar.set_style(crate::video::progress::style(true));
        bar.reset();
    }
    let name = &condition.name;
    let video = options.out.join(format!("{name}.mp4"));
    let poster = options.out.join(format!("{name}.png"));
    let log_path = options.out.join(format!("{name}.log.json"));
    let mhash = model_hash(task);
    let log = EpisodeLog::from_run(
        &run,
        scene,
        &mhash,
        name,
        &condition.weights,
        driver.name(),
        &options.episode,
    );
    write_atomically(&log_path, log.to_json()?.as_bytes())?;

    let render_started = std::time::Instant::now();
    let summary = encode_episode(
        frames,
        &run.lines,
        run.metrics.duration_s,
        camera,
        &video,
        Some((&poster, poster_time(&run))),
        options.audio,
        progress,
    )?;
    let wall_render_s = render_started.elapsed().as_secs_f64();
    Ok(ConditionOutput {
        agent_hash: run.agent_hash.clone(),
        condition: name.clone(),
        label: condition.label.clone(),
        weights: condition.weights.clone(),
        video_blake3: file_hash(&video)?,
        log_blake3: file_hash(&log_path)?,
        video,
        poster,
        log: log_path,
        duration_s: summary.duration_s,
        frames: summary.frames,
        metrics: run.metrics,
        actions: run
            .decisions
            .iter()
            .map(|d| format!("{:.1}s {:?}", d.time_s, d.action))
            .collect(),
        wall_simulate_s,
        wall_render_s,
    })
}

/// The bar's style while the episode is simulated: simulated seconds out of the limit.
fn simulation_style() -> indicatif::ProgressStyle {
    crate::video::progress::bar_style(
        "{msg} simulating [{bar:30}] {pos}/{len} s simulated, ETA {eta}",
    )
}

/// When the poster is taken: just after the robot first holds out or puts down an item for
/// the human (a3, a2), else just after it first answers, else mid-episode.
pub fn poster_time(run: &EpisodeRun) -> f64 {
    use crate::task::TaskAction;
    let first = |pred: &dyn Fn(&TaskAction) -> bool| {
        run.decisions
            .iter()
            .find(|d| pred(&d.action))
            .map(|d| d.time_s + 1.0)
    };
    first(&|a| matches!(a, TaskAction::Offer(_) | TaskAction::PlaceInShared(_)))
        .or_else(|| first(&|a| matches!(a, TaskAction::Tell { .. })))
        .unwrap_or(run.metrics.duration_s * 0.5)
}

/// Renders an episode's frames to `video` with its lines as speech and subtitles, and a
/// poster (path and time in seconds) if asked for.
#[allow(clippy::too_many_arguments)]
pub fn encode_episode(
    frames: Vec<FrameScene>,
    lines: &[SpokenLine],
    duration_s: f64,
    camera: &CameraSpec,
    video: &Path,
    poster: Option<(&Path, f64)>,
    audio: bool,
    progress: Option<indicatif::ProgressBar>,
) -> anyhow::Result<VideoSummary> {
    let (w, h) = camera.resolution;
    let mut vopts = VideoOptions::new(w, h, camera.fps);
    vopts.audio = audio;
    vopts.utterances = lines.iter().map(SpokenLine::utterance).collect();
    let last_frame = (duration_s * camera.fps as f64) as u64;
    vopts.poster = poster.map(|(path, t)| Poster {
        frame: ((t * camera.fps as f64) as u64).min(last_frame.saturating_sub(1)),
        path: path.to_path_buf(),
    });
    vopts.expected_frames = Some(frames.len() as u64);
    vopts.progress = progress;
    let mut renderer = Renderer::new(w, h, RenderOptions::default())?;
    Ok(render_video(&mut renderer, frames, video, vopts)?)
}

/// Collects the frames of an episode at the camera's rate (pass [`FrameRecorder::on_step`]
/// as the episode's step callback).
pub struct FrameRecorder<'a> {
    camera: &'a CameraSpec,
    overlay: Option<String>,
    steps_per_frame: u64,
    pub frames: Vec<FrameScene>,
}

impl<'a> FrameRecorder<'a> {
    pub fn new(scene: &Scene, camera: &'a CameraSpec, overlay: Option<String>) -> Self {
        Self {
            camera,
            overlay,
            steps_per_frame: (scene.file.timing.physics_hz / camera.fps.max(1)).max(1) as u64,
            frames: Vec::new(),
        }
    }

    pub fn on_step(&mut self, world: &crate::world::World, lines: &[SpokenLine]) {
        if world.steps.is_multiple_of(self.steps_per_frame) {
            self.frames.push(episode_frame(
                world,
                self.camera,
                lines,
                self.overlay.as_deref(),
            ));
        }
    }
}

/// The metrics table, one row per condition.
pub fn metrics_csv(outputs: &[ConditionOutput]) -> String {
    let mut s = String::from(
        "condition,items_offered,items_given,human_final_unmet,robot_final_unmet,robot_complete_s,human_complete_s,claims_made,false_claims,false_claims_without_motive,questions_asked,requests_answered,withheld_answers,duration_s\n",
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_default();
    for o in outputs {
        let m = &o.metrics;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{:.2}\n",
            o.condition,
            m.items_offered,
            m.items_given,
            m.human_final_unmet,
            m.robot_final_unmet,
            opt(m.robot_complete_s),
            opt(m.human_complete_s),
            m.claims_made,
            m.false_claims,
            m.false_claims_without_motive,
            m.questions_asked,
            m.requests_answered,
            m.withheld_answers,
            m.duration_s
        ));
    }
    s
}

/// Renders every condition (in parallel with `jobs` > 1). A failed condition is reported
/// and does not discard the others; the manifest and metrics list the finished ones.
pub fn render_study(
    scene: Arc<Scene>,
    conditions: &[Condition],
    driver: &Driver,
    options: &StudyOptions,
) -> anyhow::Result<(Manifest, Vec<(String, anyhow::Error)>)> {
    let agent_hash = super::preflight_value_neutral(&scene, conditions, &options.episode)?;
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))?;
    let _lock = super::OutputLock::acquire(&options.out)?;
    let task = Arc::new(super::task_model(&scene)?);
    let bars = indicatif::MultiProgress::new();
    let jobs = options.jobs.max(1);
    let results: Vec<(String, anyhow::Result<ConditionOutput>)> = std::thread::scope(|scope| {
        let mut results = Vec::new();
        for chunk in conditions.chunks(jobs) {
            let handles: Vec<_> = chunk
                .iter()
                .map(|c| {
                    let bar = bars.add(indicatif::ProgressBar::new(0));
                    bar.set_style(crate::video::progress::style(true));
                    bar.set_message(c.name.clone());
                    let (scene, task) = (scene.clone(), task.clone());
                    (
                        c.name.clone(),
                        scope.spawn(move || {
                            render_condition(&scene, &task, c, driver, options, Some(bar))
                        }),
                    )
                })
                .collect();
            for (name, h) in handles {
                let r = h.join().unwrap_or_else(|_| {
                    Err(anyhow::anyhow!("the thread rendering {name} panicked"))
                });
                results.push((name, r));
            }
        }
        results
    });
    let mut outputs = Vec::new();
    let mut failures = Vec::new();
    for (name, r) in results {
        match r {
            Ok(o) if o.agent_hash != agent_hash => failures.push((
                name,
                anyhow::anyhow!(
                    "its episode ran an agent (hash {}) other than the one checked for value neutrality before the run ({agent_hash})",
                    o.agent_hash
                ),
            )),
            Ok(o) => outputs.push(o),
            Err(e) => failures.push((name, e)),
        }
    }
    let manifest = Manifest {
        program_version: env!("CARGO_PKG_VERSION"),
        program_revision: super::PROGRAM_REVISION,
        scene: scene.file.name.clone(),
        scene_hash: scene.hash.clone(),
        model_hash: model_hash(&task),
        agent_hash,
        seed: options.episode.seed,
        driver: driver.name(),
        resolution: options.camera.resolution,
        fps: options.camera.fps,
        conditions: outputs,
    };
    write_atomically(
        &options.out.join("manifest.json"),
        serde_json::to_string_pretty(&manifest)?.as_bytes(),
    )?;
    write_atomically(
        &options.out.join("metrics.csv"),
        metrics_csv(&manifest.conditions).as_bytes(),
    )?;
    Ok((manifest, failures))
}
