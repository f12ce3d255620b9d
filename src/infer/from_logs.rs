//! From an episode log to [`DecisionValues`]: the log is played back (the world follows the
//! recorded actions, so the robot's belief at every decision is the one it had), and at each
//! decision the robot's own planner is run again from that belief under every reference
//! weighting, its root values split by reward term.
//!
//! Why reference plans and not the log's own values: a log records the terms of the weights
//! it was made with, and a term whose weight is 0 is never computed (it is 0); a
//! wizard-of-oz log records no values at all. The planner under reference weights `w_r`
//! finds, per action, a policy and that policy's discounted sum of each term; the sum of an
//! unweighted term is the recorded component divided by its reference weight (a reference
//! weight of 0 is planned at [`ZERO_WEIGHT`] instead, which changes no decision but makes the
//! term's component non-zero). How the plans are combined at other weights:
//! [`DecisionValues::values_under`]; how well that stands in for re-planning is measured by
//! `infer --round-trip` (docs/infer.md).

use std::sync::Arc;

use rayon::prelude::*;

use crate::episode::{EpisodeLog, checked_model, config_for_log, planner, playback_driver};
use crate::pomdp::{Diagnostics, Policy, WeightedParticles};
use crate::rng::SimRng;
use crate::scene::Scene;
use crate::task::{TaskAction, TaskState};
use crate::virtue::{ValuedTask, virtue_by_name};

use super::values::{DecisionValues, PolicyValue, ReferenceGrid};

/// The weight a reference plan uses for a term whose reference weight is 0: small enough to
/// change no decision (terms are a few units per second, values tens), large enough that the
/// component divided by it keeps 10 significant digits.
pub const ZERO_WEIGHT: f64 = 1e-6;

/// The reference weightings: `terms` names the weighed terms (virtues), `grid` gives their
/// levels (one list per term, in that order).
#[derive(Clone, Debug, PartialEq)]
pub struct References {
    pub terms: Vec<String>,
    pub grid: ReferenceGrid,
    /// Planner simulations per reference plan (`None`: the log's).
    pub simulations: Option<u64>,
}

/// One log's decisions as the inference sees them.
#[derive(Clone, Debug)]
pub struct LogDecisions {
    pub origin: String,
    pub condition: String,
    pub driver: String,
    /// The weights the log was made with (a script's log: the condition's, unused).
    pub weights: Vec<(String, f64)>,
    pub decisions: Vec<DecisionValues>,
    /// Decisions left out, with why (the taken action was not one the planner weighs).
    pub skipped: Vec<String>,
}

/// The robot's root belief and the action taken at every decision of `log`, from playing
/// the log back in `scene`.
pub fn logged_beliefs(
    log: &EpisodeLog,
    scene: &Arc<Scene>,
    model: &ValuedTask,
) -> anyhow::Result<Vec<(WeightedParticles<TaskState>, TaskAction)>> {
    let mut beliefs = Vec::new();
    crate::episode::run_study_episode_probed(
        scene.clone(),
        model,
        &playback_driver(log),
        &config_for_log(log),
        |_, _| {},
        Some(&mut |b, a| beliefs.push((b.clone(), *a))),
    )?;
    if beliefs.len() != log.decisions.len()
        || beliefs
            .iter()
            .zip(&log.decisions)
            .any(|((_, a), d)| *a != d.action)
    {
        anyhow::bail!(
            "playing the log back gave {} decisions, the log has {}: it does not replay in this scene (check it with `virtuesim replay`)",
            beliefs.len(),
            log.decisions.len()
        );
    }
    Ok(beliefs)
}

/// The model planned with for one reference weighting: the log's task, the reference's
/// weights for the inferred terms (0 raised to [`ZERO_WEIGHT`]), the log's for any other.
fn reference_model(
    base: &ValuedTask,
    log: &EpisodeLog,
    refs: &References,
    weights: &[f64],
) -> anyhow::Result<ValuedTask> {
    let mut virtues = Vec::new();
    for (name, w) in refs.terms.iter().zip(weights) {
        let v = virtue_by_name(name).ok_or_else(|| anyhow::anyhow!("unknown term `{name}`"))?;
        virtues.push((v, w.max(ZERO_WEIGHT)));
    }
    for (name, w) in &log.weights {
        if !refs.terms.contains(name)
            && let Some(v) = virtue_by_name(name)
        {
            virtues.push((v, *w));
        }
    }
    Ok(ValuedTask::new(base.task.clone(), virtues))
}

