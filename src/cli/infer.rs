//! `virtuesim infer LOG...`: the virtue weights (and a rationality β) that best explain the
//! robot's actions in episode logs, with 95% profile-likelihood intervals.
//! `virtuesim infer --round-trip`: episodes of each condition made, then inferred back.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use virtuesim::check::sweep::Grid;
use virtuesim::episode::{EpisodeLog, PlanConfig, checked_model};
use virtuesim::infer::{Fit, FitOptions, LogDecisions, ReferenceGrid, References, SearchAxis};
use virtuesim::scene::Scene;
use virtuesim::virtue::{Condition, VIRTUE_NAMES, load_conditions};

use super::{check_episode_seconds, check_out_folder, check_simulations, invalid};

#[derive(clap::Args)]
pub struct Args {
    /// Episode logs (`<condition>.log.json` from `render`, planner or `--script`), all of
    /// one scene; their decisions are pooled.
    pub(super) logs: Vec<PathBuf>,
    /// The scene (default: the path recorded in the first log).
    #[arg(long)]
    pub(super) scene: Option<PathBuf>,
    /// The search range and its reference weights: `name=lo:hi:count,...`; the planner is run
    /// at every combination of the `count` evenly spaced weights (default per virtue:
    /// 0:2m:3, m its largest weight in --conditions).
    #[arg(long)]
    pub(super) weights: Option<String>,
    /// Condition files or folders, for the default --weights (and the round trip's
    /// conditions).
    #[arg(long, default_value = "assets/conditions")]
    pub(super) conditions: Vec<PathBuf>,
    /// Grid points per weight for the likelihood (the intervals' resolution).
    #[arg(long, default_value_t = 41, value_parser = clap::value_parser!(u32).range(2..=401))]
    pub(super) resolution: u32,
    /// Planner simulations per reference plan (default: the log's).
    #[arg(long)]
    pub(super) sims: Option<u64>,
    /// Largest rationality β tried (per unit of value).
    #[arg(long, default_value_t = 100.0)]
    pub(super) beta_max: f64,
    /// Worker threads (default: every core).
    #[arg(long, default_value_t = 0)]
    pub(super) jobs: usize,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub(super) json: bool,
    /// Make episodes of every condition and infer their weights back (no LOGs).
    #[arg(long)]
    pub(super) round_trip: bool,
    /// Round trip: episodes per condition.
    #[arg(long, default_value_t = 10, requires = "round_trip")]
    pub(super) seeds: u64,
    /// Round trip: seed of the first episode.
    #[arg(long, default_value_t = 1, requires = "round_trip")]
    pub(super) first_seed: u64,
    /// Round trip: episode length limit in simulated seconds.
    #[arg(long, default_value_t = 90.0, requires = "round_trip")]
    pub(super) max_seconds: f64,
    /// Round trip: episodes per condition re-planned at weights between the references, to
    /// compare with generalised policy improvement (0: none).
    #[arg(long, default_value_t = 1, requires = "round_trip")]
    pub(super) replan_check: u64,
    /// Round trip: output folder for its logs and round_trip.json (default:
    /// videos/<scene>/infer-round-trip/).
    #[arg(long, requires = "round_trip")]
    pub(super) out: Option<PathBuf>,
}

