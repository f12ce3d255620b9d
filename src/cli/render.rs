//! `virtuesim render`: the main job. With no arguments it renders the four study conditions
//! of the default scene into videos/toolkit/ (one MP4 and poster per condition, a log per
//! episode, manifest.json and metrics.csv). `--script` takes the robot's actions from a
//! wizard-of-oz script; `--demo` renders the scripted demo routine instead.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use virtuesim::episode::{
    Driver, EpisodeConfig, PlanConfig, Script, StudyOptions, render_demo, render_study,
};
use virtuesim::virtue::{Condition, load_conditions};

use super::validate::load_scene;
use super::{check_episode_seconds, check_out_folder, check_simulations, invalid, pick_camera};

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
    /// Condition files, or folders of them (every .ron inside, by name). Not with --script,
    /// which renders one video named after the script.
    #[arg(long, num_args = 1.., default_value = "assets/conditions", conflicts_with = "script")]
    conditions: Vec<PathBuf>,
    /// Seed of the episode (the same for every condition).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder (default: videos/<scene name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Camera id from the scene (default: its first camera).
    #[arg(long)]
    camera: Option<String>,
    /// Override the camera's resolution, e.g. 640x360 (even numbers).
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Override the camera's frame rate (must divide the physics rate).
    #[arg(long)]
    fps: Option<u32>,
    /// Stop after this many simulated seconds.
    #[arg(long, default_value_t = 90.0)]
    max_seconds: f64,
    /// Draw the researcher overlay (time, condition, current action). Off for participants.
    #[arg(long)]
    overlay: bool,
    /// Leave speech audio out (subtitles stay).
    #[arg(long)]
    no_audio: bool,
    /// Conditions rendered in parallel.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Planner simulations per decision.
    #[arg(long, default_value_t = PlanConfig::default().simulations)]
    sims: u64,
    /// Wizard-of-oz: take the robot's actions from this timed script instead of the planner.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Render the scripted demo routine (no planner) instead of the study conditions.
    #[arg(long)]
    demo: bool,
}

/// Largest frame side accepted by `--resolution`.
const MAX_SIDE: u32 = 7680;

pub fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or("write the resolution as WIDTHxHEIGHT, e.g. 1280x720")?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("`{w}` is not a width in pixels"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("`{h}` is not a height in pixels"))?;
    if w > MAX_SIDE || h > MAX_SIDE {
        return Err(format!(
            "{w}x{h}: at most {MAX_SIDE} pixels a side (8K is 7680x4320)"
        ));
    }
    if w == 0 || h == 0 || w % 2 == 1 || h % 2 == 1 {
        return Err(format!(
            "{w}x{h}: width and height must be even and non-zero (H.264 yuv420p)"
        ));
    }
    Ok((w, h))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = Arc::new(load_scene(&args.scene)?);
    let mut camera = pick_camera(&scene, args.camera.as_deref(), args.resolution)?;
    if let Some(fps) = args.fps {
        let hz = scene.file.timing.physics_hz;
        if fps == 0 || hz % fps != 0 {
            let rates: Vec<String> = (1..=hz)
                .filter(|r| hz % r == 0 && (10..=120).contains(r))
                .map(|r| r.to_string())
                .collect();
            return Err(invalid(format!(
                "--fps {fps} must divide the physics rate ({hz} Hz); rates that do: {}",
                rates.join(", ")
            )));
        }
        camera.fps = fps;
    }
    check_episode_seconds(args.max_seconds, &scene)?;
    check_simulations(args.sims)?;
    check_out_folder(args.out.as_deref())?;
    if args.jobs == 0 {
        return Err(invalid("--jobs must be at least 1"));
    }
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("videos").join(&scene.file.name));
    let started = Instant::now();
    if args.demo {
        let output = render_demo(
            scene,
            &camera,
            &out,
            args.max_seconds,
            !args.no_audio,
            args.overlay,
            None,
        )?;
        eprintln!(
            "wrote {} and {}",
            output.video.display(),
            output.poster.display()
        );
        return Ok(());
    }
    let (driver, conditions) = match &args.script {
        // A scripted run is one video, named after the script: the operator decides, so the
        // conditions' weights would only have repeated the same episode under four names
        // (issue 14).
        Some(path) => {
            let task = virtuesim::episode::task_model(&scene)?;
            let script = Script::load(path, &scene, &task.spec).map_err(invalid)?;
            let condition = Condition::without_virtues(
                &script.name,
                "wizard-of-oz script (no planner)",
                &script.path,
            );
            (Driver::Script(script), vec![condition])
        }
        None => {
            let conditions = load_conditions(&args.conditions).map_err(invalid)?;
            if conditions.is_empty() {
                return Err(invalid(
                    "no condition files found (give --conditions FILE... or a folder of .ron files)",
                ));
            }
            (Driver::Planner, conditions)
        }
    };
    let options = StudyOptions {
        episode: EpisodeConfig {
            plan: PlanConfig {
                simulations: args.sims,
                ..PlanConfig::default()
            },
            seed: args.seed,
            max_seconds: args.max_seconds,
        },
        camera,
        out: out.clone(),
        audio: !args.no_audio,
        overlay: args.overlay,
        jobs: args.jobs,
    };
    let (manifest, failures) =
        render_study(scene, &conditions, &driver, &options).map_err(|e| {
            // Another run holds the folder: a refusal, like bad input.
            if e.downcast_ref::<virtuesim::episode::LockError>().is_some() {
                invalid(format!("{e:#}"))
            } else {
                e
            }
        })?;
    let wall = started.elapsed().as_secs_f64();
    if !failures.is_empty() {
        for (name, e) in &failures {
            eprintln!("error: condition {name} failed: {e:#}");
        }
        let total = failures.len() + manifest.conditions.len();
        anyhow::bail!(
            "{} of {total} conditions failed; {} was left as it was (a study folder holds one complete run, so the {} that finished were not kept: deterministic, they come out the same when rendered again)",
            failures.len(),
            out.display(),
            manifest.conditions.len()
        );
    }
    print_summary(&manifest, &out, wall);
    Ok(())
}

