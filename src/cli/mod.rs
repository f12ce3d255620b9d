//! Command-line parsing and dispatch. Each subcommand lives in its own file and returns
//! `anyhow::Result`; errors are printed once, here.

mod bench;
mod bench_pomdp;
mod check;
mod preview;
mod render;
mod replay;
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
    /// Render a still PNG of a scene's initial state from each of its cameras.
    Preview(preview::Args),
    /// Print speed figures (physics, ...); `--json` for one JSON object on stdout.
    Bench(bench::Args),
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
            .ok_or_else(|| invalid(format!("the scene has no camera `{id}`")))?,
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
        Command::Preview(args) => preview::run(args),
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
