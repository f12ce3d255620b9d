//! `virtuesim sweep` (dose–response over a grid of weights, optionally one part of it with
//! `--shard K/N`) and `virtuesim merge` (the parts of a sharded sweep into its outputs).
//! Both write the same outputs from the same rows: sweep.csv, thresholds.csv and a plot per
//! intended effect and weight, through a staging folder.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use virtuesim::check::sweep::{
    Grid, MAX_SWEEP_EPISODES, SweepHeader, SweepPart, SweepRow, merge_parts, parse_shard,
    part_file_name, run_sweep, sweep_csv, thresholds, thresholds_csv, thresholds_table,
};
use virtuesim::check::{CheckOptions, write_dose_plot};
use virtuesim::episode::{PlanConfig, publish, staging_folder, write_atomically};
use virtuesim::virtue::virtue_by_name;

use super::validate::load_scene;
use super::{check_episode_seconds, check_out_folder, check_simulations, invalid};

#[derive(clap::Args)]
pub struct Args {
    /// The grid: `name=lo:hi:count[,name=lo:hi:count...]`, `count` evenly spaced weights from
    /// lo to hi inclusive per virtue, the grid their Cartesian product.
    #[arg(long)]
    weights: String,
    #[arg(long, default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
    /// Episodes per grid point (the same seeds at every point).
    #[arg(long, default_value_t = 20)]
    seeds: u64,
    /// Seed of the first episode (then consecutive seeds).
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Output folder (default: videos/<scene name>/sweep/).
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
    /// Run only part K of N (1-based) of the (grid point × seed) list and write
    /// part-K-of-N.json instead of the outputs; `virtuesim merge` joins the parts.
    #[arg(long)]
    shard: Option<String>,
}

#[derive(clap::Args)]
pub struct MergeArgs {
    /// The part files (part-K-of-N.json) of one sharded sweep, every K once.
    #[arg(required = true, num_args = 1..)]
    parts: Vec<PathBuf>,
    /// Output folder (default: the folder of the first part).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    // Everything is checked before anything runs or is written.
    let grid = Grid::parse(&args.weights).map_err(invalid)?;
    let shard = match &args.shard {
        Some(s) => parse_shard(s).map_err(invalid)?,
        None => (1, 1),
    };
    if args.seeds == 0 {
        return Err(invalid("--seeds must be at least 1"));
    }
    if (grid.len() as u64).saturating_mul(args.seeds) > MAX_SWEEP_EPISODES {
        return Err(invalid(format!(
            "the sweep has {} grid points × {} seeds, more than {MAX_SWEEP_EPISODES} episodes",
            grid.len(),
            args.seeds
        )));
    }
    check_simulations(args.sims)?;
    let scene = Arc::new(load_scene(&args.scene)?);
    check_episode_seconds(args.max_seconds, &scene)?;
    check_out_folder(args.out.as_deref())?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("videos").join(&scene.file.name).join("sweep"));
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
    let header = SweepHeader::new(&scene, &grid, &options, shard.1);
    std::fs::create_dir_all(&out)
        .map_err(|e| invalid(format!("error: cannot create {}: {e}", out.display())))?;
    let total = virtuesim::check::sweep::shard_jobs(&header.jobs(&grid), shard).len() as u64;
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(virtuesim::video::progress::bar_style(
        "sweep [{bar:30}] {pos}/{len} episodes, {per_sec}, ETA {eta}",
    ));
    let tick = || bar.inc(1);
    let started = std::time::Instant::now();
    let rows = run_sweep(scene.clone(), &grid, &options, shard, &tick).map_err(|e| {
        let rerun = match args.shard {
            Some(_) => format!(
                "\nrerun this part alone with:\n    {}",
                header.rerun_command(shard.0, &out.display().to_string())
            ),
            None => String::new(),
        };
        invalid(format!("error: the sweep could not run: {e:#}{rerun}"))
    })?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    if args.shard.is_some() {
        let part = SweepPart {
            header,
            shard: shard.0,
            rows,
        };
        let path = out.join(part_file_name(shard.0, shard.1));
        let json = serde_json::to_string_pretty(&part)?;
        write_atomically(&path, json.as_bytes()).map_err(|e| invalid(format!("error: {e:#}")))?;
        println!(
            "part {} of {}: {} episodes in {wall:.1} s wall; wrote {}",
            shard.0,
            shard.1,
            part.rows.len(),
            path.display()
        );
        return Ok(());
    }
    let mut whole = header;
    whole.shards = 1;
    write_outputs(&whole, &grid, &rows, &out)?;
    println!(
        "{} episodes ({} grid points × {} seeds) in {wall:.1} s wall; wrote sweep.csv, thresholds.csv and the plots to {}",
        rows.len(),
        grid.len(),
        args.seeds,
        out.display()
    );
    Ok(())
}

