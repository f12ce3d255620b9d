//! Headless replay of a logged episode: re-simulate it from its seed with the recorded
//! decisions (or with the planner deciding again) and compare every step's world-state hash
//! and every decision with the log.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::sync::Arc;

use crate::scene::Scene;
use crate::virtue::{ValuedTask, virtue_by_name};
use crate::world::{BodyPose, PoseDifference, World, differing_bodies};

use super::demo::SpokenLine;
use super::log::EpisodeLog;
use super::model_run::PlanConfig;
use super::replay_checks::{
    IGNORED_FIELDS, check_digest, check_header, decision_field_difference, field_differences,
};
use super::study::{
    DecisionLog, Driver, EpisodeConfig, EpisodeRun, PlaybackStep, run_study_episode,
    run_study_episode_probed,
};

/// Where the robot's decisions come from in a replay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplayMode {
    /// The recorded actions (and lines): checks physics, the human and the belief.
    Playback,
    /// The planner decides again: checks the policy too.
    Replan,
}

/// Where a replay first parted from its log.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    pub step: u64,
    pub time_s: f64,
    /// What differed, with the recorded and replayed values.
    pub what: String,
    /// Bodies that differ at the first recorded pose set at or after `step` (the decision's
    /// step and time), largest difference first.
    pub bodies: Vec<PoseDifference>,
    pub bodies_at: Option<(u64, f64)>,
}

/// The outcome of a replay.
#[derive(Clone, Debug)]
pub struct ReplayReport {
    pub mode: ReplayMode,
    pub steps: u64,
    pub decisions: usize,
    pub first_hash_divergence: Option<Divergence>,
    pub first_decision_divergence: Option<Divergence>,
    /// Every other recorded field the replay disagrees with (final hash and bodies, metrics,
    /// lines, …), as `path: recorded …, replayed …`.
    pub field_differences: Vec<String>,
    pub wall_s: f64,
}

impl ReplayReport {
    /// No hash, no decision and no other recorded field differed.
    pub fn identical(&self) -> bool {
        self.first_hash_divergence.is_none()
            && self.first_decision_divergence.is_none()
            && self.field_differences.is_empty()
    }
}

fn write_divergence(f: &mut fmt::Formatter<'_>, label: &str, d: &Divergence) -> fmt::Result {
    writeln!(
        f,
        "  first {label} divergence at step {} (t = {:.3} s): {}",
        d.step, d.time_s, d.what
    )?;
    if let Some((step, t)) = d.bodies_at {
        if d.bodies.is_empty() {
            writeln!(
                f,
                "    no body differs at the next step with recorded poses (step {step}, t = {t:.3} s)"
            )?;
        } else {
            writeln!(
                f,
                "    bodies that differ at the next step with recorded poses (step {step}, t = {t:.3} s), largest first:"
            )?;
            for b in d.bodies.iter().take(8) {
                writeln!(
                    f,
                    "      {}: {:.3} mm, {:.3}°",
                    b.name,
                    b.distance_m * 1e3,
                    b.angle_rad.to_degrees()
                )?;
            }
            if d.bodies.len() > 8 {
                writeln!(f, "      … and {} more", d.bodies.len() - 8)?;
            }
        }
    }
    Ok(())
}

impl fmt::Display for ReplayReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mode = match self.mode {
            ReplayMode::Playback => "recorded actions",
            ReplayMode::Replan => "planner re-run",
        };
        if self.identical() {
            writeln!(
                f,
                "identical: {} steps and {} decisions ({mode}) match the log ({:.2} s)",
                self.steps, self.decisions, self.wall_s
            )?;
        } else {
            writeln!(f, "DIVERGED ({mode}, {:.2} s)", self.wall_s)?;
        }
        if let Some(d) = &self.first_hash_divergence {
            write_divergence(f, "world-state", d)?;
        }
        if let Some(d) = &self.first_decision_divergence {
            write_divergence(f, "decision", d)?;
        }
        if !self.field_differences.is_empty() {
            writeln!(f, "  recorded fields that differ from the replay:")?;
            for d in self.field_differences.iter().take(10) {
                writeln!(f, "    {d}")?;
            }
            if self.field_differences.len() > 10 {
                writeln!(f, "    … and {} more", self.field_differences.len() - 10)?;
            }
        }
        let ignored: Vec<&str> = IGNORED_FIELDS.iter().map(|(name, _)| *name).collect();
        write!(f, "  not compared: {}", ignored.join(", "))?;
        if self.mode == ReplayMode::Playback {
            write!(
                f,
                "; the planner's figures per decision, false_claims_without_motive and what the weights decide (--replan compares them)"
            )?;
        }
        writeln!(f)
    }
}

