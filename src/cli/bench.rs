//! `virtuesim bench physics|render|pomdp`

use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::bench::{bench_physics, bench_plan};
use virtuesim::episode::PlanConfig;
use virtuesim::pomdp::PerseusConfig;
use virtuesim::pomdp::bench::single::DEFAULT_FILTER_PARTICLES;
use virtuesim::virtue::load_conditions;

use super::validate::load_scene;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    which: Which,
}

#[derive(clap::Subcommand)]
enum Which {
    /// Steps per second and real-time factor of the default scene with the arm and human moving.
    Physics {
        #[arg(long, default_value = "assets/scenes/toolkit.ron")]
        scene: PathBuf,
        /// Simulated seconds to run.
        #[arg(long, default_value_t = 120.0)]
        seconds: f64,
        /// Print one JSON object on stdout instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Time per decision of the task planner (PFT-DPW) in the default scene, per condition.
    Plan {
        #[arg(long, default_value = "assets/scenes/toolkit.ron")]
        scene: PathBuf,
        #[arg(long, default_value = "assets/conditions")]
        conditions: PathBuf,
        /// Simulations per decision (the budget used in episodes).
        #[arg(long, default_value_t = PlanConfig::default().simulations)]
        sims: u64,
        /// Decisions timed per condition.
        #[arg(long, default_value_t = 5)]
        decisions: usize,
        #[arg(long)]
        json: bool,
    },
    /// Render + read-back, encode and end-to-end fps of the default scene (its main camera,
    /// the arm and human moving through the demo routine), and the adapter used.
    Render {
        #[arg(long, default_value = "assets/scenes/toolkit.ron")]
        scene: PathBuf,
        #[arg(long, default_value_t = 150)]
        frames: u32,
        #[arg(long, value_parser = super::render::parse_resolution, default_value = "1280x720")]
        resolution: (u32, u32),
        #[arg(long)]
        json: bool,
    },
    /// The generic planners on Tiger and RockSample(7,8) (see the README's table); with
    /// `--problem` one row with generic leaf estimates only (see docs/pomdp_bench.md).
    Pomdp(PomdpArgs),
}

#[derive(clap::Args)]
pub struct PomdpArgs {
    /// Episodes per problem (Tiger uses this; RockSample uses a fifth of it, at least 200).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// Simulations per decision.
    #[arg(long)]
    pub sims: Option<u64>,
    /// Wall-time budget per decision, milliseconds (instead of --sims).
    #[arg(long)]
    pub budget_ms: Option<u64>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long)]
    pub json: bool,
    /// Run one row on this problem: tiger, tiger3, rocksample or tag (episodes default 100).
    #[arg(long)]
    pub problem: Option<String>,
    /// Planner of the one-row run: pomcp, pftdpw or despot.
    #[arg(long, default_value = "despot")]
    pub planner: String,
    /// Leaf estimate of the one-row run: random, mdp (the underlying MDP's value; DESPOT:
    /// QMDP default policy), blind (DESPOT: best blind policy), belief (POMCP, PFT-DPW:
    /// QMDP's value of the leaf's belief), mode (DESPOT only: the most-likely-state
    /// default policy) or alpha (DESPOT only: point-based α-vectors from Perseus as the
    /// lower bound). See docs/pomdp_bench.md.
    #[arg(long, default_value = "blind")]
    pub leaf: String,
    /// DESPOT with `--leaf alpha`: beliefs Perseus collects by random walks before the
    /// episodes (one-row run).
    #[arg(long, default_value_t = PerseusConfig::default().beliefs)]
    pub alpha_beliefs: usize,
    /// DESPOT with `--leaf alpha`: Perseus's rounds at most (one-row run).
    #[arg(long, default_value_t = PerseusConfig::default().max_rounds)]
    pub alpha_rounds: usize,
    /// DESPOT with `--leaf alpha`: upper-bound-guided (HSVI-style) trials whose beliefs join
    /// the random walks' before Perseus's rounds (one-row run; 0: walks only).
    #[arg(long, default_value_t = PerseusConfig::default().guided_trials)]
    pub alpha_trials: usize,
    /// DESPOT scenarios K (one-row run).
    #[arg(long, default_value_t = 500)]
    pub scenarios: usize,
    /// DESPOT regularisation λ (one-row run).
    #[arg(long, default_value_t = 0.0)]
    pub lambda: f64,
    /// DESPOT: simulate the default policy this many steps below a new node, then value the
    /// rest by its tail (the best blind policy for `--leaf mdp` and `mode`); default: to the
    /// depth limit.
    #[arg(long)]
    pub default_steps: Option<usize>,
    /// DESPOT with `--leaf mdp` or `mode`: start new nodes from the best blind policy and
    /// simulate the default policy only for the nodes trials reach (one-row run).
    #[arg(long)]
    pub lazy_default: bool,
    /// DESPOT's upper bound where the leaf is not random: qmdp (QMDP's value of the node's
    /// states, the tighter one) or mdp (mean of the states' MDP values) (one-row run).
    #[arg(long, default_value = "qmdp")]
    pub upper: String,
    /// Steps per episode (one-row run).
    #[arg(long, default_value_t = 100)]
    pub max_steps: usize,
    /// Particles of the agent's belief filter (importance weights, systematic resampling
    /// below half the effective sample size) (one-row run).
    #[arg(long, default_value_t = DEFAULT_FILTER_PARTICLES)]
    pub filter_particles: usize,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.which {
        Which::Physics {
            scene,
            seconds,
            json,
        } => {
            let scene = Arc::new(load_scene(&scene)?);
            let report = bench_physics(scene, seconds)?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!("{report}");
            }
        }
        Which::Plan {
            scene,
            conditions,
            sims,
            decisions,
            json,
        } => {
            let scene = load_scene(&scene)?;
            let conditions = load_conditions(&[conditions])?;
            let config = PlanConfig {
                simulations: sims,
                ..PlanConfig::default()
            };
            let report = bench_plan(&scene, &conditions, config, decisions)?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                print!("{report}");
            }
        }
        Which::Pomdp(args) => super::bench_pomdp::run(args)?,
        Which::Render {
            scene,
            frames,
            resolution,
            json,
        } => {
            let scene = Arc::new(load_scene(&scene)?);
            // Frames of the demo routine, simulated first so only rendering is timed.
            let mut world = virtuesim::world::World::new(scene.clone())?;
            let mut driver = virtuesim::world::DemoDriver::for_scene(&scene);
            let camera = scene.file.cameras[0].clone();
            let steps_per_frame = (scene.file.timing.physics_hz / camera.fps.max(1)).max(1);
            let mut scenes = Vec::with_capacity(frames as usize);
            for _ in 0..frames {
                for _ in 0..steps_per_frame {
                    driver.drive(&mut world);
                    world.step();
                }
                scenes.push(virtuesim::render::world_view::frame_scene(
                    &world,
                    &camera,
                    virtuesim::render::world_view::Labels::of_scene(&scene.file.labels),
                ));
            }
            let config = virtuesim::video::bench::BenchConfig {
                width: resolution.0,
                height: resolution.1,
                fps: camera.fps,
                frames,
                ..Default::default()
            };
            let report =
                virtuesim::video::bench(|i| scenes[(i as usize) % scenes.len()].clone(), &config)?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!("{report}");
            }
        }
    }
    Ok(())
}
