//! `virtuesim check`: the manipulation check. N headless episodes per condition (all cores),
//! per-condition means with 95% intervals, a test of each virtue's intended effects, and a
//! cross-validated confusion matrix of the conditions recovered from behaviour. Writes
//! check.csv, episodes.csv and check.png; exits 1 if an intended effect does not hold.

use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::check::{CheckOptions, run_check, write_confusion_plot, write_plot};
use virtuesim::episode::{PlanConfig, publish, staging_folder, write_atomically};
use virtuesim::virtue::load_conditions;

use super::validate::load_scene;
use super::{Reported, check_episode_seconds, check_out_folder, check_simulations, invalid};

/// Exit code when an intended effect does not hold.
pub const EXIT_EFFECT_MISSING: u8 = 1;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
    /// Condition files, or folders of them.
    #[arg(long, num_args = 1.., default_value = "assets/conditions")]
    conditions: Vec<PathBuf>,
    /// Episodes per condition.
    #[arg(long, default_value_t = 50)]
    seeds: u64,
    /// Seed of the first episode (then consecutive seeds).
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Output folder (default: videos/<scene name>/check/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads (default: every core).
    #[arg(long, default_value_t = 0)]
    jobs: usize,
    /// Planner simulations per decision (the videos' default).
    #[arg(long, default_value_t = PlanConfig::default().simulations)]
    sims: u64,
    /// Episode length limit in simulated seconds.
    #[arg(long, default_value_t = 90.0)]
    max_seconds: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = Arc::new(load_scene(&args.scene)?);
    let conditions = load_conditions(&args.conditions).map_err(invalid)?;
    if conditions.len() < 2 {
        return Err(invalid(format!(
            "the check compares conditions, and {} condition file{} found; give --conditions two or more files (or a folder of them)",
            conditions.len(),
            if conditions.len() == 1 {
                " was"
            } else {
                "s were"
            }
        )));
    }
    if args.seeds == 0 {
        return Err(invalid("--seeds must be at least 1"));
    }
    check_simulations(args.sims)?;
    check_episode_seconds(args.max_seconds, &scene)?;
    check_out_folder(args.out.as_deref())?;
    let out = args
        .out
        .unwrap_or_else(|| PathBuf::from("videos").join(&scene.file.name).join("check"));
    std::fs::create_dir_all(&out)
        .map_err(|e| invalid(format!("error: cannot create {}: {e}", out.display())))?;
    // One run per folder, and its three files replace the previous run's together.
    let _lock = virtuesim::episode::OutputLock::acquire(&out).map_err(invalid)?;
    virtuesim::cleanup::sweep_after_killed_runs(Some(&out));
    let options = CheckOptions {
        seeds: args.seeds,
        first_seed: args.first_seed,
        plan: PlanConfig {
            simulations: args.sims,
            ..PlanConfig::default()
        },
        max_seconds: args.max_seconds,
        threads: args.jobs,
    };
    let total = args.seeds * conditions.len() as u64;
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(virtuesim::video::progress::bar_style(
        "check [{bar:30}] {pos}/{len} episodes, {per_sec}, ETA {eta}",
    ));
    let tick = || bar.inc(1);
    // Exit 1 is kept for "an effect does not hold"; a check that cannot run exits 2.
    let report = run_check(scene.clone(), &conditions, &options, &tick)
        .map_err(|e| invalid(format!("error: the check could not run: {e:#}")))?;
    bar.finish_and_clear();

    println!(
        "## Metrics per condition (mean [95% CI], n = {} each)\n",
        args.seeds
    );
    println!("{}", report.metrics_table());
    println!(
        "## Intended effects (one-sided; seed-paired where conditions differ in one weight only)\n"
    );
    println!("{}", report.effects_table());
    println!("## Conditions recovered from behaviour\n");
    println!("{}", report.confusion_table());
    println!("## Targets of the default study (issue 12)\n");
    println!(
        "{}",
        virtuesim::check::targets_table(&virtuesim::check::study_targets(&report))
    );
    let write_all = || -> anyhow::Result<()> {
        let staging = staging_folder(&out)?;
        let dir = staging.path();
        write_atomically(&dir.join("check.csv"), report.summary_csv().as_bytes())?;
        write_atomically(&dir.join("episodes.csv"), report.episodes_csv().as_bytes())?;
        write_plot(&report, &dir.join("check.png"))?;
        write_confusion_plot(&report, &dir.join("confusion.png"))?;
        publish(staging, &out).map(|_| ())
    };
    write_all().map_err(|e| invalid(format!("error: {e:#}")))?;
    println!(
        "{} episodes in {:.1} s wall ({:.2} s per episode per core on {} threads); wrote check.csv, episodes.csv, check.png and confusion.png to {}",
        report.episodes.len(),
        report.wall_s,
        report.wall_s * rayon::current_num_threads() as f64 / report.episodes.len().max(1) as f64,
        if args.jobs == 0 {
            rayon::current_num_threads()
        } else {
            args.jobs
        },
        out.display()
    );
    if report.passed() {
        println!("PASS: every intended effect holds");
        Ok(())
    } else {
        let missing: Vec<String> = report
            .effects
            .iter()
            .filter(|e| e.test.is_some() && !e.holds)
            .map(|e| format!("{} on {}", e.virtue, e.metric))
            .collect();
        Err(Reported {
            message: if missing.is_empty() {
                "FAIL: no intended effect could be tested (each virtue needs conditions with it on and off, and enough episodes that differ for a test to reach p < 0.05: give more --seeds)".into()
            } else {
                format!("FAIL: intended effects that do not hold: {}", missing.join(", "))
            },
            code: EXIT_EFFECT_MISSING,
        }
        .into())
    }
}
