//! `virtuesim infer --round-trip`: episodes of every condition made with the planner, their
//! weights inferred back from the logs alone; prints and writes how often they come back.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::episode::{EpisodeLog, staging_folder, write_atomically};
use virtuesim::infer::round_trip::{
    ConditionTrip, ReplanComparison, RoundTripOptions, compare_with_replanning, infer_back,
    make_logs,
};
use virtuesim::infer::{LogDecisions, References};

use super::infer::{Args, conditions, interval, number, progress, setup, threads};
use super::invalid;
use super::validate::load_scene;

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene_path = args
        .scene
        .clone()
        .unwrap_or_else(|| PathBuf::from("assets/scenes/toolkit.ron"));
    let scene = Arc::new(load_scene(&scene_path)?);
    let (out, plan) = super::infer::round_trip_setup(&args, &scene)?;
    let conditions = conditions(&args.conditions)?;
    let (references, search) = setup(&args, &conditions)?;
    let options = RoundTripOptions {
        seeds: args.seeds,
        first_seed: args.first_seed,
        plan,
        max_seconds: args.max_seconds,
        references: references.clone(),
        search,
    };
    std::fs::create_dir_all(&out)
        .map_err(|e| invalid(format!("error: cannot create {}: {e}", out.display())))?;
    // One run per folder; a killed run's staging folder is swept first.
    let _lock = virtuesim::episode::OutputLock::acquire(&out).map_err(invalid)?;
    virtuesim::cleanup::sweep_after_killed_runs(Some(&out));
    let started = std::time::Instant::now();
    let pool = threads(args.jobs)?;
    let cannot = |e: anyhow::Error| invalid(format!("error: the round trip could not run: {e:#}"));
    let bar = progress(conditions.len() as u64 * args.seeds, "episodes");
    let logs = pool
        .install(|| make_logs(&scene, &conditions, &options, &|| bar.inc(1)))
        .map_err(cannot)?;
    bar.finish_and_clear();
    let plans: usize =
        logs.iter().map(|(_, l)| l.decisions.len()).sum::<usize>() * references.grid.len();
    let bar = progress(plans as u64, "reference plans");
    let trip = pool
        .install(|| infer_back(&scene, &conditions, logs, &options, &|| bar.inc(1)))
        .map_err(cannot)?;
    bar.finish_and_clear();
    let (trips, decided) = (&trip.conditions, &trip.logs);
    let replan = if args.replan_check > 0 {
        Some(pool.install(|| check_gpi(&scene, decided, &references, args.replan_check))?)
    } else {
        None
    };
    let wall = started.elapsed().as_secs_f64();
    let text = report(trips, replan.as_ref(), &references, args.seeds, wall);
    write_outputs(&out, decided, trips, replan.as_ref(), &text)?;
    print!("{text}");
    println!(
        "wrote the logs, round_trip.json and round_trip.md to {}",
        out.display()
    );
    Ok(())
}

/// The blend against re-planning at the midpoints between neighbouring references, on the first
/// `per_condition` episodes of each condition.
fn check_gpi(
    scene: &Arc<Scene>,
    decided: &[(EpisodeLog, LogDecisions)],
    references: &References,
    per_condition: u64,
) -> anyhow::Result<ReplanComparison> {
    let mids: Vec<Vec<f64>> = references
        .grid
        .levels
        .iter()
        .map(|l| l.windows(2).map(|p| 0.5 * (p[0] + p[1])).collect())
        .collect();
    let mut weightings: Vec<Vec<f64>> = vec![Vec::new()];
    for m in &mids {
        weightings = weightings
            .iter()
            .flat_map(|w| {
                m.iter().map(move |x| {
                    let mut v = w.clone();
                    v.push(*x);
                    v
                })
            })
            .collect();
    }
    let mut chosen: Vec<(&EpisodeLog, &LogDecisions)> = Vec::new();
    let mut seen: Vec<(&str, u64)> = Vec::new();
    for (log, d) in decided {
        let n = seen.iter().filter(|(c, _)| *c == log.condition).count() as u64;
        if n < per_condition {
            seen.push((&log.condition, log.seed));
            chosen.push((log, d));
        }
    }
    let plans: usize =
        chosen.iter().map(|(_, d)| d.decisions.len()).sum::<usize>() * weightings.len() * 2;
    let bar = progress(plans as u64, "re-plans (check of the blend)");
    let cmp = compare_with_replanning(scene, &chosen, references, &weightings, &|| bar.inc(1))
        .map_err(|e| invalid(format!("error: the re-planning check could not run: {e:#}")))?;
    bar.finish_and_clear();
    Ok(cmp)
}

