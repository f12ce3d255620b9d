//! `virtuesim bench plan`: time per decision of the task planner in the default scene.

use std::sync::Arc;
use std::time::Instant;

use serde::Serialize;

use crate::episode::{PlanConfig, initial_belief, planner};
use crate::pomdp::Policy;
use crate::rng::SimRng;
use crate::scene::Scene;
use crate::virtue::{Condition, ValuedTask};

#[derive(Clone, Debug, Serialize)]
pub struct PlanBenchRow {
    pub condition: String,
    pub simulations: u64,
    pub decisions: usize,
    pub mean_ms_per_decision: f64,
    pub max_ms_per_decision: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct PlanBenchReport {
    pub rows: Vec<PlanBenchRow>,
}

impl std::fmt::Display for PlanBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "| condition | simulations | decisions | mean ms/decision | max ms/decision |"
        )?;
        writeln!(f, "|---|---|---|---|---|")?;
        for r in &self.rows {
            writeln!(
                f,
                "| {} | {} | {} | {:.0} | {:.0} |",
                r.condition,
                r.simulations,
                r.decisions,
                r.mean_ms_per_decision,
                r.max_ms_per_decision
            )?;
        }
        Ok(())
    }
}

/// Times `decisions` first decisions (different seeds) of each condition, one thread.
pub fn bench_plan(
    scene: &Scene,
    conditions: &[Condition],
    config: PlanConfig,
    decisions: usize,
) -> anyhow::Result<PlanBenchReport> {
    let task = Arc::new(crate::episode::task_model(scene)?);
    let mut rows = Vec::new();
    for c in conditions {
        let model = ValuedTask::new(task.clone(), c.virtues());
        let mut times = Vec::with_capacity(decisions);
        for seed in 0..decisions as u64 {
            let mut rng = SimRng::seed_from_u64(seed);
            let belief = initial_belief(
                &model,
                &task.true_initial_state(),
                config.particles,
                &mut rng,
            );
            let mut p = planner(&model, config.simulations)?;
            let t0 = Instant::now();
            p.decide(&belief, &mut rng)?;
            times.push(t0.elapsed().as_secs_f64() * 1000.0);
        }
        let mean = times.iter().sum::<f64>() / times.len().max(1) as f64;
        let max = times.iter().copied().fold(0.0, f64::max);
        rows.push(PlanBenchRow {
            condition: c.name.clone(),
            simulations: config.simulations,
            decisions,
            mean_ms_per_decision: mean,
            max_ms_per_decision: max,
        });
    }
    Ok(PlanBenchReport { rows })
}
