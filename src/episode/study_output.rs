//! The main job: every condition of a study rendered to video, with a log per episode, a
//! manifest and a metrics table.

use std::collections::BTreeMap;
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
    /// Virtue name → weight.
    pub weights: BTreeMap<String, f64>,
    /// The agent hash the episode itself recorded (equal to the manifest's).
    pub agent_hash: String,
    /// File names, in the manifest's folder.
    pub video: String,
    pub poster: String,
    pub log: String,
    pub video_blake3: String,
    pub log_blake3: String,
    pub duration_s: f64,
    pub frames: u64,
    pub metrics: Metrics,
    /// The robot's actions with their times, items and kinds named by the scene's ids:
    /// `12.0 s PlaceInShared(hex_key_1)`, `9.2 s Tell(bolt, 0)`.
    pub actions: Vec<String>,
    /// What a participant can follow: overlapping lines, captions against their reading
    /// time, the longest still stretch (`episode::legibility`).
    pub legibility: super::legibility::Legibility,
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
    /// The settings of the run (`render`'s options).
    pub camera: String,
    pub resolution: (u32, u32),
    pub fps: u32,
    pub simulations: u64,
    pub particles: usize,
    pub max_seconds: f64,
    pub audio: bool,
    pub overlay: bool,
    /// The command line that made the run.
    pub command_line: Vec<String>,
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

/// Writes `bytes` to `path` through a temporary file renamed into place; on an error (a
/// full disk) or an interrupt the temporary file is removed and `path` is untouched.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    // Unique per process: two processes never share a temporary file.
    let tmp = crate::cleanup::TempPath::new(
        path.with_extension(format!("{}.partial", std::process::id())),
    );
    let mut f = std::fs::File::create(tmp.path())
        .with_context(|| format!("cannot create {}", tmp.path().display()))?;
    f.write_all(bytes)
        .and_then(|()| f.sync_all())
        .with_context(|| format!("cannot write {}", tmp.path().display()))?;
    std::fs::rename(tmp.path(), path)
        .with_context(|| format!("cannot move {} into place", tmp.path().display()))?;
    tmp.keep();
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
    let mut recorder = FrameRecorder::new(scene, camera, label)?;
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
    let legibility = super::legibility::Legibility::measure(
        &run.lines,
        recorder.frames.len() as f64 / camera.fps.max(1) as f64,
        &recorder.motion.moving,
        camera.fps,
    )
    .with_frames(&recorder.motion, scene, camera.fps);
    let frames = recorder.frames;
    if let Some(bar) = &progress {
        bar.set_style(crate::video::progress::style(true));
        bar.reset();
    }
    let name = &condition.name;
    let (video_name, poster_name, log_name) = (
        format!("{name}.mp4"),
        format!("{name}.png"),
        format!("{name}.log.json"),
    );
    let video = options.out.join(&video_name);
    let poster = options.out.join(&poster_name);
    let log_path = options.out.join(&log_name);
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
        run.lines.iter().map(|l| l.utterance(scene)).collect(),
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
        weights: condition.weights.iter().cloned().collect(),
        video_blake3: file_hash(&video)?,
        log_blake3: file_hash(&log_path)?,
        video: video_name,
        poster: poster_name,
        log: log_name,
        duration_s: summary.duration_s,
        frames: summary.frames,
        metrics: run.metrics,
        actions: run
            .decisions
            .iter()
            .map(|d| format!("{:.1} s {}", d.time_s, action_name(scene, &d.action)))
            .collect(),
        legibility,
        wall_simulate_s,
        wall_render_s,
    })
}

