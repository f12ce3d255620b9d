//! The POMDP benchmark: Tiger and RockSample(7,8) with both planners, as called by
//! `virtuesim bench pomdp`.

use crate::pomdp::belief::{ParticleFilter, WeightedParticles};
use crate::pomdp::error::PomdpError;
use crate::pomdp::model::Pomdp;
use crate::pomdp::planner::Budget;
use crate::pomdp::planner::pft_dpw::{PftDpwConfig, Pftdpw};
use crate::pomdp::planner::pomcp::{Pomcp, PomcpConfig};
use crate::pomdp::policy::{Decision, Policy};
use crate::pomdp::problems::rock_sample::{RockRolloutMode, RockSample, RockSampleRollout};
use crate::pomdp::problems::tiger::{
    Tiger, TigerAction, TigerObservation, TigerRollout, TigerState,
};
use crate::pomdp::simulate::{Simulator, mean_and_se};
use crate::rng::SimRng;
use serde::Serialize;
use std::fmt;
use std::time::Duration;

/// Which planners to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum PlannerKind {
    Pomcp,
    PftDpw,
}

impl PlannerKind {
    pub fn name(&self) -> &'static str {
        match self {
            Self::Pomcp => "pomcp",
            Self::PftDpw => "pft-dpw",
        }
    }
}

impl std::str::FromStr for PlannerKind {
    type Err = PomdpError;
    fn from_str(s: &str) -> Result<Self, PomdpError> {
        match s.to_ascii_lowercase().as_str() {
            "pomcp" => Ok(Self::Pomcp),
            "pft-dpw" | "pftdpw" | "pft" => Ok(Self::PftDpw),
            other => Err(PomdpError::InvalidConfig(format!(
                "unknown planner {other:?}"
            ))),
        }
    }
}

/// Benchmark settings. `Default` meets the minimums (1000 Tiger episodes of 100
/// steps, 200 RockSample(7,8) episodes).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchOptions {
    pub episodes_tiger: usize,
    pub episodes_rock: usize,
    /// Tiger episode length.
    pub tiger_steps: usize,
    /// Cap on RockSample episode length.
    pub rock_max_steps: usize,
    /// Simulations per decision (overrides the per-problem defaults). Takes precedence
    /// over `budget_ms`.
    pub sims: Option<u64>,
    /// Wall time per decision instead of a simulation count (not reproducible).
    pub budget_ms: Option<u64>,
    pub seed: u64,
    pub planners: Vec<PlannerKind>,
    /// Also run the fixed baselines (listen-twice-then-open, exit-immediately).
    pub baselines: bool,
    /// Particles of the episode's belief filter.
    pub filter_particles: usize,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            episodes_tiger: 1000,
            episodes_rock: 200,
            tiger_steps: 100,
            rock_max_steps: 100,
            sims: None,
            budget_ms: None,
            seed: 1,
            planners: vec![PlannerKind::Pomcp, PlannerKind::PftDpw],
            baselines: true,
            filter_particles: 1000,
        }
    }
}

/// Default simulations per decision for (planner, problem) when neither `sims` nor
/// `budget_ms` is set.
pub fn default_sims(planner: PlannerKind, problem: &str) -> u64 {
    match (planner, problem) {
        (PlannerKind::Pomcp, "tiger") => 1000,
        (PlannerKind::PftDpw, "tiger") => 300,
        (PlannerKind::Pomcp, _) => 10_000,
        (PlannerKind::PftDpw, _) => 2000,
    }
}

/// UCB constant used for Tiger with POMCP in the bench. With the belief-aware
/// [`TigerRollout`] and its tree priors the values are nearly right from the start, and a
/// small constant (about one step's sensible reward spread) did best in tuning.
pub const TIGER_EXPLORATION: f64 = 5.0;

/// UCB constant used for Tiger with PFT-DPW (no tree priors there; the automatic
/// `max − min = 110` explores the −100 door so much that mean backups become too
/// pessimistic; 20 did better in tuning).
pub const TIGER_PFT_EXPLORATION: f64 = 20.0;

/// UCB constant used for RockSample(7,8) with POMCP (the automatic 20 over-explores; 5 did
/// best in tuning with the belief-aware `Observed` rollout).
pub const ROCK_EXPLORATION: f64 = 5.0;

/// One (planner, problem) result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchRow {
    pub planner: String,
    pub problem: String,
    pub budget: String,
    pub episodes: usize,
    pub mean_discounted_return: f64,
    pub standard_error: f64,
    pub decisions: u64,
    pub mean_decision_ms: f64,
    pub simulations_per_second: f64,
    /// Published reference value for comparison, where there is one.
    pub reference: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchReport {
    pub options: BenchOptions,
    pub rows: Vec<BenchRow>,
    pub total_seconds: f64,
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "| planner | problem | budget | episodes | mean discounted return | s.e. | reference | ms / decision | sims / s |"
        )?;
        writeln!(f, "|---|---|---|---:|---:|---:|---:|---:|---:|")?;
        for r in &self.rows {
            let reference = r
                .reference
                .map(|v| format!("{v:.2}"))
                .unwrap_or_else(|| "–".into());
            let sps = if r.simulations_per_second > 0.0 {
                format!("{:.0}", r.simulations_per_second)
            } else {
                "–".into()
            };
            writeln!(
                f,
                "| {} | {} | {} | {} | {:.2} | {:.2} | {} | {:.3} | {} |",
                r.planner,
                r.problem,
                r.budget,
                r.episodes,
                r.mean_discounted_return,
                r.standard_error,
                reference,
                r.mean_decision_ms,
                sps
            )?;
        }
        write!(f, "\ntotal {:.1} s", self.total_seconds)
    }
}

