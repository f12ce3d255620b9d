//! The manipulation check: N headless episodes per condition in parallel, each metric
//! summarised per condition, each virtue's intended effects tested (on vs off), and the
//! conditions' distinguishability from behaviour (cross-validated confusion matrix).

use std::sync::Arc;

use rayon::prelude::*;

use crate::episode::{Driver, EpisodeConfig, Metrics, PlanConfig, run_study_episode};
use crate::scene::Scene;
use crate::virtue::{Condition, Direction, VIRTUE_NAMES, ValuedTask, virtue_by_name};

use super::classify::{Confusion, nearest_centroid_cv};
use super::stats::{
    MannWhitney, SignedRank, Summary, cohens_d, mann_whitney_greater, signed_rank_greater,
    summarise,
};

/// Significance level of each one-sided effect test.
pub const ALPHA: f64 = 0.05;

/// Folds of the cross-validated classifier.
pub const FOLDS: usize = 5;

/// Settings of a check.
#[derive(Clone, Debug)]
pub struct CheckOptions {
    /// Episodes per condition; seeds `first_seed ..< first_seed + seeds`.
    pub seeds: u64,
    pub first_seed: u64,
    pub plan: PlanConfig,
    pub max_seconds: f64,
    /// Worker threads; 0: every core.
    pub threads: usize,
}

impl Default for CheckOptions {
    fn default() -> Self {
        Self {
            seeds: 50,
            first_seed: 1,
            plan: PlanConfig::default(),
            max_seconds: 90.0,
            threads: 0,
        }
    }
}

/// One episode's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeResult {
    pub condition: usize,
    pub seed: u64,
    pub metrics: Metrics,
}

/// One condition's metrics summarised, in [`Metrics::NAMES`] order.
#[derive(Clone, Debug, PartialEq)]
pub struct ConditionSummary {
    pub name: String,
    pub weights: Vec<(String, f64)>,
    pub metrics: Vec<Summary>,
}

/// The test of one intended effect of one virtue.
#[derive(Clone, Debug, PartialEq)]
pub struct EffectTest {
    pub virtue: String,
    pub metric: String,
    pub direction: Direction,
    /// Conditions with the virtue on (weight > 0) and off.
    pub on: Vec<String>,
    pub off: Vec<String>,
    pub on_summary: Summary,
    pub off_summary: Summary,
    /// The one-sided test in the intended direction; `None` if untestable (no condition
    /// with the virtue on, or none with it off, the metric the same in every episode, or
    /// too few non-zero pairs for the test to reach p < α).
    pub test: Option<EffectStatistic>,
    /// Cohen's d of on over off in the intended direction (positive: as intended).
    pub cohens_d: f64,
    pub holds: bool,
}

/// How an intended effect was tested.
#[derive(Clone, Debug, PartialEq)]
pub enum EffectStatistic {
    /// Wilcoxon signed-rank on seed-paired differences between conditions that differ only
    /// in this virtue's weight (the 2×2's rows or columns): the conditions share seeds, so
    /// the seed's share of the variation cancels.
    Paired {
        pairs: Vec<(String, String)>,
        test: SignedRank,
    },
    /// No such pairs: Mann–Whitney U, conditions pooled by virtue on/off.
    Unpaired(MannWhitney),
}

impl EffectStatistic {
    pub fn p(&self) -> f64 {
        match self {
            EffectStatistic::Paired { test, .. } => test.p,
            EffectStatistic::Unpaired(t) => t.p,
        }
    }
}

/// `sign`·(metric `m` of the first condition − of the second) for every seed both ran, over
/// `pairs` of conditions.
fn paired_differences(
    episodes: &[EpisodeResult],
    pairs: &[(usize, usize)],
    m: usize,
    sign: f64,
) -> Vec<f64> {
    let mut diffs = Vec::new();
    for &(i, j) in pairs {
        for e in episodes.iter().filter(|e| e.condition == i) {
            if let Some(f) = episodes
                .iter()
                .find(|f| f.condition == j && f.seed == e.seed)
            {
                diffs.push(sign * (e.metrics.values()[m] - f.metrics.values()[m]));
            }
        }
    }
    diffs
}

