//! The scripted demo episode: the default routine simulated, its speech timed, then rendered.
//!
//! Rendering needs the whole speech schedule before the first frame (the audio and subtitle
//! tracks are muxed when the video is finished), so the episode is simulated twice: once
//! headless to collect the timeline, once to render. Both runs are bit-identical because the
//! world is deterministic; the second asserts it by comparing the final state hash.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;

use crate::render::{FrameScene, RenderOptions, Renderer};
use crate::scene::{CameraSpec, Scene};
use crate::video::{Poster, Utterance, VideoOptions, VideoSummary, render_video};
use crate::world::{ActionStatus, DemoDriver, HumanAction, RobotAction, World};

/// A line said in an episode: when it starts, who says it, what, and how long it holds the
/// floor (its audio or its reading time, whichever is longer: the caption shows that long).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpokenLine {
    pub time_s: f64,
    pub speaker: String,
    pub text: String,
    pub duration_s: f64,
}

/// The speaker name of the robot's lines (any other speaker is the human).
pub const ROBOT_SPEAKER: &str = "Robot";

impl SpokenLine {
    /// The voice of `speaker` in `scene`.
    pub fn voice_of<'a>(scene: &'a Scene, speaker: &str) -> &'a crate::scene::VoiceSpec {
        if speaker == ROBOT_SPEAKER {
            &scene.file.robot.voice
        } else {
            &scene.file.human.voice
        }
    }

    /// Whether the line is on screen at time `t`.
    pub fn shown_at(&self, t: f64) -> bool {
        t >= self.time_s && t < self.time_s + self.duration_s
    }

    /// The line as the video writer's utterance (synthesised, muxed and subtitled).
    pub fn utterance(&self, scene: &Scene) -> Utterance {
        Utterance {
            start_s: self.time_s,
            text: self.text.clone(),
            speaker: self.speaker.clone(),
            voice: Self::voice_of(scene, &self.speaker).clone(),
            caption_s: self.duration_s,
        }
    }
}

/// What happens when, found by simulating the demo headless.
#[derive(Clone, Debug, PartialEq)]
pub struct DemoTimeline {
    pub lines: Vec<SpokenLine>,
    /// Steps until the routine finished (or the scene's maximum length).
    pub steps: u64,
    pub final_hash: String,
}

/// Runs the demo without rendering, calling `on_step` after every physics step.
fn run_demo(
    scene: &Arc<Scene>,
    max_seconds: f64,
    mut on_step: impl FnMut(&World, &[SpokenLine]),
) -> anyhow::Result<DemoTimeline> {
    let mut world = World::new(scene.clone())?;
    let mut driver = DemoDriver::for_scene(scene);
    let hz = scene.file.timing.physics_hz as f64;
    let limit = (max_seconds.min(scene.file.timing.max_episode_s as f64) * hz).ceil() as u64;
    let mut lines: Vec<SpokenLine> = Vec::new();
    let mut last_robot: Option<RobotAction> = None;
    let mut human_done = false;
    let mut finished_at = None;
    while world.steps < limit {
        driver.drive(&mut world);
        // Speech is part of the script: what the robot says when it starts an action.
        let robot = world.robot_status().map(|(a, _)| a.clone());
        if robot != last_robot {
            if let Some(action) = &robot {
                if let Some(text) = robot_line(scene, action) {
                    let voice = &scene.file.robot.voice;
                    lines.push(SpokenLine {
                        time_s: world.time(),
                        speaker: ROBOT_SPEAKER.into(),
                        duration_s: crate::video::line_slot_seconds(voice, &text)?,
                        text,
                    });
                }
            }
            last_robot = robot;
        }
        let thanks = matches!(
            world.human_status(),
            Some((HumanAction::TakeFromRobot, ActionStatus::Succeeded))
        );
        if thanks && !human_done {
            let text = "Thank you!";
            lines.push(SpokenLine {
                time_s: world.time(),
                speaker: "Human".into(),
                duration_s: crate::video::line_slot_seconds(&scene.file.human.voice, text)?,
                text: text.into(),
            });
            human_done = true;
        }
        world.step();
        on_step(&world, &lines);
        if finished_at.is_none() && driver.finished(&world) {
            finished_at = Some(world.steps);
        }
        // Keep two seconds after the routine so the last placement settles on screen.
        if finished_at.is_some_and(|f| world.steps >= f + (2.0 * hz) as u64) {
            break;
        }
    }
    Ok(DemoTimeline {
        lines,
        steps: world.steps,
        final_hash: world.state_hash_hex(),
    })
}