/// Each root action's value under one reference plan, by action name.
fn split_values(
    d: &Diagnostics<TaskAction>,
    refs: &References,
    weights: &[f64],
) -> Vec<(String, PolicyValue)> {
    d.actions
        .iter()
        .map(|a| {
            let mut features = Vec::with_capacity(refs.terms.len());
            let mut weighted = 0.0;
            for (name, w) in refs.terms.iter().zip(weights) {
                let c = d
                    .component_names
                    .iter()
                    .position(|n| n == name)
                    .and_then(|i| a.components.get(i).copied())
                    .unwrap_or(0.0);
                weighted += c;
                features.push(c / w.max(ZERO_WEIGHT));
            }
            let base = a.value - weighted;
            let std_error = a.std_error.unwrap_or(0.0);
            (
                format!("{:?}", a.action),
                PolicyValue {
                    base,
                    features,
                    std_error,
                },
            )
        })
        .collect()
}

/// A log's decisions, re-planned under every reference weighting (in parallel; `tick` once
/// per plan). Errors: a log that cannot drive `scene` (edited, another scene, another
/// program's planner), or a planner failure.
pub fn decisions_from_log(
    log: &EpisodeLog,
    origin: &str,
    scene: &Arc<Scene>,
    refs: &References,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<LogDecisions> {
    let model = checked_model(log, scene)?;
    let beliefs = logged_beliefs(log, scene, &model)?;
    let weightings: Vec<Vec<f64>> = (0..refs.grid.len())
        .map(|r| refs.grid.weighting(r))
        .collect();
    let models: Vec<ValuedTask> = weightings
        .iter()
        .map(|w| reference_model(&model, log, refs, w))
        .collect::<anyhow::Result<_>>()?;
    let simulations = refs.simulations.unwrap_or(log.simulations);
    let root = SimRng::seed_from_u64(log.seed).fork(0x1_4f3e_0000);
    let jobs: Vec<(usize, usize)> = (0..beliefs.len())
        .flat_map(|t| (0..models.len()).map(move |r| (t, r)))
        .collect();
    let plans: Vec<anyhow::Result<Vec<(String, PolicyValue)>>> = jobs
        .par_iter()
        .map(|&(t, r)| {
            let mut planner = planner(&models[r], simulations)?;
            // Common random numbers: every reference plan of a decision draws the same
            // random stream, so where the weights make no difference to the search (no
            // virtue's term differs along its paths) the plans are identical, and the values
            // compared across weightings differ by the weights, not by search noise.
            let mut rng = root.fork(t as u64);
            let decision = planner.decide(&beliefs[t].0, &mut rng)?;
            tick();
            let d = decision
                .diagnostics
                .ok_or_else(|| anyhow::anyhow!("the planner gave no diagnostics"))?;
            Ok(split_values(&d, refs, &weightings[r]))
        })
        .collect();
    let plans: Vec<Vec<(String, PolicyValue)>> =
        plans.into_iter().collect::<anyhow::Result<_>>()?;
    let mut out = LogDecisions {
        origin: origin.into(),
        condition: log.condition.clone(),
        driver: log.driver.clone(),
        weights: log.weights.clone(),
        decisions: Vec::new(),
        skipped: Vec::new(),
    };
    for (t, (_, action)) in beliefs.iter().enumerate() {
        let per_ref = &plans[t * models.len()..(t + 1) * models.len()];
        match gather(origin, t, action, per_ref) {
            Ok(d) => out.decisions.push(d),
            Err(why) => out.skipped.push(why),
        }
    }
    Ok(out)
}

/// One decision from its reference plans (in the grid's order): the actions in the first
/// plan's order (others' extra actions after), each with every plan's value of it.
fn gather(
    origin: &str,
    t: usize,
    taken: &TaskAction,
    per_ref: &[Vec<(String, PolicyValue)>],
) -> Result<DecisionValues, String> {
    let mut actions: Vec<String> = Vec::new();
    let mut values: Vec<Vec<Option<PolicyValue>>> = Vec::new();
    for (r, plan) in per_ref.iter().enumerate() {
        for (name, v) in plan {
            let i = match actions.iter().position(|a| a == name) {
                Some(i) => i,
                None => {
                    actions.push(name.clone());
                    values.push(vec![None; per_ref.len()]);
                    actions.len() - 1
                }
            };
            values[i][r] = Some(v.clone());
        }
    }
    let taken = format!("{taken:?}");
    let chosen = actions.iter().position(|a| *a == taken).ok_or_else(|| {
        format!("{origin} decision {t}: {taken} is not among the actions the planner weighs")
    })?;
    Ok(DecisionValues {
        origin: format!("{origin} decision {t}"),
        actions,
        chosen,
        values,
    })
}