/// Tiger baseline: listen twice, then open the door opposite the tiger if both listens
/// agreed (the left door if they disagreed); repeat.
#[derive(Clone, Debug, Default)]
pub struct ListenTwiceThenOpen {
    heard: Vec<TigerObservation>,
}

impl Policy<Tiger> for ListenTwiceThenOpen {
    fn decide(
        &mut self,
        _b: &WeightedParticles<TigerState>,
        _rng: &mut SimRng,
    ) -> Result<Decision<TigerAction>, PomdpError> {
        use TigerObservation::*;
        let action = match self.heard.as_slice() {
            [HearLeft, HearLeft] => TigerAction::OpenRight,
            [HearRight, HearRight] => TigerAction::OpenLeft,
            [_, _] => TigerAction::OpenLeft,
            _ => TigerAction::Listen,
        };
        Ok(Decision {
            action,
            diagnostics: None,
        })
    }
    fn update(&mut self, a: &TigerAction, o: &TigerObservation) {
        if *a == TigerAction::Listen {
            self.heard.push(*o);
        } else {
            self.heard.clear();
        }
    }
    fn reset(&mut self) {
        self.heard.clear();
    }
    fn name(&self) -> String {
        "listen-twice-then-open".into()
    }
}

/// RockSample baseline: walk east to the exit.
#[derive(Clone, Debug, Default)]
pub struct ExitImmediately;

impl Policy<RockSample> for ExitImmediately {
    fn decide(
        &mut self,
        _b: &WeightedParticles<<RockSample as Pomdp>::State>,
        _rng: &mut SimRng,
    ) -> Result<Decision<<RockSample as Pomdp>::Action>, PomdpError> {
        Ok(Decision {
            action: crate::pomdp::problems::rock_sample::RockAction::East,
            diagnostics: None,
        })
    }
    fn name(&self) -> String {
        "exit-immediately".into()
    }
}

struct Tally {
    returns: Vec<f64>,
    decisions: u64,
    sims: u64,
    plan_ms: f64,
}

/// Runs `episodes` episodes of `policy`, collecting returns and planner statistics.
fn run_episodes<P: Pomdp>(
    problem: &P,
    policy: &mut dyn Policy<P>,
    sim: &Simulator<P>,
    episodes: usize,
    rng: &mut SimRng,
    label: &str,
    progress: &mut dyn FnMut(&str),
) -> Result<Tally, PomdpError> {
    let mut t = Tally {
        returns: Vec::with_capacity(episodes),
        decisions: 0,
        sims: 0,
        plan_ms: 0.0,
    };
    let mut sim_rec = Simulator::<P>::new(sim.max_steps, sim.filter.clone());
    sim_rec.record_diagnostics = true;
    let tick = (episodes / 10).max(1);
    for e in 0..episodes {
        let h = sim_rec.run_episode(problem, policy, rng)?;
        t.returns.push(h.discounted_return);
        for s in &h.steps {
            t.decisions += 1;
            if let Some(d) = &s.diagnostics {
                t.sims += d.simulations;
                t.plan_ms += d.wall_time_ms;
            }
        }
        if (e + 1) % tick == 0 || e + 1 == episodes {
            let (m, se) = mean_and_se(&t.returns);
            progress(&format!(
                "{label}: {}/{episodes} episodes, mean {m:.2} ± {se:.2}",
                e + 1
            ));
        }
    }
    Ok(t)
}

fn row(
    planner: &str,
    problem: &str,
    budget: String,
    t: &Tally,
    reference: Option<f64>,
) -> BenchRow {
    let (m, se) = mean_and_se(&t.returns);
    BenchRow {
        planner: planner.into(),
        problem: problem.into(),
        budget,
        episodes: t.returns.len(),
        mean_discounted_return: m,
        standard_error: se,
        decisions: t.decisions,
        mean_decision_ms: if t.decisions > 0 {
            t.plan_ms / t.decisions as f64
        } else {
            0.0
        },
        simulations_per_second: if t.plan_ms > 0.0 {
            t.sims as f64 / (t.plan_ms / 1e3)
        } else {
            0.0
        },
        reference,
    }
}

fn budget_for(opts: &BenchOptions, planner: PlannerKind, problem: &str) -> (Budget, String) {
    if let Some(n) = opts.sims {
        (Budget::Simulations(n.max(1)), format!("{n} sims"))
    } else if let Some(ms) = opts.budget_ms {
        (
            Budget::WallTime(Duration::from_millis(ms.max(1))),
            format!("{ms} ms"),
        )
    } else {
        let n = default_sims(planner, problem);
        (Budget::Simulations(n), format!("{n} sims"))
    }
}

