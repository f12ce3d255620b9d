//! Dose–response (`virtuesim sweep`): the check's headless episodes over a grid of virtue
//! weights, every grid point on the same seeds (so comparisons are seed-paired), and for each
//! virtue's intended effect the smallest weight at which it holds.
//!
//! Generic: weights are names from the grid, intended effects come from
//! [`crate::virtue::virtue_by_name`]; nothing here knows a particular virtue.
//!
//! A sweep can run in disjoint parts (`--shard K/N`, e.g. one Slurm array task each): the
//! (grid point × seed) list is dealt round-robin, job `i` to part `i mod N + 1`, and each part
//! writes a [`SweepPart`] file; [`merge_parts`] checks that the parts belong to one sweep and
//! cover it, and the outputs are made from the merged rows exactly as from an unsharded run,
//! byte for byte.

use std::fmt::Write as _;
use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::episode::Metrics;
use crate::scene::Scene;
use crate::virtue::{Condition, Direction, VIRTUE_NAMES, virtue_by_name};

use super::run::{ALPHA, CheckOptions, run_episode};
use super::stats::{SignedRank, signed_rank_greater};

/// Most grid points × seeds a sweep accepts.
pub const MAX_SWEEP_EPISODES: u64 = 1_000_000;

/// The minimum effect: the mean seed-paired difference in the intended direction, in the
/// metric's own unit per episode, that an effect needs (besides p < α) to hold.
pub const MIN_EFFECT: f64 = 0.25;

/// Format version of a part file.
pub const PART_FORMAT: u32 = 1;

/// One axis of the grid: `count` evenly spaced weights from `lo` to `hi` inclusive.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub name: String,
    pub values: Vec<f64>,
}

/// The grid: the Cartesian product of its axes (the first axis varies slowest).
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// The specification as given (`name=lo:hi:count,...`), kept to re-read the grid exactly.
    pub spec: String,
    pub axes: Vec<Axis>,
}

