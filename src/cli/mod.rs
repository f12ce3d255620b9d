//! Command-line parsing and dispatch. Each subcommand lives in its own file and returns
//! `anyhow::Result`; errors are printed once, here.

mod analyze;
mod bench;
mod bench_pomdp;
mod check;
mod infer;
mod infer_round_trip;
mod preview;
mod render;
mod replay;
mod study;
mod study_simulate;
mod sweep;
mod validate;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code for invalid input files (scene, condition, script, log).
pub const EXIT_INVALID_INPUT: u8 = 2;

#[derive(Parser)]
#[command(
    name = "virtuesim",
    version,
    about = "Simulate and render the virtue-ethics HRI study (TCVE mapped onto a POMDP)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a scene file and print a summary (exit 2 with every problem found if it is invalid).
    Validate(validate::Args),
    /// Render the study's condition videos (with logs, manifest and metrics) into videos/<scene>/.
    Render(render::Args),
    /// Re-simulate a logged episode headless and check it step by step against the log.
    Replay(replay::Args),
    /// The manipulation check: many headless episodes per condition, effects tested.
    Check(check::Args),
    /// Dose–response: the check's episodes over a grid of weights (same seeds at every
    /// point), the smallest weight at which each intended effect holds; `--shard K/N` runs
    /// one part of it.
    Sweep(sweep::Args),
    /// Join the part files of a sharded sweep into the outputs of one unsharded run.
    Merge(sweep::MergeArgs),
    /// The virtue weights (and a rationality) that best explain the robot's actions in
    /// episode logs, with 95% intervals; `--round-trip` infers them back from fresh episodes.
    Infer(infer::Args),
    /// Render a still PNG of a scene's initial state from each of its cameras.
    Preview(preview::Args),
    /// Print speed figures (physics, ...); `--json` for one JSON object on stdout.
    Bench(bench::Args),
    /// The study's statistics from a responses file: exclusions, reliability, the
    /// within-subjects MANOVA (RQ1) and the confusion matrix of perceived conditions (RQ2).
    Analyze(analyze::Args),
    /// The participants' study: a study folder from a render, `--serve` to collect
    /// responses, `--simulate N` for simulated participants and a power analysis.
    Study(study::Args),
}

/// An invalid input (exit code 2), with its message.
pub fn invalid(e: impl std::fmt::Display) -> anyhow::Error {
    Reported {
        message: e.to_string(),
        code: EXIT_INVALID_INPUT,
    }
    .into()
}

/// The scene's camera `id` (its first when `None`) with the resolution overridden if given.
pub fn pick_camera(
    scene: &virtuesim::scene::Scene,
    id: Option<&str>,
    resolution: Option<(u32, u32)>,
) -> anyhow::Result<virtuesim::scene::CameraSpec> {
    let mut camera = match id {
        Some(id) => scene
            .file
            .cameras
            .iter()
            .find(|c| c.id == id)
            .cloned()
            .ok_or_else(|| {
                let ids: Vec<&str> = scene.file.cameras.iter().map(|c| c.id.as_str()).collect();
                invalid(format!(
                    "the scene has no camera `{id}`; its cameras: {}",
                    ids.join(", ")
                ))
            })?,
        None => scene
            .file
            .cameras
            .first()
            .cloned()
            .ok_or_else(|| invalid("the scene has no camera"))?,
    };
    if let Some(r) = resolution {
        camera.resolution = r;
    }
    Ok(camera)
}

/// An error that has already been reported in full, with the exit code to use.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Reported {
    pub message: String,
    pub code: u8,
}

pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Validate(args) => validate::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Render(args) => render::run(args),
        Command::Replay(args) => replay::run(args),
        Command::Check(args) => check::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => sweep::run_merge(args),
        Command::Infer(args) => infer::run(args),
        Command::Preview(args) => preview::run(args),
        Command::Analyze(args) => analyze::run(args),
        Command::Study(args) => study::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            if let Some(reported) = error.downcast_ref::<Reported>() {
                eprintln!("{}", reported.message);
                ExitCode::from(reported.code)
            } else {
                eprintln!("error: {error:#}");
                ExitCode::FAILURE
            }
        }
    }
}

/// Most planner simulations per decision accepted: a million already takes about 25 s per
/// decision on 2 cores (10,000, the default, about 0.25 s).
pub const MAX_SIMULATIONS: u64 = 1_000_000;

/// Refuses a `--sims` that is zero or beyond [`MAX_SIMULATIONS`] before anything runs.
pub fn check_simulations(sims: u64) -> anyhow::Result<()> {
    if sims == 0 || sims > MAX_SIMULATIONS {
        return Err(invalid(format!(
            "--sims {sims} is not between 1 and {MAX_SIMULATIONS} (the default is {})",
            virtuesim::episode::PlanConfig::default().simulations
        )));
    }
    Ok(())
}

/// Refuses a `--max-seconds` that is not a positive number of seconds or that exceeds the
/// scene's episode bound (which would cut it without a word).
pub fn check_episode_seconds(max: f64, scene: &virtuesim::scene::Scene) -> anyhow::Result<()> {
    let bound = scene.file.timing.max_episode_s as f64;
    if !(max.is_finite() && max > 0.0) {
        return Err(invalid(format!(
            "--max-seconds {max} is not a positive number of seconds (at most {bound} in this scene)"
        )));
    }
    if max > bound {
        return Err(invalid(format!(
            "--max-seconds {max} is longer than the scene's episodes last (timing.max_episode_s: {bound} in {}); give at most {bound}, or raise timing.max_episode_s in the scene",
            scene.path.display()
        )));
    }
    Ok(())
}

/// Refuses, before anything runs, an `--out` that exists and is not a folder, or that cannot
/// be written: the folder itself when it exists, else the nearest folder above it that
/// exists (where it would be created). A probe file is created and removed.
pub fn check_out_folder(out: Option<&std::path::Path>) -> anyhow::Result<()> {
    let Some(out) = out else {
        return Ok(());
    };
    if out.exists() && !out.is_dir() {
        return Err(invalid(format!(
            "--out {} is a file, not a folder; give a folder (it is created if missing)",
            out.display()
        )));
    }
    let absolute = std::path::absolute(out).unwrap_or_else(|_| out.to_path_buf());
    let Some(existing) = absolute.ancestors().find(|p| p.exists()) else {
        return Ok(());
    };
    if !existing.is_dir() {
        return Err(invalid(format!(
            "--out {}: {} is a file, so the folder cannot be created there",
            out.display(),
            existing.display()
        )));
    }
    let probe = existing.join(format!(".virtuesim-probe-{}", std::process::id()));
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(invalid(format!(
            "--out {}: cannot write in {} ({e}); give a folder you can write to",
            out.display(),
            existing.display()
        ))),
    }
}