/// For each condition with `virtue` on, the one with it off and every other weight equal;
/// `None` unless every condition with it on has such a partner.
fn partners(
    conditions: &[Condition],
    virtue: &str,
    on: &[usize],
    off: &[usize],
) -> Option<Vec<(usize, usize)>> {
    on.iter()
        .map(|&i| {
            off.iter()
                .copied()
                .find(|&j| {
                    VIRTUE_NAMES
                        .iter()
                        .filter(|v| **v != virtue)
                        .all(|v| conditions[i].weight(v) == conditions[j].weight(v))
                })
                .map(|j| (i, j))
        })
        .collect()
}

/// Everything a check found.
#[derive(Clone, Debug)]
pub struct CheckReport {
    /// The scene's name.
    pub scene: String,
    pub options: CheckOptions,
    pub conditions: Vec<ConditionSummary>,
    pub episodes: Vec<EpisodeResult>,
    pub effects: Vec<EffectTest>,
    pub confusion: Confusion,
    pub wall_s: f64,
}

impl CheckReport {
    /// Every testable intended effect holds (and at least one was testable).
    pub fn passed(&self) -> bool {
        let testable: Vec<&EffectTest> = self.effects.iter().filter(|e| e.test.is_some()).collect();
        !testable.is_empty() && testable.iter().all(|e| e.holds)
    }
}

/// Metrics the classifier uses: everything an observer of the episode could count, but not
/// the episode's length, nor the diagnostic count of false claims without a motive.
pub const NOT_FEATURES: [&str; 2] = ["duration_s", "false_claims_without_motive"];

fn features(m: &Metrics) -> Vec<f64> {
    let v = m.values();
    Metrics::NAMES
        .iter()
        .zip(v)
        .filter(|(n, _)| !NOT_FEATURES.contains(n))
        .map(|(_, x)| x)
        .collect()
}

/// One headless episode of `condition` on `seed`, exactly as the check runs it (the planner
/// with `options.plan`, cut at `options.max_seconds`); `task` is the scene's task model
/// ([`crate::episode::task_model`]). The sweep runs its episodes through this too.
pub fn run_episode(
    scene: &Arc<Scene>,
    task: &Arc<crate::task::TaskModel>,
    condition: &Condition,
    options: &CheckOptions,
    seed: u64,
) -> anyhow::Result<Metrics> {
    let model = ValuedTask::new(task.clone(), condition.virtues());
    let config = EpisodeConfig {
        plan: options.plan,
        seed,
        max_seconds: options.max_seconds,
    };
    let run = run_study_episode(scene.clone(), &model, &Driver::Planner, &config, |_, _| {})?;
    Ok(run.metrics)
}

