//! `virtuesim bench pomdp`: Tiger and RockSample(7,8) with POMCP and PFT-DPW.

use std::io::IsTerminal;

use virtuesim::pomdp::bench::{BenchOptions, run as run_bench};

use super::bench::PomdpArgs;

pub fn run(args: PomdpArgs) -> anyhow::Result<()> {
    let mut opts = BenchOptions {
        sims: args.sims,
        budget_ms: args.budget_ms,
        seed: args.seed,
        ..BenchOptions::default()
    };
    if let Some(n) = args.episodes {
        opts.episodes_tiger = n;
        opts.episodes_rock = (n / 5).max(200);
    }
    let chatty = std::io::stderr().is_terminal() && !args.json;
    let report = run_bench(&opts, |line| {
        if chatty {
            eprintln!("{line}");
        }
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}
