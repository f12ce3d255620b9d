//! `virtuesim bench physics|render|pomdp`

use std::path::PathBuf;
use std::sync::Arc;

use virtuesim::bench::bench_physics;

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
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.which {
        Which::Physics { scene, seconds, json } => {
            let scene = Arc::new(load_scene(&scene)?);
            let report = bench_physics(scene, seconds)?;
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                println!("{report}");
            }
        }
    }
    Ok(())
}