impl Grid {
    /// Reads `name=lo:hi:count[,name=lo:hi:count...]`; the names must be known virtues.
    pub fn parse(spec: &str) -> Result<Self, String> {
        let example: Vec<String> = VIRTUE_NAMES.iter().map(|n| format!("{n}=0:8:9")).collect();
        let hint = format!(
            "give --weights as name=lo:hi:count[,name=lo:hi:count...], e.g. {}",
            example.join(",")
        );
        let mut axes: Vec<Axis> = Vec::new();
        if spec.trim().is_empty() {
            return Err(format!("--weights is empty; {hint}"));
        }
        for part in spec.split(',') {
            let part = part.trim();
            let Some((name, range)) = part.split_once('=') else {
                return Err(format!("--weights: `{part}` has no `=`; {hint}"));
            };
            let name = name.trim();
            if virtue_by_name(name).is_none() {
                return Err(format!(
                    "--weights: unknown virtue `{name}`; known virtues: {}",
                    VIRTUE_NAMES.join(", ")
                ));
            }
            if axes.iter().any(|a| a.name == name) {
                return Err(format!("--weights: `{name}` is given twice"));
            }
            let fields: Vec<&str> = range.split(':').map(str::trim).collect();
            let [lo, hi, count] = fields[..] else {
                return Err(format!(
                    "--weights: `{part}` is not name=lo:hi:count (three fields after `=`, {} given); {hint}",
                    fields.len()
                ));
            };
            let number = |what: &str, s: &str| -> Result<f64, String> {
                s.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite() && *x >= 0.0)
                    .ok_or_else(|| {
                        format!(
                            "--weights: the {what} of `{part}`, `{s}`, is not a finite number ≥ 0"
                        )
                    })
            };
            let (lo, hi) = (number("lowest weight", lo)?, number("highest weight", hi)?);
            let count: usize = count.parse().map_err(|_| {
                format!("--weights: the count of `{part}`, `{count}`, is not a whole number ≥ 1")
            })?;
            if count == 0 {
                return Err(format!(
                    "--weights: the count of `{part}` is 0; give at least 1"
                ));
            }
            if hi < lo {
                return Err(format!(
                    "--weights: in `{part}` the highest weight {hi} is below the lowest {lo}"
                ));
            }
            if count == 1 && hi != lo {
                return Err(format!(
                    "--weights: `{part}` asks for one weight between {lo} and {hi}; give a count ≥ 2, or lo = hi"
                ));
            }
            let values = (0..count)
                .map(|i| {
                    if i + 1 == count {
                        hi
                    } else {
                        lo + (hi - lo) * i as f64 / (count - 1) as f64
                    }
                })
                .collect();
            axes.push(Axis {
                name: name.to_string(),
                values,
            });
        }
        Ok(Self {
            spec: spec.to_string(),
            axes,
        })
    }

    /// Grid points.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value index on each axis of point `p`.
    pub fn indices(&self, mut p: usize) -> Vec<usize> {
        let mut idx = vec![0; self.axes.len()];
        for (a, axis) in self.axes.iter().enumerate().rev() {
            idx[a] = p % axis.values.len();
            p /= axis.values.len();
        }
        idx
    }

    /// The point with value indices `idx`.
    pub fn point(&self, idx: &[usize]) -> usize {
        self.axes
            .iter()
            .zip(idx)
            .fold(0, |p, (axis, &i)| p * axis.values.len() + i)
    }

    /// The weights of point `p`, in grid order.
    pub fn weights(&self, p: usize) -> Vec<(String, f64)> {
        self.axes
            .iter()
            .zip(self.indices(p))
            .map(|(a, i)| (a.name.clone(), a.values[i]))
            .collect()
    }

    /// Point `p` as a condition (every known virtue, 0 where the grid does not name it).
    pub fn condition(&self, p: usize) -> Condition {
        let w = self.weights(p);
        let weights: Vec<(String, f64)> = VIRTUE_NAMES
            .iter()
            .map(|n| {
                let x = w.iter().find(|(m, _)| m == n).map_or(0.0, |(_, x)| *x);
                (n.to_string(), x)
            })
            .collect();
        let name = w
            .iter()
            .map(|(n, x)| format!("{n}{x}"))
            .collect::<Vec<_>>()
            .join("_");
        Condition {
            name,
            label: String::new(),
            weights,
            path: std::path::PathBuf::new(),
        }
    }

    /// Axis indices sorted by name (the CSV's `weight_<name>` column order).
    fn by_name(&self) -> Vec<usize> {
        let mut order: Vec<usize> = (0..self.axes.len()).collect();
        order.sort_by(|&a, &b| self.axes[a].name.cmp(&self.axes[b].name));
        order
    }
}

/// `K/N` (1-based, K ≤ N).
pub fn parse_shard(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--shard `{s}` is not K/N with 1 ≤ K ≤ N (e.g. 2/4)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (k, n): (u32, u32) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// What identifies a sweep: every part of one sweep has the same header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepHeader {
    pub format: u32,
    pub program_version: String,
    pub scene: String,
    /// The scene file as given to `sweep` (for the command that reruns a part).
    pub scene_path: String,
    pub scene_hash: String,
    /// The grid as given to `--weights`.
    pub weights: String,
    pub first_seed: u64,
    pub seeds: u64,
    pub sims: u64,
    pub max_seconds: f64,
    /// N of `--shard K/N` (1: unsharded).
    pub shards: u32,
}

impl SweepHeader {
    /// The header of a sweep of `grid` on `scene` with `options`.
    pub fn new(scene: &Scene, grid: &Grid, options: &CheckOptions, shards: u32) -> Self {
        Self {
            format: PART_FORMAT,
            program_version: env!("CARGO_PKG_VERSION").into(),
            scene: scene.file.name.clone(),
            scene_path: scene.path.display().to_string(),
            scene_hash: scene.hash.clone(),
            weights: grid.spec.clone(),
            first_seed: options.first_seed,
            seeds: options.seeds,
            sims: options.plan.simulations,
            max_seconds: options.max_seconds,
            shards,
        }
    }

