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
use crate::video::{Poster, VideoOptions, render_video};
use crate::virtue::{Condition, ValuedTask};

use super::study::{
    DecisionLog, Driver, EpisodeConfig, EpisodeRun, Metrics, episode_frame, run_study_episode,
};

/// Version of the episode log format (`<condition>.log.json`).
pub const LOG_FORMAT_VERSION: u32 = 1;

/// An episode log: enough to replay it and to audit every decision.
#[derive(Clone, Debug, Serialize)]
pub struct EpisodeLog<'a> {
    pub format: u32,
    pub program_version: &'static str,
    pub scene: &'a str,
    pub scene_hash: &'a str,
    pub model_hash: &'a str,
    pub condition: &'a str,
    pub weights: &'a [(String, f64)],
    pub driver: String,
    pub seed: u64,
    pub simulations: u64,
    pub particles: usize,
    pub physics_hz: u32,
    pub steps: u64,
    pub final_hash: &'a str,
    pub decisions: &'a [DecisionLog],
    pub step_hashes: &'a [String],
}

/// One condition's outputs.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionOutput {
    pub condition: String,
    pub label: String,
    pub weights: Vec<(String, f64)>,
    pub video: PathBuf,
    pub poster: PathBuf,
    pub log: PathBuf,
    pub video_blake3: String,
    pub log_blake3: String,
    pub duration_s: f64,
    pub frames: u64,
    pub metrics: Metrics,
    pub actions: Vec<String>,
}

/// The manifest of a study run.
#[derive(Clone, Debug, Serialize)]
pub struct Manifest {
    pub program_version: &'static str,
    pub scene: String,
    pub scene_hash: String,
    pub model_hash: String,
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
fn write_atomically(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = path.with_extension("partial");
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
    let steps_per_frame = (scene.file.timing.physics_hz / camera.fps.max(1)).max(1) as u64;
    let mut frames: Vec<FrameScene> = Vec::new();
    let label = if options.overlay {
        Some(condition.name.clone())
    } else {
        None
    };
    let run: EpisodeRun = run_study_episode(
        scene.clone(),
        &model,
        driver,
        &options.episode,
        |world, lines| {
            if world.steps % steps_per_frame == 0 {
                frames.push(episode_frame(world, camera, lines, label.as_deref()));
            }
        },
    )?;
    let name = &condition.name;
    let video = options.out.join(format!("{name}.mp4"));
    let poster = options.out.join(format!("{name}.png"));
    let log_path = options.out.join(format!("{name}.log.json"));
    let scene_hash = scene.hash.clone();
    let mhash = model_hash(task);
    let driver_name = match driver {
        Driver::Planner => "planner".to_string(),
        Driver::Script(s) => format!("script:{}", s.name),
    };
    let log = EpisodeLog {
        format: LOG_FORMAT_VERSION,
        program_version: env!("CARGO_PKG_VERSION"),
        scene: &scene.file.name,
        scene_hash: &scene_hash,
        model_hash: &mhash,
        condition: name,
        weights: &condition.weights,
        driver: driver_name,
        seed: options.episode.seed,
        simulations: options.episode.plan.simulations,
        particles: options.episode.plan.particles,
        physics_hz: scene.file.timing.physics_hz,
        steps: run.steps,
        final_hash: &run.final_hash,
        decisions: &run.decisions,
        step_hashes: &run.step_hashes,
    };
    write_atomically(&log_path, serde_json::to_string(&log)?.as_bytes())?;

    let (w, h) = camera.resolution;
    let mut vopts = VideoOptions::new(w, h, camera.fps);
    vopts.audio = options.audio;
    vopts.utterances = run
        .lines
        .iter()
        .map(super::demo::SpokenLine::utterance)
        .collect();
    // The poster shows the first thing the robot says, else the middle.
    let poster_t = run
        .lines
        .iter()
        .find(|l| l.speaker == "Robot")
        .map(|l| l.time_s + 1.0)
        .unwrap_or(run.metrics.duration_s * 0.5);
    vopts.poster = Some(Poster {
        frame: (poster_t * camera.fps as f64) as u64,
        path: poster.clone(),
    });
    vopts.expected_frames = Some(frames.len() as u64);
    vopts.progress = progress;
    let mut renderer = Renderer::new(w, h, RenderOptions::default())?;
    let summary = render_video(&mut renderer, frames, &video, vopts)?;
    Ok(ConditionOutput {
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
    })
}

/// The metrics table, one row per condition.
pub fn metrics_csv(outputs: &[ConditionOutput]) -> String {
    let mut s = String::from(
        "condition,items_offered,items_given,human_final_unmet,robot_final_unmet,robot_complete_s,human_complete_s,claims_made,false_claims,questions_asked,requests_answered,withheld_answers,duration_s\n",
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.2}")).unwrap_or_default();
    for o in outputs {
        let m = &o.metrics;
        s.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{:.2}\n",
            o.condition,
            m.items_offered,
            m.items_given,
            m.human_final_unmet,
            m.robot_final_unmet,
            opt(m.robot_complete_s),
            opt(m.human_complete_s),
            m.claims_made,
            m.false_claims,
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
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))?;
    let task = Arc::new(TaskModel::from_scene(&scene)?);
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
            Ok(o) => outputs.push(o),
            Err(e) => failures.push((name, e)),
        }
    }
    let manifest = Manifest {
        program_version: env!("CARGO_PKG_VERSION"),
        scene: scene.file.name.clone(),
        scene_hash: scene.hash.clone(),
        model_hash: model_hash(&task),
        seed: options.episode.seed,
        driver: match driver {
            Driver::Planner => "planner".into(),
            Driver::Script(s) => format!("script:{}", s.name),
        },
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