fn robot_line(scene: &Scene, action: &RobotAction) -> Option<String> {
    let name = |item: usize| {
        scene
            .file
            .items
            .get(item)
            .and_then(|i| scene.kind(&i.kind))
            .map(|k| k.name.clone())
            .unwrap_or_default()
    };
    match action {
        RobotAction::Offer { item } => Some(format!(
            "I have a {} I don't need. Here, take it.",
            name(*item)
        )),
        RobotAction::GestureRequest => Some("Could you pass me a bolt, please?".into()),
        _ => None,
    }
}

/// Simulates the demo headless and returns its timeline.
pub fn simulate_demo(scene: &Arc<Scene>, max_seconds: f64) -> anyhow::Result<DemoTimeline> {
    run_demo(scene, max_seconds, |_, _| {})
}

/// Where the demo's files went.
#[derive(Clone, Debug)]
pub struct DemoOutput {
    pub video: PathBuf,
    pub poster: PathBuf,
    pub summary: VideoSummary,
    pub timeline: DemoTimeline,
}

/// Renders the scripted demo of `scene` from `camera` into `out_dir/demo.mp4` (+ poster).
pub fn render_demo(
    scene: Arc<Scene>,
    camera: &CameraSpec,
    out_dir: &Path,
    max_seconds: f64,
    audio: bool,
    overlay: bool,
    progress: Option<indicatif::ProgressBar>,
) -> anyhow::Result<DemoOutput> {
    let timeline = simulate_demo(&scene, max_seconds)?;
    let (width, height) = camera.resolution;
    let fps = camera.fps;
    let hz = scene.file.timing.physics_hz;
    let steps_per_frame = (hz / fps.max(1)).max(1) as u64;
    std::fs::create_dir_all(out_dir)
        .with_context(|| format!("cannot create {}", out_dir.display()))?;
    let video = out_dir.join("demo.mp4");
    let poster = out_dir.join("demo.png");
    let frames = timeline.steps / steps_per_frame;
    let mut options = VideoOptions::new(width, height, fps);
    options.audio = audio;
    options.utterances = timeline.lines.iter().map(|l| l.utterance(&scene)).collect();
    // The poster shows the hand-over if there is one, else the middle of the video.
    let poster_time = timeline
        .lines
        .first()
        .map(|l| l.time_s + 2.5)
        .unwrap_or(frames as f64 / fps as f64 * 0.5);
    options.poster = Some(Poster {
        frame: (poster_time * fps as f64) as u64,
        path: poster.clone(),
    });
    options.expected_frames = Some(frames);
    options.progress = progress;
    let mut renderer = Renderer::new(width, height, RenderOptions::default())?;

    // Second, rendering pass: collect one FrameScene per video frame as the world steps.
    let mut scenes: Vec<FrameScene> = Vec::with_capacity(frames as usize);
    let lines = timeline.lines.clone();
    let replayed = run_demo(&scene, max_seconds, |world, _| {
        if world.steps % steps_per_frame == 0 {
            let label = overlay.then_some("scripted demo");
            let frame = super::study::episode_frame(world, camera, &lines, label);
            scenes.push(frame);
        }
    })?;
    anyhow::ensure!(
        replayed.final_hash == timeline.final_hash,
        "the demo did not replay identically (world state {} vs {})",
        replayed.final_hash,
        timeline.final_hash
    );
    let summary = render_video(&mut renderer, scenes, &video, options)?;
    Ok(DemoOutput {
        video,
        poster,
        summary,
        timeline,
    })
}