/// Runs the check. `tick` is called once per finished episode (from worker threads).
pub fn run_check(
    scene: Arc<Scene>,
    conditions: &[Condition],
    options: &CheckOptions,
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<CheckReport> {
    let started = std::time::Instant::now();
    let first = EpisodeConfig {
        plan: options.plan,
        seed: options.first_seed,
        max_seconds: options.max_seconds,
    };
    crate::episode::preflight_value_neutral(&scene, conditions, &first)?;
    let task = Arc::new(crate::episode::task_model(&scene)?);
    let jobs: Vec<(usize, u64)> = (0..conditions.len())
        .flat_map(|c| (0..options.seeds).map(move |s| (c, options.first_seed + s)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()?;
    // `collect` keeps the jobs' order whatever the threads' timing.
    let results: Vec<anyhow::Result<EpisodeResult>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(c, seed)| {
                let metrics =
                    run_episode(&scene, &task, &conditions[c], options, seed).map_err(|e| {
                        e.context(format!("condition {} seed {seed}", conditions[c].name))
                    })?;
                tick();
                Ok(EpisodeResult {
                    condition: c,
                    seed,
                    metrics,
                })
            })
            .collect()
    });
    let episodes: Vec<EpisodeResult> = results.into_iter().collect::<anyhow::Result<_>>()?;

    // Metric `m` of every episode of the conditions `cs`.
    let column = |cs: &[usize], m: usize| -> Vec<f64> {
        episodes
            .iter()
            .filter(|e| cs.contains(&e.condition))
            .map(|e| e.metrics.values()[m])
            .collect()
    };
    let summaries: Vec<ConditionSummary> = conditions
        .iter()
        .enumerate()
        .map(|(i, c)| ConditionSummary {
            name: c.name.clone(),
            weights: c.weights.clone(),
            metrics: (0..Metrics::NAMES.len())
                .map(|m| summarise(&column(&[i], m)))
                .collect(),
        })
        .collect();

    let mut effects = Vec::new();
    for name in VIRTUE_NAMES {
        let Some(virtue) = virtue_by_name(name) else {
            continue;
        };
        let (on, off): (Vec<usize>, Vec<usize>) =
            (0..conditions.len()).partition(|&i| conditions[i].weight(name) > 0.0);
        for effect in virtue.intended_effects() {
            let Some(m) = Metrics::NAMES.iter().position(|n| *n == effect.metric) else {
                anyhow::bail!(
                    "the {name} virtue names a metric episodes do not have: {}",
                    effect.metric
                );
            };
            let (a, b) = (column(&on, m), column(&off, m));
            let sign = match effect.direction {
                Direction::Higher => 1.0,
                Direction::Lower => -1.0,
            };
            // A metric that is the same in every episode of both groups carries no evidence
            // either way: untestable, not failed (issue 15: an effect failed the check with 0
            // against 0 once no condition showed the behaviour at all).
            let constant = a
                .iter()
                .chain(&b)
                .all(|x| a.first().or(b.first()).is_some_and(|y| x == y));
            let test = (!on.is_empty() && !off.is_empty() && !constant)
                .then(|| match partners(conditions, name, &on, &off) {
                    Some(pairs) => {
                        let diffs = paired_differences(&episodes, &pairs, m, sign);
                        let test = signed_rank_greater(&diffs);
                        // With n non-zero pairs the smallest one-sided p the signed-rank
                        // test can give is 2^-n: with 2^-n ≥ α it cannot show the effect
                        // whatever the data, so the effect is untestable, not failed
                        // (issue 15: a behaviour seen in 2 of 200 episodes with the virtue
                        // off failed the check at p = 0.17).
                        (ALPHA * (1u64 << test.n.min(63)) as f64 > 1.0).then(|| {
                            EffectStatistic::Paired {
                                pairs: pairs
                                    .iter()
                                    .map(|&(i, j)| {
                                        (conditions[i].name.clone(), conditions[j].name.clone())
                                    })
                                    .collect(),
                                test,
                            }
                        })
                    }
                    None => Some(EffectStatistic::Unpaired(match effect.direction {
                        Direction::Higher => mann_whitney_greater(&a, &b),
                        Direction::Lower => mann_whitney_greater(&b, &a),
                    })),
                })
                .flatten();
            effects.push(EffectTest {
                virtue: name.to_string(),
                metric: effect.metric.to_string(),
                direction: effect.direction,
                on: on.iter().map(|&i| conditions[i].name.clone()).collect(),
                off: off.iter().map(|&i| conditions[i].name.clone()).collect(),
                on_summary: summarise(&a),
                off_summary: summarise(&b),
                cohens_d: sign * cohens_d(&a, &b),
                holds: test.as_ref().is_some_and(|t| t.p() < ALPHA),
                test,
            });
        }
    }

    let labels: Vec<String> = conditions.iter().map(|c| c.name.clone()).collect();
    let samples: Vec<(usize, Vec<f64>)> = episodes
        .iter()
        .map(|e| (e.condition, features(&e.metrics)))
        .collect();
    let confusion = nearest_centroid_cv(&labels, &samples, FOLDS);
    Ok(CheckReport {
        scene: scene.file.name.clone(),
        options: options.clone(),
        conditions: summaries,
        episodes,
        effects,
        confusion,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