    /// The grid it names.
    pub fn grid(&self) -> Result<Grid, String> {
        Grid::parse(&self.weights)
    }

    /// The (grid point, seed) jobs of the whole sweep, in output order.
    pub fn jobs(&self, grid: &Grid) -> Vec<(usize, u64)> {
        (0..grid.len())
            .flat_map(|p| (0..self.seeds).map(move |s| (p, self.first_seed + s)))
            .collect()
    }

    /// The command that runs part `k` alone, writing into `out`.
    pub fn rerun_command(&self, k: u32, out: &str) -> String {
        format!(
            "virtuesim sweep --scene {} --weights {} --seeds {} --first-seed {} --sims {} --max-seconds {} --shard {k}/{} --out {out}",
            self.scene_path,
            self.weights,
            self.seeds,
            self.first_seed,
            self.sims,
            self.max_seconds,
            self.shards
        )
    }

    /// Names of the fields in which `other` differs from this header.
    pub fn differences(&self, other: &Self) -> Vec<&'static str> {
        let mut d = Vec::new();
        let mut check = |same: bool, name: &'static str| {
            if !same {
                d.push(name);
            }
        };
        check(self.format == other.format, "format");
        check(
            self.program_version == other.program_version,
            "program_version",
        );
        check(self.scene == other.scene, "scene");
        check(self.scene_path == other.scene_path, "scene_path");
        check(self.scene_hash == other.scene_hash, "scene_hash");
        check(self.weights == other.weights, "weights");
        check(self.first_seed == other.first_seed, "first_seed");
        check(self.seeds == other.seeds, "seeds");
        check(self.sims == other.sims, "sims");
        check(
            self.max_seconds.to_bits() == other.max_seconds.to_bits(),
            "max_seconds",
        );
        check(self.shards == other.shards, "shards");
        d
    }
}

/// One episode of a sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepRow {
    /// The grid point (see [`Grid::indices`]).
    pub point: usize,
    pub seed: u64,
    pub metrics: Metrics,
}

/// The file one part of a sharded sweep writes (`part-K-of-N.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepPart {
    pub header: SweepHeader,
    /// K of `--shard K/N`.
    pub shard: u32,
    pub rows: Vec<SweepRow>,
}

/// The file name of part `k` of `n`.
pub fn part_file_name(k: u32, n: u32) -> String {
    format!("part-{k}-of-{n}.json")
}

/// Runs the jobs of part `shard` = (K, N) of the sweep (all of them for (1, 1)), in parallel;
/// `tick` is called once per finished episode. Rows come back in the jobs' order.
pub fn run_sweep(
    scene: Arc<Scene>,
    grid: &Grid,
    options: &CheckOptions,
    shard: (u32, u32),
    tick: &(dyn Fn() + Sync),
) -> anyhow::Result<Vec<SweepRow>> {
    let header = SweepHeader::new(&scene, grid, options, shard.1);
    let first = crate::episode::EpisodeConfig {
        plan: options.plan,
        seed: options.first_seed,
        max_seconds: options.max_seconds,
    };
    // The grid's points differ in their weights alone by construction; the proof runs on
    // its two corners (lowest and highest weights), each proof costs a task model.
    let corners = [grid.condition(0), grid.condition(grid.len() - 1)];
    crate::episode::preflight_value_neutral(&scene, &corners, &first)?;
    let task = Arc::new(crate::episode::task_model(&scene)?);
    let jobs: Vec<(usize, u64)> = shard_jobs(&header.jobs(grid), shard);
    let conditions: Vec<Condition> = (0..grid.len()).map(|p| grid.condition(p)).collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()?;
    let results: Vec<anyhow::Result<SweepRow>> = pool.install(|| {
        jobs.par_iter()
            .map(|&(p, seed)| {
                let metrics =
                    run_episode(&scene, &task, &conditions[p], options, seed).map_err(|e| {
                        e.context(format!("weights {} seed {seed}", conditions[p].name))
                    })?;
                tick();
                Ok(SweepRow {
                    point: p,
                    seed,
                    metrics,
                })
            })
            .collect()
    });
    results.into_iter().collect()
}