use virtuesim::scene::Scene;

fn weights_text(names: &[String], w: &[f64]) -> String {
    names
        .iter()
        .zip(w)
        .map(|(n, x)| format!("{n} {}", number(*x)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The round trip's report (Markdown).
fn report(
    trips: &[ConditionTrip],
    replan: Option<&ReplanComparison>,
    refs: &References,
    seeds: u64,
    wall: f64,
) -> String {
    let mut s = String::new();
    let names = &refs.terms;
    let _ = writeln!(
        s,
        "Round trip: {seeds} episodes per condition, {} reference weightings, {wall:.0} s wall.\n",
        refs.grid.len()
    );
    let _ = writeln!(
        s,
        "| condition | true weights | pooled estimate: 95% interval | contains the true weights | single episodes: on/off right |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|");
    let (mut right, mut all, mut covered, mut terms) = (0, 0, 0, 0);
    for t in trips {
        let est: Vec<String> = t
            .pooled
            .weights
            .iter()
            .map(|e| format!("{} {}: {}", e.name, number(e.estimate), interval(e)))
            .collect();
        let per_term: Vec<String> = t
            .single_correct()
            .iter()
            .zip(names)
            .map(|(k, n)| format!("{n} {k}/{}", t.single.len()))
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {}; both {}/{} |",
            t.condition,
            weights_text(names, &t.weights),
            est.join("; "),
            if t.covered.iter().all(|c| *c) {
                "yes"
            } else {
                "no"
            },
            per_term.join(", "),
            t.single_pattern_correct(),
            t.single.len()
        );
        right += t.single_pattern_correct();
        all += t.single.len();
        covered += t.covered.iter().filter(|c| **c).count();
        terms += t.covered.len();
    }
    let _ = writeln!(
        s,
        "\nPooled intervals containing the true weight: {covered}/{terms}. Single episodes with the whole on/off pattern right: {right}/{all} ({:.1}%).",
        100.0 * right as f64 / all.max(1) as f64
    );
    if let Some(c) = replan {
        let w: Vec<String> = c
            .weightings
            .iter()
            .map(|w| weights_text(names, w))
            .collect();
        let _ = writeln!(
            s,
            "\nBlended reference plans against re-planning at weights between the references ({}), {} decisions: mean |ΔQ| (centred per decision) {:.3} against {:.3} between two re-plans with other seeds; best action the same as a re-plan's in {:.1}% (two re-plans: {:.1}%).",
            w.join("; "),
            c.decisions,
            c.blend_error,
            c.replan_noise,
            100.0 * c.blend_agrees,
            100.0 * c.replans_agree
        );
    }
    s
}

/// The logs, round_trip.json and round_trip.md, staged and then moved into `out` (the
/// report last, so a reader who finds it finds what it describes).
fn write_outputs(
    out: &std::path::Path,
    decided: &[(EpisodeLog, LogDecisions)],
    trips: &[ConditionTrip],
    replan: Option<&ReplanComparison>,
    text: &str,
) -> anyhow::Result<()> {
    let staging = staging_folder(out)?;
    let mut names = Vec::new();
    for (log, _) in decided {
        let name = format!("{}-seed{}.log.json", log.condition, log.seed);
        write_atomically(&staging.path().join(&name), log.to_json()?.as_bytes())?;
        names.push(name);
    }
    let json = serde_json::json!({ "conditions": trips, "replan_check": replan });
    write_atomically(
        &staging.path().join("round_trip.json"),
        serde_json::to_string_pretty(&json)?.as_bytes(),
    )?;
    write_atomically(&staging.path().join("round_trip.md"), text.as_bytes())?;
    names.extend(["round_trip.json".to_string(), "round_trip.md".to_string()]);
    for name in names {
        std::fs::rename(staging.path().join(&name), out.join(&name))?;
    }
    Ok(())
}
