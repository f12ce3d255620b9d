//! `virtuesim bench physics`: steps per second of the default scene with the arm and the
//! human moving, the real-time factor, and the cost of virtuesim's layer over Rapier's step.

use std::sync::Arc;

use serde::Serialize;

use crate::scene::Scene;
use crate::world::{DemoDriver, StepProfile, World, WorldError};

/// The figures of one benchmark run.
#[derive(Clone, Debug, Serialize)]
pub struct PhysicsBenchReport {
    pub scene: String,
    pub physics_hz: u32,
    pub bodies: usize,
    pub simulated_seconds: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub steps_per_second: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// Wall time inside Rapier's `PhysicsPipeline::step` for the same bodies and motion.
    pub rapier_seconds: f64,
    pub rapier_steps_per_second: f64,
    /// How much slower a world step is than Rapier's bare step, percent.
    pub overhead_percent: f64,
}

impl std::fmt::Display for PhysicsBenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "physics benchmark: scene {}, {} bodies, {} Hz, {:.0} s simulated ({} steps), one thread",
            self.scene, self.bodies, self.physics_hz, self.simulated_seconds, self.steps
        )?;
        writeln!(f, "  world steps/s      {:>10.0}", self.steps_per_second)?;
        writeln!(f, "  real-time factor   {:>10.1}x", self.real_time_factor)?;
        writeln!(
            f,
            "  bare Rapier steps/s {:>9.0}  (time inside PhysicsPipeline::step, same bodies and motion)",
            self.rapier_steps_per_second
        )?;
        write!(f, "  overhead over Rapier {:>7.1}%", self.overhead_percent)
    }
}

/// Runs the scripted demo routine over and over (a fresh world each time it finishes) until
/// `simulated_seconds` have been simulated, timing every step.
pub fn bench_physics(
    scene: Arc<Scene>,
    simulated_seconds: f64,
) -> Result<PhysicsBenchReport, WorldError> {
    let hz = scene.file.timing.physics_hz;
    let target_steps = (simulated_seconds * hz as f64).ceil() as u64;
    let mut profile = StepProfile::default();
    let mut bodies = 0;
    while profile.steps < target_steps {
        let mut world = World::new(scene.clone())?;
        bodies = world.physics.bodies.len();
        let mut driver = DemoDriver::for_scene(&scene);
        let episode_limit = (scene.file.timing.max_episode_s as f64 * hz as f64) as u64;
        let mut n = 0;
        while profile.steps < target_steps
            && n < episode_limit
            && !(n > 0 && driver.finished(&world))
        {
            driver.drive(&mut world);
            world.step_profiled(&mut profile);
            n += 1;
        }
    }
    let wall = profile.total.as_secs_f64().max(1e-9);
    let rapier = profile.rapier.as_secs_f64().max(1e-9);
    let simulated = profile.steps as f64 / hz as f64;
    Ok(PhysicsBenchReport {
        scene: scene.file.name.clone(),
        physics_hz: hz,
        bodies,
        simulated_seconds: simulated,
        steps: profile.steps,
        wall_seconds: wall,
        steps_per_second: profile.steps as f64 / wall,
        real_time_factor: simulated / wall,
        rapier_seconds: rapier,
        rapier_steps_per_second: profile.steps as f64 / rapier,
        overhead_percent: (wall / rapier - 1.0) * 100.0,
    })
}