/// The jobs of part (K, N): job `i` belongs to part `i mod N + 1`.
pub fn shard_jobs(jobs: &[(usize, u64)], (k, n): (u32, u32)) -> Vec<(usize, u64)> {
    jobs.iter()
        .enumerate()
        .filter(|(i, _)| (*i as u64) % n as u64 == (k - 1) as u64)
        .map(|(_, j)| *j)
        .collect()
}

/// Why parts cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{0}: {1}")]
    Unreadable(String, String),
    #[error("{0} is a part of another sweep than {1} (they differ in {2})")]
    OtherSweep(String, String, String),
    #[error("{0}: part {1} of {2} is not a part of this sweep (its parts are 1 to {2})")]
    OutOfRange(String, u32, u32),
    #[error("{0} and {1} are both part {2} of {3}; give each part once")]
    Duplicate(String, String, u32, u32),
    #[error("missing part{}: {}; rerun {}:\n{}", if .0.len() == 1 { "" } else { "s" }, .0.iter().map(|(k, _)| k.to_string()).collect::<Vec<_>>().join(", "), if .0.len() == 1 { "it" } else { "each" }, .0.iter().map(|(_, c)| format!("    {c}")).collect::<Vec<_>>().join("\n"))]
    Missing(Vec<(u32, String)>),
    #[error(
        "{0}: part {1} of {2} does not hold the episodes of that part ({3}); rerun it:\n    {4}"
    )]
    WrongRows(String, u32, u32, String, String),
}

/// Checks that `parts` (with the names they were read from) are every part of one sweep,
/// each once, and returns the header (as of an unsharded run) and every row in output order.
/// `out` names the folder in the commands suggested for missing parts.
pub fn merge_parts(
    parts: &[(String, SweepPart)],
    out: &str,
) -> Result<(SweepHeader, Grid, Vec<SweepRow>), MergeError> {
    let Some((first_name, first)) = parts.first() else {
        return Err(MergeError::Unreadable(
            "merge".into(),
            "no part files given".into(),
        ));
    };
    let header = &first.header;
    let grid = header
        .grid()
        .map_err(|e| MergeError::Unreadable(first_name.clone(), e))?;
    let n = header.shards;
    let mut seen: Vec<Option<&str>> = vec![None; n as usize];
    for (name, part) in parts {
        let diff = header.differences(&part.header);
        if !diff.is_empty() {
            return Err(MergeError::OtherSweep(
                name.clone(),
                first_name.clone(),
                diff.join(", "),
            ));
        }
        if part.shard == 0 || part.shard > n {
            return Err(MergeError::OutOfRange(name.clone(), part.shard, n));
        }
        let slot = &mut seen[part.shard as usize - 1];
        if let Some(other) = slot {
            return Err(MergeError::Duplicate(
                other.to_string(),
                name.clone(),
                part.shard,
                n,
            ));
        }
        *slot = Some(name);
    }
    let missing: Vec<(u32, String)> = (1..=n)
        .filter(|k| seen[*k as usize - 1].is_none())
        .map(|k| (k, header.rerun_command(k, out)))
        .collect();
    if !missing.is_empty() {
        return Err(MergeError::Missing(missing));
    }
    let jobs = header.jobs(&grid);
    let mut rows: Vec<Option<SweepRow>> = vec![None; jobs.len()];
    for (name, part) in parts {
        let expected = shard_jobs(&jobs, (part.shard, n));
        let got: Vec<(usize, u64)> = part.rows.iter().map(|r| (r.point, r.seed)).collect();
        if got != expected {
            return Err(MergeError::WrongRows(
                name.clone(),
                part.shard,
                n,
                format!("{} episodes, {} expected", got.len(), expected.len()),
                header.rerun_command(part.shard, out),
            ));
        }
        for (j, row) in part.rows.iter().enumerate() {
            let i = (part.shard as usize - 1) + j * n as usize;
            rows[i] = Some(row.clone());
        }
    }
    let mut whole = header.clone();
    whole.shards = 1;
    Ok((whole, grid, rows.into_iter().flatten().collect()))
}