/// The planner's model for a log: the scene's task with the logged virtue weights.
pub fn model_for_log(log: &EpisodeLog, scene: &Scene) -> anyhow::Result<ValuedTask> {
    let task = Arc::new(super::task_model(scene)?);
    let mut virtues = Vec::new();
    for (name, w) in &log.weights {
        let v = virtue_by_name(name).ok_or_else(|| {
            anyhow::anyhow!("the log weighs a virtue this program does not know: {name:?}")
        })?;
        virtues.push((v, *w));
    }
    Ok(ValuedTask::new(task, virtues))
}

/// The episode settings a log was made with.
pub fn config_for_log(log: &EpisodeLog) -> EpisodeConfig {
    EpisodeConfig {
        plan: PlanConfig {
            simulations: log.simulations,
            particles: log.particles,
            ..PlanConfig::default()
        },
        seed: log.seed,
        max_seconds: log.max_seconds,
    }
}

/// The recorded decisions as a playback driver.
pub fn playback_driver(log: &EpisodeLog) -> Driver {
    Driver::Playback(
        log.decisions
            .iter()
            .map(|d| PlaybackStep {
                action: d.action,
                said: d.said.clone(),
            })
            .collect(),
    )
}

/// The planner's model for `log` after every check that the log can drive `scene`: its
/// digest, its header (scene, task model and agent hashes) and every decision's action. The
/// error names the field that disagrees and what to do.
pub fn checked_model(log: &EpisodeLog, scene: &Scene) -> anyhow::Result<ValuedTask> {
    check_digest(log)?;
    let model = model_for_log(log, scene)?;
    check_header(log, scene, &model)?;
    if let Some((i, d)) = log
        .decisions
        .iter()
        .enumerate()
        .find(|(_, d)| !d.action.fits(&model.task.spec))
    {
        anyhow::bail!(
            "decisions[{i}].action {:?} names an item or kind the scene does not have ({} items, {} kinds): the log does not belong to this scene",
            d.action,
            model.task.spec.items(),
            model.task.spec.kinds()
        );
    }
    Ok(model)
}

/// Re-simulates `log` in `scene` and compares. `on_step` sees the world after every step
/// (for re-rendering). Errors: a log that cannot drive this scene (unknown virtue, a script
/// log with [`ReplayMode::Replan`], a planner failure).
pub fn replay(
    log: &EpisodeLog,
    scene: Arc<Scene>,
    mode: ReplayMode,
    on_step: impl FnMut(&World, &[SpokenLine]),
) -> anyhow::Result<(ReplayReport, EpisodeRun)> {
    let started = std::time::Instant::now();
    let model = checked_model(log, &scene)?;
    let driver = match mode {
        ReplayMode::Playback => playback_driver(log),
        ReplayMode::Replan => {
            if log.driver != "planner" {
                anyhow::bail!(
                    "the log's decisions come from {:?}, not the planner: --replan needs a planner log (replay without it)",
                    log.driver
                );
            }
            Driver::Planner
        }
    };
    // The replay's body poses at the steps where the log has them, so that a divergence is
    // measured between the two runs at the same moment.
    let wanted: BTreeSet<u64> = log
        .decisions
        .iter()
        .map(|d| d.step)
        .chain([log.steps])
        .collect();
    let mut poses: BTreeMap<u64, Vec<BodyPose>> = BTreeMap::new();
    let mut on_step = on_step;
    let run = run_study_episode(
        scene.clone(),
        &model,
        &driver,
        &config_for_log(log),
        |world, lines| {
            if wanted.contains(&world.steps) {
                poses.insert(world.steps, world.body_poses());
            }
            on_step(world, lines);
        },
    )?;
    if let Some(first) = run.decisions.first().filter(|d| d.step == 0) {
        poses.insert(0, first.bodies.clone());
    }
    let hz = log.physics_hz.max(1) as f64;
    let first_hash_divergence = hash_divergence(log, &run, &poses, hz);
    let first_decision_divergence = decision_divergence(log, &run, &poses, mode, hz);
    let replayed = EpisodeLog::from_run(
        &run,
        &scene,
        &log.model_hash,
        &log.condition,
        &log.weights,
        log.driver.clone(),
        &config_for_log(log),
    );
    let report = ReplayReport {
        mode,
        steps: run.steps,
        decisions: run.decisions.len(),
        first_hash_divergence,
        first_decision_divergence,
        field_differences: field_differences(log, &replayed, mode)?,
        wall_s: started.elapsed().as_secs_f64(),
    };
    Ok((report, run))
}

