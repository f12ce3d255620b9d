//! virtuesim: value-configurable robot behaviour for human–robot interaction studies.
//!
//! The seed paper maps Target-Centered Virtue Ethics onto a POMDP: values live only in the
//! reward. The crate follows the pipeline of a run (see the README's architecture picture):
//!
//! `scene` (assets + validation) → `world` (Rapier) → `task` + `virtue` → `pomdp` →
//! `episode` → `render` + `video`. `kinematics` and `rng` are leaves used by several stages;
//! `bench` prints the speed figures.

pub mod analysis;
pub mod bench;
pub mod check;
pub mod cleanup;
pub mod episode;
pub mod figure;
pub mod infer;
pub mod input;
pub mod kinematics;
pub mod math;
pub mod meshgen;
pub mod pomdp;
pub mod render;
pub mod rng;
pub mod scene;
pub mod study;
pub mod task;
pub mod video;
pub mod virtue;
pub mod world;