/// The rows as `sweep.csv`: scene, seed, a `weight_<name>` column per axis (sorted by name),
/// then every metric in [`Metrics::NAMES`] order and coding.
pub fn sweep_csv(scene: &str, grid: &Grid, rows: &[SweepRow]) -> String {
    let order = grid.by_name();
    let mut s = String::from("scene,seed");
    for &a in &order {
        let _ = write!(s, ",weight_{}", grid.axes[a].name);
    }
    let _ = writeln!(s, ",{}", Metrics::NAMES.join(","));
    for r in rows {
        let idx = grid.indices(r.point);
        let _ = write!(s, "{scene},{}", r.seed);
        for &a in &order {
            let _ = write!(s, ",{}", grid.axes[a].values[idx[a]]);
        }
        let _ = writeln!(s, ",{}", r.metrics.csv_fields().join(","));
    }
    s
}

/// The dose–response of one intended effect in one context (the other weights fixed).
#[derive(Clone, Debug, PartialEq)]
pub struct Threshold {
    pub virtue: String,
    pub metric: String,
    pub direction: Direction,
    /// The weight every level is compared with: the axis's lowest (normally 0).
    pub baseline: f64,
    /// The other axes' weights, in grid order.
    pub context: Vec<(String, f64)>,
    /// Per weight above the baseline: (weight, test, mean paired difference in the intended
    /// direction, holds).
    pub levels: Vec<(f64, SignedRank, f64, bool)>,
}

impl Threshold {
    /// The smallest weight at which the effect holds.
    pub fn threshold(&self) -> Option<f64> {
        self.levels.iter().find(|l| l.3).map(|l| l.0)
    }
}

/// Whether a seed-paired comparison shows the effect: the one-sided signed-rank test gives
/// p < [`ALPHA`], it has enough non-zero pairs to be able to (α·2^n > 1, as in the check),
/// and the mean difference in the intended direction is at least [`MIN_EFFECT`].
pub fn holds(test: &SignedRank, mean_difference: f64) -> bool {
    ALPHA * (1u64 << test.n.min(63)) as f64 > 1.0 && test.p < ALPHA && mean_difference >= MIN_EFFECT
}

/// For every axis, every intended effect of its virtue and every combination of the other
/// axes' weights: each weight above the axis's lowest tested against the lowest, seed-paired.
pub fn thresholds(grid: &Grid, rows: &[SweepRow]) -> Vec<Threshold> {
    // metrics[point][seed order]
    let mut by_point: Vec<Vec<&SweepRow>> = vec![Vec::new(); grid.len()];
    for r in rows {
        by_point[r.point].push(r);
    }
    let mut out = Vec::new();
    for (a, axis) in grid.axes.iter().enumerate() {
        let Some(virtue) = virtue_by_name(&axis.name) else {
            continue;
        };
        let others: Vec<usize> = (0..grid.axes.len()).filter(|&b| b != a).collect();
        let contexts: usize = others.iter().map(|&b| grid.axes[b].values.len()).product();
        for effect in virtue.intended_effects() {
            let Some(m) = Metrics::NAMES.iter().position(|n| *n == effect.metric) else {
                continue;
            };
            let sign = match effect.direction {
                Direction::Higher => 1.0,
                Direction::Lower => -1.0,
            };
            for c in 0..contexts {
                // The context's value index on each other axis (the last varies fastest).
                let mut idx = vec![0; grid.axes.len()];
                let mut rest = c;
                for &b in others.iter().rev() {
                    idx[b] = rest % grid.axes[b].values.len();
                    rest /= grid.axes[b].values.len();
                }
                let base = grid.point(&idx);
                let mut levels = Vec::new();
                for level in 1..axis.values.len() {
                    idx[a] = level;
                    let p = grid.point(&idx);
                    let diffs: Vec<f64> = by_point[p]
                        .iter()
                        .filter_map(|r| {
                            by_point[base]
                                .iter()
                                .find(|b| b.seed == r.seed)
                                .map(|b| sign * (r.metrics.values()[m] - b.metrics.values()[m]))
                        })
                        .collect();
                    let test = signed_rank_greater(&diffs);
                    let mean = if diffs.is_empty() {
                        0.0
                    } else {
                        diffs.iter().sum::<f64>() / diffs.len() as f64
                    };
                    // (+ 0.0: no "-0" in the files when nothing differs.)
                    let mean = mean + 0.0;
                    levels.push((axis.values[level], test, mean, holds(&test, mean)));
                }
                idx[a] = 0;
                out.push(Threshold {
                    virtue: axis.name.clone(),
                    metric: effect.metric.to_string(),
                    direction: effect.direction,
                    baseline: axis.values[0],
                    context: others
                        .iter()
                        .map(|&b| (grid.axes[b].name.clone(), grid.axes[b].values[idx[b]]))
                        .collect(),
                    levels,
                });
            }
        }
    }
    out
}

