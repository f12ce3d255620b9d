//! The round trip: episodes made with known weights, then the weights inferred back from
//! their logs alone. Per condition, the episodes pooled (does each 95% interval contain the
//! true weight?) and each episode alone (is each weight's on/off right?); and the check of
//! method itself, the blended reference plans against re-planning at weights between the
//! references.

use std::sync::Arc;

use rayon::prelude::*;
use serde::Serialize;

use crate::episode::{
    Driver, EpisodeConfig, EpisodeLog, PlanConfig, checked_model, planner, record_episode,
};
use crate::pomdp::Policy;
use crate::rng::SimRng;
use crate::scene::Scene;
use crate::virtue::{Condition, ValuedTask};

use super::from_logs::{LogDecisions, References, decisions_from_log, logged_beliefs};
use super::likelihood::{Fit, FitOptions, fit};
use super::values::DecisionValues;

/// Settings of a round trip.
#[derive(Clone, Debug)]
pub struct RoundTripOptions {
    pub seeds: u64,
    pub first_seed: u64,
    pub plan: PlanConfig,
    pub max_seconds: f64,
    pub references: References,
    pub search: FitOptions,
}

/// One condition's result.
#[derive(Clone, Debug, Serialize)]
pub struct ConditionTrip {
    pub condition: String,
    /// The true weights, one per inferred term.
    pub weights: Vec<f64>,
    /// The fit of all its episodes together.
    pub pooled: Fit,
    /// Per term: the pooled interval contains the true weight.
    pub covered: Vec<bool>,
    /// Per episode (seed order): its own fit.
    pub single: Vec<(u64, Fit)>,
}

impl ConditionTrip {
    /// Per term: episodes whose on/off (interval excludes 0) matches the true weight's.
    pub fn single_correct(&self) -> Vec<usize> {
        (0..self.weights.len())
            .map(|i| {
                self.single
                    .iter()
                    .filter(|(_, f)| f.weights[i].on == (self.weights[i] > 0.0))
                    .count()
            })
            .collect()
    }

    /// Episodes whose whole on/off pattern is right.
    pub fn single_pattern_correct(&self) -> usize {
        self.single
            .iter()
            .filter(|(_, f)| {
                f.weights
                    .iter()
                    .zip(&self.weights)
                    .all(|(e, w)| e.on == (*w > 0.0))
            })
            .count()
    }
}

/// The true weights of `condition` for the inferred terms.
fn true_weights(condition: &Condition, refs: &References) -> Vec<f64> {
    refs.terms.iter().map(|t| condition.weight(t)).collect()
}