/// The per-condition table and the totals of a finished run.
fn print_summary(manifest: &virtuesim::episode::Manifest, out: &std::path::Path, wall: f64) {
    let video_total: f64 = manifest.conditions.iter().map(|c| c.duration_s).sum();
    println!(
        "| condition | video | longest still | smallest item | bubbles clipped / overlapping | human–arm overlap | frames | offered | given | human unmet | robot unmet | claims | false | withheld | simulate | render |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for c in &manifest.conditions {
        let m = &c.metrics;
        println!(
            "| {} | {:.1} s | {:.1} s at {:.1} s | {} | {} / {} frames | {} frames | {} | {} | {} | {} | {} | {} | {} | {} | {:.1} s | {:.1} s |",
            c.condition,
            c.duration_s,
            c.legibility.longest_still_s,
            c.legibility.longest_still_from_s,
            smallest_item(&c.legibility),
            c.legibility.frames_bubble_clipped,
            c.legibility.frames_bubble_overlapping,
            c.legibility.frames_interpenetrating,
            c.frames,
            m.items_offered,
            m.items_given,
            m.human_final_unmet,
            m.robot_final_unmet,
            m.claims_made,
            m.false_claims,
            m.withheld_answers,
            c.wall_simulate_s,
            c.wall_render_s
        );
    }
    let lengths: Vec<f64> = manifest.conditions.iter().map(|c| c.duration_s).collect();
    let (shortest, longest) = lengths
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        });
    if !lengths.is_empty() {
        println!(
            "video lengths: {shortest:.1} s to {longest:.1} s (spread {:.1} s)",
            longest - shortest
        );
    }
    for c in &manifest.conditions {
        for w in c.legibility.warnings() {
            eprintln!("warning: {}: {w}", c.condition);
        }
    }
    println!(
        "wrote {} videos, manifest.json and metrics.csv to {} (replacing the folder's previous run) in {:.0} s wall for {:.0} s of video ({:.2}x)",
        manifest.conditions.len(),
        out.display(),
        wall,
        video_total,
        wall / video_total.max(1e-9)
    );
}

/// "46 px (bolt_1 at 12.0 s)", or "-" when no item was measured.
fn smallest_item(l: &virtuesim::episode::legibility::Legibility) -> String {
    match l.smallest_item_px {
        Some(px) => format!(
            "{px:.0} px ({} at {:.1} s)",
            l.smallest_item, l.smallest_item_at_s
        ),
        None => "-".into(),
    }
}