/// The reference grid and the search axes from `--weights` or the conditions.
pub fn setup(args: &Args, conditions: &[Condition]) -> anyhow::Result<(References, FitOptions)> {
    let spec = match &args.weights {
        Some(s) => s.clone(),
        None => default_spec(conditions)?,
    };
    let grid = Grid::parse(&spec).map_err(invalid)?;
    if let Some(a) = grid.axes.iter().find(|a| a.values.len() < 2) {
        return Err(invalid(format!(
            "--weights: `{}` has one reference weight; give a range lo:hi with a count ≥ 2",
            a.name
        )));
    }
    let references = ReferenceGrid {
        levels: grid.axes.iter().map(|a| a.values.clone()).collect(),
    };
    if let Some(a) = grid
        .axes
        .iter()
        .find(|a| a.values.windows(2).any(|p| p[1] <= p[0]))
    {
        return Err(invalid(format!(
            "--weights: `{}` needs increasing reference weights (lo < hi)",
            a.name
        )));
    }
    if let Some(s) = args.sims {
        check_simulations(s)?;
    }
    if !(args.beta_max.is_finite() && args.beta_max > 0.0) {
        return Err(invalid("--beta-max must be a positive number"));
    }
    let n = args.resolution as usize;
    let axes = grid
        .axes
        .iter()
        .map(|a| {
            let (lo, hi) = (a.values[0], a.values[a.values.len() - 1]);
            SearchAxis {
                name: a.name.clone(),
                values: (0..n)
                    .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                    .collect(),
            }
        })
        .collect();
    Ok((
        References {
            terms: grid.axes.iter().map(|a| a.name.clone()).collect(),
            grid: references.clone(),
            simulations: args.sims,
        },
        FitOptions {
            axes,
            references,
            beta_max: args.beta_max,
        },
    ))
}

/// `name=0:2m:3` per virtue, m its largest weight in the conditions.
fn default_spec(conditions: &[Condition]) -> anyhow::Result<String> {
    let mut parts = Vec::new();
    for name in VIRTUE_NAMES {
        let m = conditions
            .iter()
            .map(|c| c.weight(name))
            .fold(0.0, f64::max);
        if m > 0.0 {
            parts.push(format!("{name}={}:{}:3", 0.0, 2.0 * m));
        }
    }
    if parts.is_empty() {
        return Err(invalid(
            "no condition gives any virtue a weight above 0, so there is no default search range; give --weights name=lo:hi:count,...",
        ));
    }
    Ok(parts.join(","))
}

pub fn conditions(paths: &[PathBuf]) -> anyhow::Result<Vec<Condition>> {
    load_conditions(paths).map_err(invalid)
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if args.round_trip {
        return super::infer_round_trip::run(args);
    }
    if args.logs.is_empty() {
        return Err(invalid(
            "give one or more episode logs (LOG...), or --round-trip",
        ));
    }
    let conditions = conditions(&args.conditions)?;
    let (refs, search) = setup(&args, &conditions)?;
    let mut logs = Vec::new();
    for p in &args.logs {
        logs.push(EpisodeLog::load(p).map_err(invalid)?);
    }
    let scene = Arc::new(super::replay::scene_of_log(
        &args.logs[0],
        &logs[0],
        args.scene.as_deref(),
    )?);
    // Every log is checked against the scene before any planning starts.
    for (p, log) in args.logs.iter().zip(&logs) {
        checked_model(log, &scene).map_err(|e| {
            invalid(format!(
                "error: {}: cannot infer from this log in scene {}: {e:#}",
                p.display(),
                scene.path.display()
            ))
        })?;
    }
    let pool = threads(args.jobs)?;
    let decided = pool.install(|| decide_all(&args.logs, &logs, &scene, &refs))?;
    let pooled: Vec<_> = decided
        .iter()
        .flat_map(|d| d.decisions.iter().cloned())
        .collect();
    let fit = pool
        .install(|| virtuesim::infer::fit(&pooled, &search))
        .map_err(|e| invalid(format!("error: cannot infer: {e}")))?;
    if args.json {
        print_json(&decided, &refs, &fit)?;
    } else {
        print!("{}", fit_table(&decided, &refs, &fit));
    }
    Ok(())
}

pub fn threads(jobs: usize) -> anyhow::Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new().num_threads(jobs).build()?)
}

/// Every log's decisions re-planned under the references, with a progress bar.
fn decide_all(
    paths: &[PathBuf],
    logs: &[EpisodeLog],
    scene: &Arc<Scene>,
    refs: &References,
) -> anyhow::Result<Vec<LogDecisions>> {
    let total: usize = logs.iter().map(|l| l.decisions.len()).sum::<usize>() * refs.grid.len();
    let bar = progress(total as u64, "reference plans");
    let tick = || bar.inc(1);
    let mut out = Vec::new();
    for (p, log) in paths.iter().zip(logs) {
        let origin = p.display().to_string();
        out.push(
            virtuesim::infer::decisions_from_log(log, &origin, scene, refs, &tick)
                .map_err(|e| invalid(format!("error: {origin}: cannot infer: {e:#}")))?,
        );
    }
    bar.finish_and_clear();
    Ok(out)
}

