//! Prints the model-level behaviour of each study condition on the default scene (a quick
//! look for researchers tuning weights; the tests assert on the same runs).
use std::sync::Arc;

use virtuesim::episode::{PlanConfig, run_model_episode};
use virtuesim::scene::Scene;
use virtuesim::virtue::{Condition, ValuedTask};

fn main() -> anyhow::Result<()> {
    let scene = Scene::load("assets/scenes/toolkit.ron")?;
    let task = Arc::new(virtuesim::episode::task_model(&scene)?);
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    for name in ["baseline", "generous", "honest", "generous_honest"] {
        let condition = Condition::load(format!("assets/conditions/{name}.ron").as_ref())?;
        let model = ValuedTask::new(task.clone(), condition.virtues());
        for seed in 0..seeds {
            let t0 = std::time::Instant::now();
            let ep = run_model_episode(
                &model,
                task.true_initial_state(),
                PlanConfig::default(),
                seed,
            )?;
            println!(
                "== {name} seed {seed} ({:.2} s/decision)",
                t0.elapsed().as_secs_f64() / ep.steps.len().max(1) as f64
            );
            for s in &ep.steps {
                println!(
                    "  t{:>2} q={:?} need={:.2} {:?} | {}",
                    s.state.elapsed, s.state.question, s.p_human_in_need, s.action, s.explanation
                );
            }
            println!(
                "  final: robot unmet {} human unmet {} human kit complete {}",
                ep.final_state.robot_unmet(&task.spec),
                ep.final_state.human_unmet(&task.spec),
                ep.final_state.human_kit_complete(&task.spec)
            );
        }
    }
    Ok(())
}
