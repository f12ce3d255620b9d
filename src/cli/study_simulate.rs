//! `virtuesim study --simulate N`: simulated participants' responses and a power analysis,
//! written to `<study>/simulated/` (responses.csv, a copy of study.json so `virtuesim
//! analyze` finds the design beside the responses, power.csv).

use std::path::Path;

use virtuesim::episode::write_atomically;
use virtuesim::study::design::DESIGN_FILE;
use virtuesim::study::participants::{PerceptionModel, simulate_participants};
use virtuesim::study::power::{ALPHA, TARGET_POWER, power_analysis, power_csv, sample_sizes};
use virtuesim::study::write_responses;

use super::invalid;
use super::study::load_design;

/// Most simulated participants in one run.
pub const MAX_SIMULATED: u32 = 100_000;

pub fn simulate(
    folder: &Path,
    n: u32,
    participants: &Path,
    seed: u64,
    power_reps: Option<u32>,
) -> anyhow::Result<()> {
    if n == 0 || n > MAX_SIMULATED {
        return Err(invalid(format!(
            "--simulate {n} is not between 1 and {MAX_SIMULATED} participants"
        )));
    }
    if power_reps == Some(0) {
        return Err(invalid(
            "--power-reps 0: the power analysis needs at least one simulated study per size",
        ));
    }
    let design = load_design(folder)?;
    let model = PerceptionModel::load(participants, &design).map_err(invalid)?;
    let out = folder.join("simulated");
    std::fs::create_dir_all(&out)
        .map_err(|e| invalid(format!("cannot create {}: {e}", out.display())))?;
    let rows = simulate_participants(&design, &model, 1, n, seed);
    write_atomically(
        &out.join(DESIGN_FILE),
        &std::fs::read(folder.join(DESIGN_FILE))?,
    )?;
    write_atomically(
        &out.join("responses.csv"),
        write_responses(&rows).as_bytes(),
    )?;
    println!(
        "{n} simulated participants ({} rows) → {}",
        rows.len(),
        out.join("responses.csv").display()
    );
    println!(
        "analyse them with `virtuesim analyze {}`",
        out.join("responses.csv").display()
    );
    let Some(reps) = power_reps else {
        return Ok(());
    };
    let sizes = sample_sizes(
        design.orders.len() as u32,
        design.survey.constructs.len() as u32,
    );
    let bar = virtuesim::video::progress::default_bar(Some(sizes.len() as u64), "power analysis");
    let power = power_analysis(&design, &model, reps, seed, |size| {
        bar.set_message(format!("{size} participants × {reps} studies"));
        bar.inc(1);
    });
    bar.finish_and_clear();
    write_atomically(&out.join("power.csv"), power_csv(&power).as_bytes())?;
    println!(
        "power analysis ({reps} simulated studies per size, MANOVA p < {ALPHA}; {}):",
        out.join("power.csv").display()
    );
    for (effect, size) in &power.needed {
        match size {
            Some(s) => println!(
                "  {effect:<24} {s} participants for {:.0}% power",
                TARGET_POWER * 100.0
            ),
            None => println!(
                "  {effect:<24} {:.0}% power not reached with {} participants (power there {:.2})",
                TARGET_POWER * 100.0,
                power.rows.last().map_or(0, |r| r.participants),
                power
                    .rows
                    .last()
                    .and_then(|r| r.power.get(effect))
                    .copied()
                    .unwrap_or(0.0)
            ),
        }
    }
    Ok(())
}