fn direction_name(d: Direction) -> &'static str {
    match d {
        Direction::Higher => "higher",
        Direction::Lower => "lower",
    }
}

/// The thresholds as `thresholds.csv` (see docs/data.md).
pub fn thresholds_csv(scene: &str, grid: &Grid, seeds: u64, t: &[Threshold]) -> String {
    let order = grid.by_name();
    let mut s = String::from("scene,virtue,metric,direction,baseline_weight");
    for &a in &order {
        let _ = write!(s, ",weight_{}", grid.axes[a].name);
    }
    s.push_str(",seeds,threshold_weight,p,mean_difference,holds_at\n");
    for th in t {
        let _ = write!(
            s,
            "{scene},{},{},{},{}",
            th.virtue,
            th.metric,
            direction_name(th.direction),
            th.baseline
        );
        for &a in &order {
            let name = &grid.axes[a].name;
            match th.context.iter().find(|(n, _)| n == name) {
                Some((_, w)) => {
                    let _ = write!(s, ",{w}");
                }
                None => s.push(','),
            }
        }
        // The figures at the threshold, or at the largest weight when none holds.
        let at = th.levels.iter().find(|l| l.3).or(th.levels.last());
        let holds_at: Vec<String> = th
            .levels
            .iter()
            .filter(|l| l.3)
            .map(|l| l.0.to_string())
            .collect();
        let _ = writeln!(
            s,
            ",{seeds},{},{},{},{}",
            th.threshold().map(|w| w.to_string()).unwrap_or_default(),
            at.map(|l| format!("{:.6}", l.1.p)).unwrap_or_default(),
            at.map(|l| format!("{:.4}", l.2)).unwrap_or_default(),
            holds_at.join(";")
        );
    }
    s
}

