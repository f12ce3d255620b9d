//! `virtuesim bench pomdp`: Tiger and RockSample(7,8) with POMCP and PFT-DPW, or one row
//! (`--problem`, `--planner`) with generic leaf estimates only.

use std::io::IsTerminal;

use virtuesim::pomdp::bench::single::{SingleOptions, run_single};
use virtuesim::pomdp::bench::{BenchOptions, run as run_bench};

use super::bench::PomdpArgs;

pub fn run(args: PomdpArgs) -> anyhow::Result<()> {
    if let Some(problem) = &args.problem {
        return run_one(problem, &args);
    }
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
    let report = run_bench(&opts, progress_lines(args.json))?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!("{report}");
    }
    Ok(())
}

/// One row (`--problem`): generic leaf estimates only.
fn run_one(problem: &str, args: &PomdpArgs) -> anyhow::Result<()> {
    let opts = SingleOptions {
        problem: problem.parse()?,
        planner: args.planner.parse()?,
        leaf: args.leaf.parse()?,
        sims: args.sims,
        budget_ms: args.budget_ms,
        episodes: args.episodes.unwrap_or(100),
        max_steps: args.max_steps,
        seed: args.seed,
        scenarios: args.scenarios,
        lambda: args.lambda,
        default_steps: args.default_steps,
        lazy_default: args.lazy_default,
        upper: args.upper.parse()?,
        alpha_beliefs: args.alpha_beliefs,
        alpha_rounds: args.alpha_rounds,
        alpha_trials: args.alpha_trials,
        filter_particles: args.filter_particles,
    };
    let report = run_single(&opts, progress_lines(args.json))?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        let r = &report.row;
        println!(
            "{} {} ({}): {:.2} ± {:.2} over {} episodes, {:.2} ms/decision, {} depletions, \
             reference {:?}, MDP solved in {:.0} ms",
            r.planner,
            r.problem,
            r.budget,
            r.mean_discounted_return,
            r.standard_error,
            r.episodes,
            r.mean_decision_ms,
            r.depletions,
            r.reference,
            report.mdp_solve_ms
        );
        if let Some(c) = &report.control_variate {
            println!(
                "adjusted by the start state's MDP value (mean {:.3} ± {:.3}): realised {:.2} ± {:.2} \
                 (ρ {:.2}), belief-expected {:.2} ± {:.2} (ρ {:.2})",
                c.control_mean.0,
                c.control_mean.1,
                c.realised.mean,
                c.realised.standard_error,
                c.realised.correlation,
                c.belief_expected.mean,
                c.belief_expected.standard_error,
                c.belief_expected.correlation
            );
        }
        if let Some(a) = &report.alpha_vectors {
            println!(
                "Perseus: {} α-vectors after {} rounds ({} backups at {} beliefs), {:.2} at the start belief",
                a.vectors, a.rounds, a.backups, a.beliefs, a.start_value
            );
            if let Some(u) = a.upper_start {
                println!(
                    "guided trials: upper bound {u:.2} at the start belief ({} points)",
                    a.upper_points
                );
            }
        }
    }
    Ok(())
}

/// Prints the bench's progress lines on a terminal, and never with `--json`.
fn progress_lines(json: bool) -> impl Fn(&str) {
    let chatty = std::io::stderr().is_terminal() && !json;
    move |line| {
        if chatty {
            eprintln!("{line}");
        }
    }
}