pub fn progress(total: u64, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(virtuesim::video::progress::bar_style(&format!(
        "infer [{{bar:30}}] {{pos}}/{{len}} {what}, ETA {{eta}}"
    )));
    bar
}

/// `[lo, hi]`, with `hi+` when the interval reaches the range's top.
pub fn interval(e: &virtuesim::infer::WeightEstimate) -> String {
    format!(
        "[{}, {}{}]",
        number(e.low),
        number(e.high),
        if e.open_above { "+" } else { "" }
    )
}

pub fn number(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 10.0 {
        format!("{x:.1}")
    } else {
        format!("{x:.3}")
    }
}

fn fit_table(decided: &[LogDecisions], refs: &References, fit: &Fit) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let skipped: usize = decided.iter().map(|d| d.skipped.len()).sum();
    let _ = writeln!(
        s,
        "{} decisions with a choice from {} log(s), {} reference plans each ({} skipped); β = {:.3}{}; log-likelihood {:.2} (choosing at random: {:.2})",
        fit.decisions,
        decided.len(),
        refs.grid.len(),
        skipped,
        fit.beta,
        if fit.beta_at_bound {
            " (at --beta-max: the choices are as consistent as the search noise allows)"
        } else {
            ""
        },
        fit.log_likelihood,
        fit.log_likelihood_random
    );
    let _ = writeln!(
        s,
        "| weight | estimate | 95% interval | LR statistic vs 0 | on? |"
    );
    let _ = writeln!(s, "|---|---:|---|---:|---|");
    for e in &fit.weights {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            e.name,
            number(e.estimate),
            interval(e),
            e.statistic_at_zero
                .map_or("–".into(), |x| format!("{x:.2}")),
            if e.on { "on" } else { "off" }
        );
    }
    for d in decided {
        for why in &d.skipped {
            let _ = writeln!(s, "skipped: {why}");
        }
    }
    s
}

fn print_json(decided: &[LogDecisions], refs: &References, fit: &Fit) -> anyhow::Result<()> {
    let logs: Vec<serde_json::Value> = decided
        .iter()
        .map(|d| {
            serde_json::json!({
                "log": d.origin, "condition": d.condition, "driver": d.driver,
                "weights": d.weights, "decisions": d.decisions.len(), "skipped": d.skipped,
            })
        })
        .collect();
    let w: Vec<f64> = fit.weights.iter().map(|e| e.estimate).collect();
    let decisions: Vec<serde_json::Value> = decided
        .iter()
        .flat_map(|d| d.decisions.iter())
        .filter(|d| d.is_a_choice())
        .map(|d| {
            let (p, best) =
                virtuesim::infer::likelihood::choice_probability(d, &refs.grid, &w, fit.beta);
            serde_json::json!({
                "decision": d.origin, "taken": d.actions[d.chosen], "best_under_fit": d.actions[best],
                "probability_under_fit": p, "actions": d.actions, "values": d.values,
            })
        })
        .collect();
    let out = serde_json::json!({
        "references": refs.grid, "terms": refs.terms, "logs": logs, "fit": fit,
        "decisions": decisions,
    });
    println!("{}", serde_json::to_string(&out)?);
    Ok(())
}

/// The round trip's settings, checked; and where its outputs go.
pub fn round_trip_setup(args: &Args, scene: &Scene) -> anyhow::Result<(PathBuf, PlanConfig)> {
    if !args.logs.is_empty() {
        return Err(invalid(
            "--round-trip makes its own episodes; leave out the LOGs",
        ));
    }
    if args.seeds == 0 {
        return Err(invalid("--seeds must be at least 1"));
    }
    check_episode_seconds(args.max_seconds, scene)?;
    check_out_folder(args.out.as_deref())?;
    let out = args.out.clone().unwrap_or_else(|| {
        Path::new("videos")
            .join(&scene.file.name)
            .join("infer-round-trip")
    });
    Ok((out, PlanConfig::default()))
}
