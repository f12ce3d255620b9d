//! Benchmarks that print figures (`virtuesim bench ...`). Speed targets are checked by
//! reading these figures, never by timed unit tests.

mod physics;

pub use physics::{PhysicsBenchReport, bench_physics};