/// Makes `seeds` episodes per condition with the planner, in parallel (`tick` once per
/// episode): `(condition index, log)` in condition-then-seed order.
pub fn make_logs(
    scene: &Arc<Scene>,
    conditions: &[Condition],
    options: &RoundTripOptions,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<(usize, EpisodeLog)>> {
    let task = Arc::new(crate::episode::task_model(scene)?);
    let jobs: Vec<(usize, u64)> = (0..conditions.len())
        .flat_map(|c| (0..options.seeds).map(move |s| (c, options.first_seed + s)))
        .collect();
    // `collect` keeps the jobs' order whatever the threads' timing.
    let logs: Vec<anyhow::Result<(usize, EpisodeLog)>> = jobs
        .par_iter()
        .map(|&(c, seed)| {
            let config = EpisodeConfig {
                plan: options.plan,
                seed,
                max_seconds: options.max_seconds,
            };
            let log = record_episode(scene, &task, &conditions[c], &Driver::Planner, &config)
                .map_err(|e| e.context(format!("condition {} seed {seed}", conditions[c].name)))?;
            tick();
            Ok((c, log))
        })
        .collect();
    logs.into_iter().collect()
}

/// Infers each condition's weights back from its logs pooled, and each episode's from its
/// log alone (`tick` once per reference plan). Returns the results and every log with its
/// decisions (for [`compare_with_replanning`]).
pub fn infer_back(
    scene: &Arc<Scene>,
    conditions: &[Condition],
    logs: Vec<(usize, EpisodeLog)>,
    options: &RoundTripOptions,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<RoundTrip> {
    let mut decided = Vec::with_capacity(logs.len());
    for (c, log) in logs {
        let origin = format!("{} seed {}", log.condition, log.seed);
        let d = decisions_from_log(&log, &origin, scene, &options.references, tick)?;
        decided.push((c, log, d));
    }
    let mut trips = Vec::new();
    for (c, condition) in conditions.iter().enumerate() {
        let mine: Vec<&(usize, EpisodeLog, LogDecisions)> =
            decided.iter().filter(|(dc, _, _)| *dc == c).collect();
        let pooled_decisions: Vec<DecisionValues> = mine
            .iter()
            .flat_map(|(_, _, d)| d.decisions.iter().cloned())
            .collect();
        let pooled = fit(&pooled_decisions, &options.search).map_err(anyhow::Error::msg)?;
        let weights = true_weights(condition, &options.references);
        let covered = pooled
            .weights
            .iter()
            .zip(&weights)
            .map(|(e, w)| e.low <= *w && *w <= e.high)
            .collect();
        let single = mine
            .iter()
            .map(|(_, log, d)| Ok((log.seed, fit(&d.decisions, &options.search)?)))
            .collect::<Result<Vec<_>, String>>()
            .map_err(anyhow::Error::msg)?;
        trips.push(ConditionTrip {
            condition: condition.name.clone(),
            weights,
            pooled,
            covered,
            single,
        });
    }
    Ok(RoundTrip {
        conditions: trips,
        logs: decided.into_iter().map(|(_, l, d)| (l, d)).collect(),
    })
}

/// A round trip's results, with every log and its decisions.
#[derive(Clone, Debug)]
pub struct RoundTrip {
    pub conditions: Vec<ConditionTrip>,
    pub logs: Vec<(EpisodeLog, LogDecisions)>,
}

impl RoundTrip {
    /// Single episodes with the whole on/off pattern right, and all single episodes.
    pub fn single_pattern_accuracy(&self) -> (usize, usize) {
        self.conditions.iter().fold((0, 0), |(r, a), t| {
            (r + t.single_pattern_correct(), a + t.single.len())
        })
    }

    /// Pooled intervals that contain the true weight, and all of them.
    pub fn coverage(&self) -> (usize, usize) {
        self.conditions.iter().fold((0, 0), |(c, a), t| {
            (
                c + t.covered.iter().filter(|x| **x).count(),
                a + t.covered.len(),
            )
        })
    }
}

/// How well the blended reference plans stand in for re-planning, at weights between the
/// references.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ReplanComparison {
    pub weightings: Vec<Vec<f64>>,
    pub decisions: usize,
    /// Mean |ΔQ| over actions, Q centred per decision: the blend against a re-plan there.
    pub blend_error: f64,
    /// The same between two re-plans with different seeds (the search's own noise).
    pub replan_noise: f64,
    /// Share of decisions whose best action under the blend is a re-plan's best.
    pub blend_agrees: f64,
    /// Share of decisions whose two re-plans agree on the best action.
    pub replans_agree: f64,
}

/// Each root action's value, by name, from one plan.
type RootValues = Vec<(String, f64)>;

/// Centred values of `names` from a plan's root (NaN for an action the plan lacks).
fn centred(values: &[(String, f64)], names: &[String]) -> Vec<f64> {
    let v: Vec<f64> = names
        .iter()
        .map(|n| {
            values
                .iter()
                .find(|(a, _)| a == n)
                .map_or(f64::NAN, |(_, q)| *q)
        })
        .collect();
    let known: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    let mean = known.iter().sum::<f64>() / known.len().max(1) as f64;
    v.iter().map(|x| x - mean).collect()
}

fn argmax(v: &[f64]) -> usize {
    (0..v.len()).filter(|&i| v[i].is_finite()).fold(0, |b, i| {
        if v[i] > v[b] || !v[b].is_finite() {
            i
        } else {
            b
        }
    })
}

/// Sums of the comparison's figures.
#[derive(Default)]
struct Tally {
    error: (f64, usize),
    noise: (f64, usize),
    blend_ok: usize,
    replan_ok: usize,
    cases: usize,
}

impl Tally {
    /// One decision: the blend's centred values and two re-plans'.
    fn add(&mut self, blend: &[f64], c1: &[f64], c2: &[f64]) {
        for (sum, a, b) in [(&mut self.error, blend, c1), (&mut self.noise, c1, c2)] {
            for (x, y) in a.iter().zip(b) {
                if x.is_finite() && y.is_finite() {
                    sum.0 += (x - y).abs();
                    sum.1 += 1;
                }
            }
        }
        self.blend_ok += usize::from(argmax(blend) == argmax(c1));
        self.replan_ok += usize::from(argmax(c2) == argmax(c1));
        self.cases += 1;
    }

    fn finish(self, weightings: &[Vec<f64>], decisions: usize) -> ReplanComparison {
        let mean = |(s, n): (f64, usize)| s / n.max(1) as f64;
        let share = |k: usize| k as f64 / self.cases.max(1) as f64;
        ReplanComparison {
            weightings: weightings.to_vec(),
            decisions,
            blend_error: mean(self.error),
            replan_noise: mean(self.noise),
            blend_agrees: share(self.blend_ok),
            replans_agree: share(self.replan_ok),
        }
    }
}

/// The model with exactly the weights `w` for the inferred terms.
fn model_at(base: &ValuedTask, references: &References, w: &[f64]) -> ValuedTask {
    let virtues = references
        .terms
        .iter()
        .zip(w)
        .filter_map(|(name, x)| crate::virtue::virtue_by_name(name).map(|v| (v, *x)))
        .collect();
    ValuedTask::new(base.task.clone(), virtues)
}

/// One plan's root values at `belief`.
fn root_values(
    model: &ValuedTask,
    sims: u64,
    belief: &crate::pomdp::WeightedParticles<crate::task::TaskState>,
    mut rng: SimRng,
) -> anyhow::Result<RootValues> {
    let d = planner(model, sims)?.decide(belief, &mut rng)?;
    let diag = d
        .diagnostics
        .ok_or_else(|| anyhow::anyhow!("the planner gave no diagnostics"))?;
    Ok(diag
        .actions
        .iter()
        .map(|a| (format!("{:?}", a.action), a.value))
        .collect())
}

/// Re-plans the decisions of `logs` at each of `weightings` (exactly, two seeds) and
/// compares with the blended values of the reference plans. `tick` once per plan.
pub fn compare_with_replanning(
    scene: &Arc<Scene>,
    logs: &[(&EpisodeLog, &LogDecisions)],
    references: &References,
    weightings: &[Vec<f64>],
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<ReplanComparison> {
    let mut tally = Tally::default();
    let mut decisions = 0;
    for (log, decided) in logs {
        let base = checked_model(log, scene)?;
        let beliefs = logged_beliefs(log, scene, &base)?;
        let sims = references.simulations.unwrap_or(log.simulations);
        let root = SimRng::seed_from_u64(log.seed).fork(0x2_4f3e_0000);
        for w in weightings {
            let model = model_at(&base, references, w);
            let plans: Vec<anyhow::Result<[RootValues; 2]>> = (0..decided.decisions.len())
                .into_par_iter()
                .map(|t| {
                    let one = |k: u64| {
                        let v =
                            root_values(&model, sims, &beliefs[t].0, root.fork(k << 32 | t as u64));
                        tick();
                        v
                    };
                    Ok([one(1)?, one(2)?])
                })
                .collect();
            let (mut q, mut corners) = (Vec::new(), Vec::new());
            for (d, plan) in decided.decisions.iter().zip(plans) {
                let [p1, p2] = plan?;
                d.values_under(&references.grid, w, &mut corners, &mut q);
                let named: RootValues = d
                    .actions
                    .iter()
                    .cloned()
                    .zip(q.iter().map(|v| v.0))
                    .collect();
                tally.add(
                    &centred(&named, &d.actions),
                    &centred(&p1, &d.actions),
                    &centred(&p2, &d.actions),
                );
            }
        }
        decisions += decided.decisions.len();
    }
    Ok(tally.finish(weightings, decisions))
}