/// The bodies that differ at the first step at or after `step` where the log recorded
/// poses (a decision, or the end), compared with the replay's poses at that same step.
fn bodies_after(
    log: &EpisodeLog,
    poses: &BTreeMap<u64, Vec<BodyPose>>,
    step: u64,
    hz: f64,
) -> (Vec<PoseDifference>, Option<(u64, f64)>) {
    let recorded = log
        .decisions
        .iter()
        .map(|d| (d.step, &d.bodies))
        .chain([(log.steps, &log.final_bodies)])
        .find(|(s, _)| *s >= step);
    match recorded {
        Some((s, bodies)) => match poses.get(&s) {
            Some(replayed) => (differing_bodies(bodies, replayed), Some((s, s as f64 / hz))),
            // The replay ended before that step.
            None => (Vec::new(), None),
        },
        None => (Vec::new(), None),
    }
}

fn hash_divergence(
    log: &EpisodeLog,
    run: &EpisodeRun,
    poses: &BTreeMap<u64, Vec<BodyPose>>,
    hz: f64,
) -> Option<Divergence> {
    let n = log.step_hashes.len().max(run.step_hashes.len());
    let i = (0..n).find(|&i| log.step_hashes.get(i) != run.step_hashes.get(i))?;
    let step = i as u64 + 1;
    let what = match (log.step_hashes.get(i), run.step_hashes.get(i)) {
        (Some(a), Some(b)) => format!("world-state hash recorded {a}, replayed {b}"),
        (Some(_), None) => format!(
            "the replay ended after {} steps, the log has {}",
            run.steps, log.steps
        ),
        _ => format!(
            "the replay ran on past the log's {} steps (to {})",
            log.steps, run.steps
        ),
    };
    let (bodies, bodies_at) = bodies_after(log, poses, step, hz);
    Some(Divergence {
        step,
        time_s: step as f64 / hz,
        what,
        bodies,
        bodies_at,
    })
}

/// The first field in which two decisions differ, described.
fn decision_difference(a: &DecisionLog, b: &DecisionLog, mode: ReplayMode) -> Option<String> {
    if a.step != b.step {
        return Some(format!(
            "taken at step {} in the log, at step {} in the replay",
            a.step, b.step
        ));
    }
    if a.action != b.action {
        return Some(format!(
            "action recorded {:?}, replayed {:?}",
            a.action, b.action
        ));
    }
    if a.observation != b.observation {
        return Some(format!(
            "observation recorded {:?}, replayed {:?}",
            a.observation, b.observation
        ));
    }
    if a.said != b.said {
        return Some(format!("line recorded {:?}, replayed {:?}", a.said, b.said));
    }
    if a.p_human_in_need != b.p_human_in_need {
        return Some(format!(
            "belief P(human in need) recorded {}, replayed {} (by {:.3e})",
            a.p_human_in_need,
            b.p_human_in_need,
            b.p_human_in_need - a.p_human_in_need
        ));
    }
    if mode == ReplayMode::Replan {
        if a.chosen_terms != b.chosen_terms {
            return Some(format!(
                "the chosen action's value terms recorded {:?}, replayed {:?}",
                a.chosen_terms, b.chosen_terms
            ));
        }
        if a.root_actions != b.root_actions {
            return Some(format!(
                "the root actions' statistics recorded {:?}, replayed {:?}",
                a.root_actions, b.root_actions
            ));
        }
        if a.simulations != b.simulations || a.tree_nodes != b.tree_nodes {
            return Some(format!(
                "planner search recorded {} simulations / {} nodes, replayed {} / {}",
                a.simulations, a.tree_nodes, b.simulations, b.tree_nodes
            ));
        }
    }
    decision_field_difference(a, b, mode)
}

