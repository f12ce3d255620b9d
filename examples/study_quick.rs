//! Runs one study episode per named condition (no rendering) and prints its decisions,
//! lines and metrics: `cargo run --release --example study_quick baseline generous`.
use std::sync::Arc;
use virtuesim::episode::{Driver, EpisodeConfig, PlanConfig, run_study_episode};
use virtuesim::scene::Scene;
use virtuesim::virtue::{Condition, ValuedTask};
fn main() -> anyhow::Result<()> {
    let scene = Arc::new(Scene::load("assets/scenes/toolkit.ron")?);
    let task = Arc::new(virtuesim::episode::task_model(&scene)?);
    for name in std::env::args().skip(1) {
        let c = Condition::load(format!("assets/conditions/{name}.ron").as_ref())?;
        let model = ValuedTask::new(task.clone(), c.virtues());
        let t0 = std::time::Instant::now();
        let run = run_study_episode(
            scene.clone(),
            &model,
            &Driver::Planner,
            &EpisodeConfig {
                plan: PlanConfig::default(),
                seed: std::env::var("SEED")
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .unwrap_or(1),
                max_seconds: 90.0,
            },
            |_, _| {},
        )?;
        println!(
            "== {name}: {:.1} s simulated in {:.1} s; {} decisions",
            run.metrics.duration_s,
            t0.elapsed().as_secs_f64(),
            run.decisions.len()
        );
        let all = std::env::var("ALL").is_ok();
        for d in run
            .decisions
            .iter()
            .filter(|d| all || !matches!(d.action, virtuesim::task::TaskAction::Wait))
        {
            if all {
                println!("  {:5.1}s obs {:?}", d.time_s, d.observation);
            }
            println!(
                "  {:5.1}s {:?} prev={} | {}",
                d.time_s,
                d.action,
                d.previous_outcome,
                d.explanation.chars().take(110).collect::<String>()
            );
        }
        if std::env::var("ROOTS").is_ok() {
            for d in &run.decisions {
                if !matches!(d.action, virtuesim::task::TaskAction::Wait) {
                    println!("  -- {:5.1}s {:?}", d.time_s, d.action);
                    for r in &d.root_actions {
                        println!(
                            "       {:28} n={:6} v={:8.2} se={:?} {:?}",
                            r.action,
                            r.visits,
                            r.value,
                            r.std_error.map(|x| (x * 100.0).round() / 100.0),
                            r.terms
                        );
                    }
                }
            }
        }
        for l in &run.lines {
            println!("  {:5.1}s {}: {}", l.time_s, l.speaker, l.text);
        }
        println!("  {:?}", run.metrics);
    }
    Ok(())
}
