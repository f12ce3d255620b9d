//! `virtuesim study`: the participants' side of the paper's video study.
//!
//! - `virtuesim study [RENDER]` writes a self-contained study folder from a render
//!   (default `videos/toolkit` → `videos/toolkit/study`).
//! - `virtuesim study --serve [STUDY]` serves it on localhost and stores each completed
//!   participant in `STUDY/responses/responses.csv`.
//! - `virtuesim study --simulate N [STUDY]` writes simulated participants' responses and a
//!   power analysis to `STUDY/simulated/`.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use virtuesim::study::design::{DESIGN_FILE, StudyDesign};
use virtuesim::study::server::{StudyServer, responses_file};
use virtuesim::study::site::build_study;

use super::invalid;

#[derive(clap::Args)]
pub struct Args {
    /// The render folder to make a study from (default videos/toolkit); with --serve or
    /// --simulate, the study folder (default videos/toolkit/study).
    folder: Option<PathBuf>,
    /// The survey file shown after each video.
    #[arg(long, default_value = "assets/surveys/default.ron")]
    survey: PathBuf,
    /// The study folder to write (default: <RENDER>/study).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Serve the study folder over HTTP and collect responses.
    #[arg(long, conflicts_with_all = ["simulate", "out"])]
    serve: bool,
    /// Port for --serve (0: any free port, printed).
    #[arg(long, default_value_t = 8000)]
    port: u16,
    /// Address for --serve; 127.0.0.1 serves this machine only, 0.0.0.0 the network.
    #[arg(long, default_value = "127.0.0.1")]
    listen: String,
    /// Simulate N participants (then a power analysis unless --no-power).
    #[arg(long, value_name = "N", conflicts_with = "out")]
    simulate: Option<u32>,
    /// The simulated participants' perception model.
    #[arg(long, default_value = "assets/participants/default.ron")]
    participants: PathBuf,
    /// Seed of the simulated participants.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Skip the power analysis of --simulate.
    #[arg(long)]
    no_power: bool,
    /// Simulated studies per sample size in the power analysis.
    #[arg(long, default_value_t = 200)]
    power_reps: u32,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.serve {
        serve(&args)
    } else if let Some(n) = args.simulate {
        super::study_simulate::simulate(
            &study_folder(&args),
            n,
            &args.participants,
            args.seed,
            (!args.no_power).then_some(args.power_reps),
        )
    } else {
        build(&args)
    }
}

fn study_folder(args: &Args) -> PathBuf {
    args.folder
        .clone()
        .unwrap_or_else(|| PathBuf::from("videos/toolkit/study"))
}

/// The design of a study folder, or exit 2 saying how to make one.
pub fn load_design(folder: &Path) -> anyhow::Result<StudyDesign> {
    if !folder.join(DESIGN_FILE).is_file() {
        return Err(invalid(format!(
            "{} is not a study folder (no {DESIGN_FILE})\n    hint: make one with `virtuesim study <render folder>`",
            folder.display()
        )));
    }
    StudyDesign::load(folder).map_err(invalid)
}

fn build(args: &Args) -> anyhow::Result<()> {
    let render = args
        .folder
        .clone()
        .unwrap_or_else(|| PathBuf::from("videos/toolkit"));
    let out = args.out.clone().unwrap_or_else(|| render.join("study"));
    super::check_out_folder(Some(&out))?;
    let summary = build_study(&render, &args.survey, &out).map_err(invalid)?;
    let d = &summary.design;
    println!(
        "study folder {} ({} conditions, factors: {})",
        out.display(),
        d.conditions.len(),
        if d.factors.is_empty() {
            "none".into()
        } else {
            d.factors.join(", ")
        }
    );
    for c in &d.conditions {
        println!(
            "  {:<18} {:>6.1} s  {} captions  {}",
            c.condition,
            c.duration_s,
            c.captions.len(),
            c.video
        );
    }
    println!(
        "orders (balanced Latin square, participant p sees row (p − 1) mod {}):",
        d.orders.len()
    );
    for (r, row) in d.orders.iter().enumerate() {
        println!("  row {r}: {}", row.join(" → "));
    }
    if !d.videos_have_audio {
        eprintln!(
            "warning: the videos have no audio (rendered with --no-audio); a study normally plays the speech"
        );
    }
    println!(
        "{} statements per video ({} constructs + an attention check). Open {}/index.html, or run `virtuesim study --serve {}` to collect responses",
        d.survey.items.len(),
        d.survey.constructs.len(),
        out.display(),
        out.display()
    );
    Ok(())
}

fn serve(args: &Args) -> anyhow::Result<()> {
    let folder = study_folder(args);
    let design = load_design(&folder)?;
    let listener = TcpListener::bind((args.listen.as_str(), args.port)).map_err(|e| {
        invalid(format!(
            "cannot listen on {}:{}: {e}\n    hint: choose another --port (0 picks a free one)",
            args.listen, args.port
        ))
    })?;
    let addr = listener.local_addr()?;
    // Written, not printed: a reader that goes away (a test, a closed terminal) must not stop
    // the server.
    use std::io::Write;
    let mut stdout = std::io::stdout();
    let _ = writeln!(stdout, "serving {} on http://{addr}/", folder.display());
    let _ = writeln!(
        stdout,
        "responses are stored in {}; stop with Ctrl-C (nothing acknowledged is lost)",
        responses_file(&folder).display()
    );
    let _ = stdout.flush();
    Arc::new(StudyServer::new(&folder, design)).run(listener);
    Ok(())
}
