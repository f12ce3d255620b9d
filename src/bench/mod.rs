//! Benchmarks that print figures (`virtuesim bench ...`). Speed targets are checked by
//! reading these figures, never by timed unit tests.

mod physics;
mod plan;

pub use physics::{PhysicsBenchReport, bench_physics};
pub use plan::{PlanBenchReport, PlanBenchRow, bench_plan};