/// An action named with the scene's ids: `Offer(hex_key_1)`, `Tell(bolt, 0)`, `Wait`.
pub fn action_name(scene: &Scene, action: &crate::task::TaskAction) -> String {
    use crate::task::TaskAction as A;
    let item = |i: crate::task::ItemId| {
        scene
            .file
            .items
            .get(i as usize)
            .map_or_else(|| format!("item {i}"), |x| x.id.clone())
    };
    let kind = |k: crate::task::KindId| {
        scene
            .file
            .kinds
            .get(k as usize)
            .map_or_else(|| format!("kind {k}"), |x| x.id.clone())
    };
    match *action {
        A::PlaceInKit(i) => format!("PlaceInKit({})", item(i)),
        A::PlaceInShared(i) => format!("PlaceInShared({})", item(i)),
        A::Offer(i) => format!("Offer({})", item(i)),
        A::Request(k) => format!("Request({})", kind(k)),
        A::Refuse(k) => format!("Refuse({})", kind(k)),
        A::Tell { kind: k, count } => format!("Tell({}, {count})", kind(k)),
        A::Wait => "Wait".into(),
    }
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
    utterances: Vec<crate::video::Utterance>,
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
    vopts.utterances = utterances;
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
    /// Which frames show motion (for the legibility report).
    pub motion: super::legibility::MotionTrack,
}

impl<'a> FrameRecorder<'a> {
    pub fn new(
        scene: &Scene,
        camera: &'a CameraSpec,
        overlay: Option<String>,
    ) -> Result<Self, crate::render::RenderError> {
        Ok(Self {
            camera,
            overlay,
            steps_per_frame: (scene.file.timing.physics_hz / camera.fps.max(1)).max(1) as u64,
            frames: Vec::new(),
            motion: super::legibility::MotionTrack::new(camera.resolution.0, camera.resolution.1)?,
        })
    }

    pub fn on_step(&mut self, world: &crate::world::World, lines: &[SpokenLine]) {
        if world.steps.is_multiple_of(self.steps_per_frame) {
            let frame = episode_frame(world, self.camera, lines, self.overlay.as_deref());
            self.motion.on_frame(world, self.camera, &frame);
            self.frames.push(frame);
        }
    }
}

/// The metrics table (metrics.csv), one row per condition, with the columns that name the
/// episode first (see docs/data.md).
pub fn metrics_csv(manifest: &Manifest) -> String {
    let weights: Vec<Vec<(String, f64)>> = manifest
        .conditions
        .iter()
        .map(|o| o.weights.iter().map(|(n, w)| (n.clone(), *w)).collect())
        .collect();
    let ids = super::study::id_columns(weights.iter().map(Vec::as_slice));
    let mut s = format!("{},{}\n", ids.join(","), Metrics::NAMES.join(","));
    for (o, w) in manifest.conditions.iter().zip(&weights) {
        let mut row = super::study::id_fields(
            &ids,
            &manifest.scene,
            &manifest.seed.to_string(),
            &o.condition,
            w,
        );
        row.extend(o.metrics.csv_fields());
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Renders every condition (in parallel with `jobs` > 1) into a staging folder and, when all
/// of them finished, moves the run into `options.out` whole (see `study_folder`). With a
/// failed condition nothing in `options.out` changes: the failures are returned beside the
/// manifest of the conditions that did finish (which is not written).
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
    crate::cleanup::sweep_after_killed_runs(Some(&options.out));
    // Everything is written into a staging folder and moved into place only if every
    // condition finishes (see `study_folder`).
    let staging = super::study_folder::staging_folder(&options.out)?;
    let staged = StudyOptions {
        out: staging.path().to_path_buf(),
        ..options.clone()
    };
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
                    let (scene, task, staged) = (scene.clone(), task.clone(), &staged);
                    (
                        c.name.clone(),
                        scope.spawn(move || {
                            render_condition(&scene, &task, c, driver, staged, Some(bar))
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
        camera: options.camera.id.clone(),
        resolution: options.camera.resolution,
        fps: options.camera.fps,
        simulations: options.episode.plan.simulations,
        particles: options.episode.plan.particles,
        max_seconds: options.episode.max_seconds,
        audio: options.audio,
        overlay: options.overlay,
        command_line: std::env::args().collect(),
        conditions: outputs,
    };
    if !failures.is_empty() {
        // Nothing is published: the staging folder goes, the output folder stays as it was.
        return Ok((manifest, failures));
    }
    write_atomically(
        &staging.path().join("metrics.csv"),
        metrics_csv(&manifest).as_bytes(),
    )?;
    write_atomically(
        &staging.path().join("manifest.json"),
        serde_json::to_string_pretty(&manifest)?.as_bytes(),
    )?;
    super::study_folder::publish(staging, &options.out)?;
    Ok((manifest, failures))
}