/// Runs the benchmark. `progress` receives a line about every tenth of each row.
///
/// Errors only on an invalid configuration.
pub fn run(opts: &BenchOptions, mut progress: impl FnMut(&str)) -> Result<BenchReport, PomdpError> {
    let start = std::time::Instant::now();
    let root = SimRng::seed_from_u64(opts.seed);
    let filter = ParticleFilter::new(opts.filter_particles.max(1));
    let mut rows = Vec::new();

    let tiger = Tiger::default();
    let tsim = Simulator::<Tiger>::new(opts.tiger_steps, filter.clone());
    let rock = RockSample::rs_7_8();
    let rsim = Simulator::<RockSample>::new(opts.rock_max_steps, filter.clone());

    if opts.baselines && opts.episodes_tiger > 0 {
        let mut rng = root.fork(100);
        let t = run_episodes(
            &tiger,
            &mut ListenTwiceThenOpen::default(),
            &tsim,
            opts.episodes_tiger,
            &mut rng,
            "tiger/listen-twice",
            &mut progress,
        )?;
        rows.push(row("listen-twice-then-open", "tiger", "–".into(), &t, None));
    }
    for &pk in &opts.planners {
        if opts.episodes_tiger == 0 {
            break;
        }
        let (budget, label) = budget_for(opts, pk, "tiger");
        let mut rng = root.fork(200 + pk as u64);
        let name = format!("tiger/{}", pk.name());
        let t = match pk {
            PlannerKind::Pomcp => {
                let cfg = PomcpConfig {
                    budget,
                    exploration: Some(TIGER_EXPLORATION),
                    ..PomcpConfig::default()
                };
                let mut p = Pomcp::with_rollout(tiger.clone(), cfg, TigerRollout::default())?;
                run_episodes(
                    &tiger,
                    &mut p,
                    &tsim,
                    opts.episodes_tiger,
                    &mut rng,
                    &name,
                    &mut progress,
                )?
            }
            PlannerKind::PftDpw => {
                let cfg = PftDpwConfig {
                    budget,
                    exploration: Some(TIGER_PFT_EXPLORATION),
                    ..PftDpwConfig::default()
                };
                let mut p = Pftdpw::with_rollout(tiger.clone(), cfg, TigerRollout::default())?;
                run_episodes(
                    &tiger,
                    &mut p,
                    &tsim,
                    opts.episodes_tiger,
                    &mut rng,
                    &name,
                    &mut progress,
                )?
            }
        };
        let c = if pk == PlannerKind::Pomcp {
            TIGER_EXPLORATION
        } else {
            TIGER_PFT_EXPLORATION
        };
        rows.push(row(
            pk.name(),
            "tiger",
            format!("{label}, c={c}, TigerRollout"),
            &t,
            Some(19.26),
        ));
    }

    if opts.baselines && opts.episodes_rock > 0 {
        let mut rng = root.fork(300);
        let t = run_episodes(
            &rock,
            &mut ExitImmediately,
            &rsim,
            opts.episodes_rock,
            &mut rng,
            "rs78/exit",
            &mut progress,
        )?;
        rows.push(row(
            "exit-immediately",
            "rocksample(7,8)",
            "–".into(),
            &t,
            None,
        ));
    }
    for &pk in &opts.planners {
        if opts.episodes_rock == 0 {
            break;
        }
        let (budget, label) = budget_for(opts, pk, "rocksample");
        let mut rng = root.fork(400 + pk as u64);
        let name = format!("rs78/{}", pk.name());
        let ro = RockSampleRollout::new(rock.clone(), RockRolloutMode::Observed);
        let t = match pk {
            PlannerKind::Pomcp => {
                let mut p = Pomcp::with_rollout(
                    rock.clone(),
                    PomcpConfig {
                        budget,
                        exploration: Some(ROCK_EXPLORATION),
                        ..PomcpConfig::default()
                    },
                    ro,
                )?;
                run_episodes(
                    &rock,
                    &mut p,
                    &rsim,
                    opts.episodes_rock,
                    &mut rng,
                    &name,
                    &mut progress,
                )?
            }
            PlannerKind::PftDpw => {
                let mut p = Pftdpw::with_rollout(
                    rock.clone(),
                    PftDpwConfig {
                        budget,
                        ..PftDpwConfig::default()
                    },
                    ro,
                )?;
                run_episodes(
                    &rock,
                    &mut p,
                    &rsim,
                    opts.episodes_rock,
                    &mut rng,
                    &name,
                    &mut progress,
                )?
            }
        };
        let c = if pk == PlannerKind::Pomcp {
            format!("c={ROCK_EXPLORATION}")
        } else {
            "auto c".into()
        };
        rows.push(row(
            pk.name(),
            "rocksample(7,8)",
            format!("{label}, {c}, Observed rollout"),
            &t,
            Some(21.42),
        ));
    }

    Ok(BenchReport {
        options: opts.clone(),
        rows,
        total_seconds: start.elapsed().as_secs_f64(),
    })
}