pub fn run_merge(args: MergeArgs) -> anyhow::Result<()> {
    let mut parts = Vec::new();
    for p in &args.parts {
        let name = p.display().to_string();
        let text = virtuesim::input::read_text(p, virtuesim::input::MAX_INPUT_BYTES)
            .map_err(|e| invalid(format!("error: cannot read the part file {name}: {e}")))?;
        let part: SweepPart = serde_json::from_str(&text).map_err(|e| {
            invalid(format!(
                "error: {name} is not a sweep part file (written by `virtuesim sweep --shard K/N`): {e}"
            ))
        })?;
        parts.push((name, part));
    }
    let out = match &args.out {
        Some(o) => o.clone(),
        None => args.parts[0]
            .parent()
            .map(Path::to_path_buf)
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    check_out_folder(Some(&out))?;
    let (header, grid, rows) = merge_parts(&parts, &out.display().to_string())
        .map_err(|e| invalid(format!("error: {e}")))?;
    std::fs::create_dir_all(&out)
        .map_err(|e| invalid(format!("error: cannot create {}: {e}", out.display())))?;
    write_outputs(&header, &grid, &rows, &out)?;
    println!(
        "merged {} parts: {} episodes ({} grid points × {} seeds); wrote sweep.csv, thresholds.csv and the plots to {}",
        parts.len(),
        rows.len(),
        grid.len(),
        header.seeds,
        out.display()
    );
    Ok(())
}

/// The file name of the plot of `metric` against `axis`.
pub fn plot_name(metric: &str, axis: &str) -> String {
    format!("{metric}_vs_{axis}.png")
}

/// sweep.csv, thresholds.csv and the plots, through a staging folder; prints the thresholds.
fn write_outputs(
    header: &SweepHeader,
    grid: &Grid,
    rows: &[SweepRow],
    out: &Path,
) -> anyhow::Result<()> {
    let found = thresholds(grid, rows);
    println!(
        "## Dose–response: smallest weight at which each intended effect holds\n\n(one-sided seed-paired Wilcoxon signed-rank test against the lowest weight, p < {}, mean difference ≥ {} per episode; {} seeds per point)\n",
        virtuesim::check::ALPHA,
        virtuesim::check::sweep::MIN_EFFECT,
        header.seeds
    );
    println!("{}", thresholds_table(&found));
    let _lock = virtuesim::episode::OutputLock::acquire(out).map_err(invalid)?;
    virtuesim::cleanup::sweep_after_killed_runs(Some(out));
    let write_all = || -> anyhow::Result<()> {
        let staging = staging_folder(out)?;
        let dir = staging.path();
        write_atomically(
            &dir.join("sweep.csv"),
            sweep_csv(&header.scene, grid, rows).as_bytes(),
        )?;
        write_atomically(
            &dir.join("thresholds.csv"),
            thresholds_csv(&header.scene, grid, header.seeds, &found).as_bytes(),
        )?;
        // One plot per intended effect and axis (an effect named twice is drawn once).
        let mut drawn: Vec<(String, String)> = Vec::new();
        for axis in &grid.axes {
            let Some(virtue) = virtue_by_name(&axis.name) else {
                continue;
            };
            for effect in virtue.intended_effects() {
                for (b, other) in grid.axes.iter().enumerate() {
                    let key = (effect.metric.to_string(), other.name.clone());
                    if drawn.contains(&key) {
                        continue;
                    }
                    write_dose_plot(
                        grid,
                        rows,
                        effect.metric,
                        b,
                        &found,
                        &dir.join(plot_name(effect.metric, &other.name)),
                    )?;
                    drawn.push(key);
                }
            }
        }
        publish(staging, out).map(|_| ())
    };
    write_all().map_err(|e| invalid(format!("error: {e:#}")))
}
