//! The manipulation check on the default scene, reduced: episodes run in parallel give the
//! same results as one after another, generosity's intended effects show already in a few
//! seeds, the tables, CSVs and plot are written, and the command fails when an effect cannot
//! be shown.

mod common;

use std::process::Command;

use virtuesim::check::{CheckOptions, run_check, write_plot};
use virtuesim::episode::PlanConfig;
use virtuesim::virtue::load_conditions;

fn options(threads: usize) -> CheckOptions {
    CheckOptions {
        seeds: 3,
        first_seed: 1,
        plan: PlanConfig {
            simulations: 3000,
            ..PlanConfig::default()
        },
        max_seconds: 70.0,
        threads,
    }
}

#[test]
fn parallel_check_matches_sequential_and_shows_generosity() {
    let scene = common::default_scene();
    let conditions =
        load_conditions(&[common::repo_path("assets/conditions")]).expect("condition files");
    let parallel = run_check(scene.clone(), &conditions, &options(2), &|| {}).expect("check");
    let sequential = run_check(scene, &conditions, &options(1), &|| {}).expect("check");
    assert_eq!(
        parallel.episodes, sequential.episodes,
        "episode results depend on the thread count"
    );
    assert_eq!(parallel.episodes.len(), 12);
    for c in &parallel.conditions {
        assert!(c.metrics.iter().all(|m| m.n == 3), "{}", c.name);
    }
    let confusion_total: usize = parallel.confusion.counts.iter().flatten().sum();
    assert_eq!(confusion_total, 12, "every episode classified once");

    for e in parallel.effects.iter().filter(|e| e.virtue == "generosity") {
        assert!(
            e.holds,
            "generosity on {} does not hold in 3 seeds:\n{}",
            e.metric,
            parallel.effects_table()
        );
    }
    assert_eq!(
        parallel.summary_csv().lines().count(),
        1 + 4 * virtuesim::episode::Metrics::NAMES.len()
    );
    assert_eq!(parallel.episodes_csv().lines().count(), 13);

    let dir = std::env::temp_dir().join(format!("virtuesim-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let png = dir.join("check.png");
    write_plot(&parallel, &png).expect("plot");
    let img = image::open(&png).expect("a PNG").to_rgb8();
    assert_eq!(img.dimensions(), (1600, 820));
    let coloured = img
        .pixels()
        .filter(|p| p.0[0].abs_diff(p.0[2]) > 60)
        .count();
    assert!(
        coloured > 5000,
        "the bars are drawn ({coloured} coloured pixels)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_command_fails_when_an_effect_cannot_be_shown_and_still_writes_its_files() {
    let dir = std::env::temp_dir().join(format!("virtuesim-check-cli-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args([
            "check",
            "--seeds",
            "1",
            "--sims",
            "500",
            "--max-seconds",
            "30",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .expect("virtuesim runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // One episode per condition: no one-sided test can reach p < 0.05.
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("FAIL: intended effects that do not hold"),
        "{stderr}"
    );
    assert!(stdout.contains("| true \\ predicted |"), "{stdout}");
    for f in ["check.csv", "episodes.csv", "check.png"] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
    let _ = std::fs::remove_dir_all(&dir);

    let bad = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args(["check", "--seeds", "0"])
        .output()
        .expect("virtuesim runs");
    assert_eq!(bad.status.code(), Some(2));
}