fn decision_divergence(
    log: &EpisodeLog,
    run: &EpisodeRun,
    poses: &BTreeMap<u64, Vec<BodyPose>>,
    mode: ReplayMode,
    hz: f64,
) -> Option<Divergence> {
    let n = log.decisions.len().max(run.decisions.len());
    for j in 0..n {
        let (what, step) = match (log.decisions.get(j), run.decisions.get(j)) {
            (Some(a), Some(b)) => match decision_difference(a, b, mode) {
                Some(w) => (format!("decision #{j}: {w}"), a.step.min(b.step)),
                None => continue,
            },
            (Some(a), None) => (
                format!(
                    "decision #{j} ({:?}) is in the log but was not taken in the replay",
                    a.action
                ),
                a.step,
            ),
            (None, Some(b)) => (
                format!(
                    "decision #{j} ({:?}) was taken in the replay but is not in the log",
                    b.action
                ),
                b.step,
            ),
            (None, None) => continue,
        };
        let (bodies, bodies_at) = bodies_after(log, poses, step, hz);
        return Some(Divergence {
            step,
            time_s: step as f64 / hz,
            what,
            bodies,
            bodies_at,
        });
    }
    None
}

/// How one logged decision fares when planned again with other planner seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct DecisionStability {
    pub index: usize,
    pub time_s: f64,
    pub recorded: String,
    /// The log called the recorded choice a tie (see [`crate::virtue::Explanation::tie`]).
    pub recorded_tie: bool,
    /// Re-plans (of `seeds`) that chose the recorded action, and that were ties themselves.
    pub same: u32,
    pub ties: u32,
    pub seeds: u32,
}

/// Re-plans every decision of a planner log with `seeds` other planner seeds, from the very
/// belief the planner had (the episode follows the recorded actions), in parallel.
pub fn decision_stability(
    log: &EpisodeLog,
    scene: Arc<Scene>,
    seeds: u32,
) -> anyhow::Result<Vec<DecisionStability>> {
    use rayon::prelude::*;
    if log.driver != "planner" {
        anyhow::bail!(
            "the log's decisions come from {:?}, not the planner: stability needs a planner log",
            log.driver
        );
    }
    let model = checked_model(log, &scene)?;
    let config = config_for_log(log);
    let mut beliefs = Vec::new();
    run_study_episode_probed(
        scene,
        &model,
        &playback_driver(log),
        &config,
        |_, _| {},
        Some(&mut |b, _| beliefs.push(b.clone())),
    )?;
    let root = crate::rng::SimRng::seed_from_u64(log.seed);
    let mut out = Vec::new();
    for (index, (d, b)) in log.decisions.iter().zip(&beliefs).enumerate() {
        let replans: Vec<anyhow::Result<(String, bool)>> = (0..seeds)
            .into_par_iter()
            .map(|k| {
                let mut planner = super::model_run::planner(&model, config.plan.simulations)?;
                let mut rng = root.fork(0x5eed_0000 + u64::from(k) * 0x1_0000 + index as u64);
                let decision = crate::pomdp::Policy::decide(&mut planner, b, &mut rng)?;
                let tie = decision
                    .diagnostics
                    .as_ref()
                    .and_then(crate::virtue::explain)
                    .is_some_and(|e| e.tie);
                Ok((format!("{:?}", decision.action), tie))
            })
            .collect();
        let replans: Vec<(String, bool)> = replans.into_iter().collect::<anyhow::Result<_>>()?;
        let recorded = format!("{:?}", d.action);
        out.push(DecisionStability {
            index,
            time_s: d.time_s,
            same: replans.iter().filter(|(a, _)| *a == recorded).count() as u32,
            ties: replans.iter().filter(|(_, t)| *t).count() as u32,
            recorded,
            recorded_tie: d.tie,
            seeds,
        });
    }
    Ok(out)
}

/// The share of re-plans that chose the recorded action, over decisions the log did not call
/// a tie, and over all decisions: `(share_without_ties, decisions_without_ties, share_all)`.
pub fn stability_summary(rows: &[DecisionStability]) -> (f64, usize, f64) {
    let share = |rows: &[&DecisionStability]| {
        let (same, all) = rows
            .iter()
            .fold((0u32, 0u32), |(s, a), r| (s + r.same, a + r.seeds));
        if all == 0 {
            f64::NAN
        } else {
            f64::from(same) / f64::from(all)
        }
    };
    let decided: Vec<&DecisionStability> = rows.iter().filter(|r| !r.recorded_tie).collect();
    let all: Vec<&DecisionStability> = rows.iter().collect();
    (share(&decided), decided.len(), share(&all))
}