/// The thresholds as a Markdown table (for the terminal).
pub fn thresholds_table(t: &[Threshold]) -> String {
    let mut s = String::from(
        "| virtue | intended effect | other weights | smallest weight at which it holds | p there | mean paired difference |\n|---|---|---|---:|---:|---:|\n",
    );
    for th in t {
        let context = if th.context.is_empty() {
            "–".to_string()
        } else {
            th.context
                .iter()
                .map(|(n, w)| format!("{n} {w}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let at = th.levels.iter().find(|l| l.3);
        let _ = writeln!(
            s,
            "| {} | {} {} | {context} | {} | {} | {} |",
            th.virtue,
            th.metric,
            direction_name(th.direction),
            th.threshold()
                .map(|w| w.to_string())
                .unwrap_or_else(|| "none".into()),
            at.map(|l| format!("{:.4}", l.1.p)).unwrap_or_default(),
            at.map(|l| format!("{:.2}", l.2)).unwrap_or_default(),
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    // Value-neutral: the virtues are taken from VIRTUE_NAMES, not named here.
    fn names() -> (&'static str, &'static str) {
        (VIRTUE_NAMES[0], VIRTUE_NAMES[1])
    }

    #[test]
    fn grids_are_evenly_spaced_and_inclusive() {
        let (a, b) = names();
        let g = Grid::parse(&format!("{a}=0:8:9,{b}=0:40:5")).unwrap();
        assert_eq!(
            g.axes[0].values,
            (0..9).map(|i| i as f64).collect::<Vec<_>>()
        );
        assert_eq!(g.axes[1].values, vec![0.0, 10.0, 20.0, 30.0, 40.0]);
        assert_eq!(g.len(), 45);
        for p in 0..g.len() {
            assert_eq!(g.point(&g.indices(p)), p);
        }
        assert_eq!(g.weights(6), vec![(a.into(), 1.0), (b.into(), 10.0)]);
        assert_eq!(
            Grid::parse(&format!("{b}=3:3:1")).unwrap().axes[0].values,
            vec![3.0]
        );
    }

    #[test]
    fn malformed_grids_are_refused_with_the_reason() {
        let (a, b) = names();
        let known = format!("known virtues: {}", VIRTUE_NAMES.join(", "));
        for (spec, says) in [
            (format!("{a}=0:8"), "three fields"),
            (format!("{b}=a:b:c"), "not a finite number"),
            (format!("{b}=0:4:0"), "is 0"),
            ("kindness=0:1:2".to_string(), known.as_str()),
            (format!("{b}=4:1:3"), "below"),
            (format!("{b}=0:1:2,{b}=0:1:2"), "twice"),
            (b.to_string(), "no `=`"),
            (format!("{b}=0:1:1.5"), "whole number"),
            (format!("{b}=-1:1:3"), "≥ 0"),
        ] {
            let e = Grid::parse(&spec).expect_err(&spec);
            assert!(e.contains(says), "{spec}: {e}");
        }
    }

    #[test]
    fn shards_parse_and_partition_the_jobs() {
        assert_eq!(parse_shard("2/4"), Ok((2, 4)));
        for bad in ["3/2", "0/2", "1", "a/b", "1/0"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
        let jobs: Vec<(usize, u64)> = (0..7).map(|i| (i, 1)).collect();
        let mut all: Vec<(usize, u64)> = (1..=3).flat_map(|k| shard_jobs(&jobs, (k, 3))).collect();
        all.sort();
        assert_eq!(all, jobs);
    }

    #[test]
    fn a_threshold_is_the_smallest_weight_with_a_significant_paired_effect() {
        let (a, _) = names();
        let effect = virtue_by_name(a).unwrap().intended_effects()[0];
        let m = Metrics::NAMES
            .iter()
            .position(|n| *n == effect.metric)
            .unwrap();
        let step = match effect.direction {
            Direction::Higher => 1.0,
            Direction::Lower => -1.0,
        };
        let g = Grid::parse(&format!("{a}=0:2:3")).unwrap();
        // The metric set through its JSON form (a count: 5 ± 1).
        let row = |point: usize, seed: u64, change: f64| {
            let mut v = serde_json::to_value(Metrics {
                duration_s: 10.0,
                ..Metrics::default()
            })
            .unwrap();
            v[effect.metric] = serde_json::json!((5.0 + change) as u32);
            SweepRow {
                point,
                seed,
                metrics: serde_json::from_value(v).unwrap(),
            }
        };
        // Weight 1 moves the metric as intended in 3 of 10 seeds (3 non-zero pairs: the test
        // cannot reach p < 0.05), weight 2 in every seed.
        let mut rows = Vec::new();
        for s in 1..=10 {
            rows.push(row(0, s, 0.0));
            rows.push(row(1, s, if s <= 3 { step } else { 0.0 }));
            rows.push(row(2, s, step));
        }
        assert_eq!(rows[2].metrics.values()[m], 5.0 + step);
        let t = thresholds(&g, &rows);
        let th = t.iter().find(|t| t.metric == effect.metric).unwrap();
        assert!(!th.levels[0].3, "{:?}", th.levels[0]);
        assert_eq!(th.threshold(), Some(2.0));
        let csv = thresholds_csv("s", &g, 10, &t);
        assert!(
            csv.contains(&format!("s,{a},{},", effect.metric)) && csv.contains(",,10,2,"),
            "{csv}"
        );
    }
}
