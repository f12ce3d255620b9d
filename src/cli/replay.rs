//! `virtuesim replay LOG`: re-simulates a logged episode headless and compares every step's
//! world-state hash and every decision with the log. Exit 0 when identical, 1 with the first
//! divergence, 2 when the log or scene cannot be used or the replay cannot run. `--render OUT.mp4` re-renders the video
//! from the recorded decisions (no planning).

use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::episode::{
    DecisionStability, EpisodeLog, FrameRecorder, ReplayMode, ReplayReport, decision_stability,
    encode_episode, replay, stability_summary,
};

use super::render::parse_resolution;
use super::validate::load_scene;
use super::{Reported, invalid, pick_camera};

/// Exit code when a replay diverges from its log.
pub const EXIT_DIVERGED: u8 = 1;

#[derive(clap::Args)]
pub struct Args {
    /// The episode log (`<condition>.log.json` from `virtuesim render`).
    log: PathBuf,
    /// Let the planner decide again instead of taking the recorded actions (checks that the
    /// policy is unchanged too).
    #[arg(long)]
    replan: bool,
    /// The scene to replay in (default: the path recorded in the log).
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Re-render the episode to this MP4 from the recorded decisions (no planning).
    #[arg(long)]
    render: Option<PathBuf>,
    /// Camera id for --render (default: the scene's first).
    #[arg(long)]
    camera: Option<String>,
    /// Resolution for --render, e.g. 640x360.
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Leave speech audio out of --render.
    #[arg(long)]
    no_audio: bool,
    /// Decision stability: re-plan every logged decision with K other planner seeds, from the
    /// belief the planner had, and report how often the recorded action comes out again
    /// (decisions the log calls a tie reported apart). Does not compare hashes.
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u32).range(1..=1000))]
    stability: Option<u32>,
}

fn print_stability(log: &std::path::Path, rows: &[DecisionStability]) {
    println!("{}: decision stability", log.display());
    println!(
        "| # | t (s) | recorded action | tie in log | same action | re-plans that were ties |"
    );
    println!("|---:|---:|---|---|---:|---:|");
    for r in rows {
        println!(
            "| {} | {:.1} | {} | {} | {}/{} | {} |",
            r.index,
            r.time_s,
            r.recorded,
            if r.recorded_tie { "yes" } else { "no" },
            r.same,
            r.seeds,
            r.ties
        );
    }
    let (decided, n, all) = stability_summary(rows);
    println!(
        "stability: {:.1}% of re-plans chose the recorded action over {n} decisions that were not ties ({:.1}% over all {} decisions)",
        100.0 * decided,
        100.0 * all,
        rows.len()
    );
}

/// The scene a log is used in: `scene` if given, else the one the log records (which must
/// exist here; exit 2 with a hint if not).
pub fn scene_of_log(
    path: &std::path::Path,
    log: &EpisodeLog,
    scene: Option<&std::path::Path>,
) -> anyhow::Result<virtuesim::scene::Scene> {
    let scene_path = scene.map_or_else(|| log.scene_path.clone(), PathBuf::from);
    if !scene_path.exists() {
        return Err(invalid(format!(
            "{}: the log's scene {} does not exist here\n    hint: give the scene with --scene PATH",
            path.display(),
            scene_path.display()
        )));
    }
    load_scene(&scene_path)
}

/// A replay that could not run (a log that does not fit the scene, a planner or video
/// failure): exit 2, so that exit 1 always means "diverged".
fn cannot_replay(e: anyhow::Error) -> anyhow::Error {
    invalid(format!("error: cannot replay: {e:#}"))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let log = EpisodeLog::load(&args.log).map_err(invalid)?;
    let scene = Arc::new(scene_of_log(&args.log, &log, args.scene.as_deref())?);
    if args.replan && args.render.is_some() {
        return Err(invalid(
            "--render re-renders the recorded decisions; leave out --replan",
        ));
    }
    if let Some(k) = args.stability {
        if args.replan || args.render.is_some() {
            return Err(invalid(
                "--stability re-plans on its own; leave out --replan and --render",
            ));
        }
        let rows = decision_stability(&log, scene, k).map_err(cannot_replay)?;
        print_stability(&args.log, &rows);
        return Ok(());
    }
    let mode = if args.replan {
        ReplayMode::Replan
    } else {
        ReplayMode::Playback
    };
    let report: ReplayReport = match &args.render {
        None => {
            replay(&log, scene.clone(), mode, |_, _| {})
                .map_err(cannot_replay)?
                .0
        }
        Some(out) => {
            let camera = pick_camera(&scene, args.camera.as_deref(), args.resolution)?;
            let mut recorder = FrameRecorder::new(&scene, &camera, None)?;
            let (report, run) = replay(&log, scene.clone(), mode, |w, l| recorder.on_step(w, l))
                .map_err(cannot_replay)?;
            let summary = encode_episode(
                recorder.frames,
                run.lines.iter().map(|l| l.utterance(&scene)).collect(),
                run.metrics.duration_s,
                &camera,
                out,
                None,
                !args.no_audio,
                None,
            )
            .map_err(cannot_replay)?;
            eprintln!(
                "wrote {} ({} frames, {:.1} s)",
                summary.path.display(),
                summary.frames,
                summary.duration_s
            );
            report
        }
    };
    print!("{}: {report}", args.log.display());
    let _ = std::io::Write::flush(&mut std::io::stdout());
    if report.identical() {
        Ok(())
    } else {
        Err(Reported {
            message: "the replay diverged from the log (see above)".into(),
            code: EXIT_DIVERGED,
        }
        .into())
    }
}
