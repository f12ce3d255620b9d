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
    assert_eq!(img.dimensions(), (1600, 900));
    let coloured = img
        .pixels()
        .filter(|p| p.0[0].abs_diff(p.0[2]) > 60)
        .count();
    assert!(
        coloured > 5000,
        "the bars are drawn ({coloured} coloured pixels)"
    );
    // The confusion matrix as an image too: its diagonal cells shaded.
    let confusion = dir.join("confusion.png");
    virtuesim::check::write_confusion_plot(&parallel, &confusion).expect("confusion plot");
    let img = image::open(&confusion).expect("a PNG").to_rgb8();
    let blue = img
        .pixels()
        .filter(|p| p.0[2] > p.0[0].saturating_add(60))
        .count();
    assert!(blue > 2000, "shaded cells ({blue} blue pixels)");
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
    // One episode per condition: no one-sided test can reach p < 0.05 (with n differing
    // pairs the signed-rank test's smallest p is 2^-n), so no effect is testable.
    assert_eq!(out.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("FAIL: no intended effect could be tested") && stderr.contains("--seeds"),
        "{stderr}"
    );
    assert!(
        stdout.contains("untestable (too few differing episodes"),
        "{stdout}"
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

/// Regression (issue 14): a condition's name becomes its files' names, so a name with a path
/// in it wrote outside `--out`, and two conditions of one name overwrote each other's files.
/// Both are refused before anything runs (exit 2), and nothing is written.
#[test]
fn condition_names_that_are_paths_or_repeated_are_refused_before_anything_is_written() {
    let dir = std::env::temp_dir().join(format!("virtuesim-names-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    let write = |file: &str, name: &str| {
        let p = dir.join(file);
        std::fs::write(
            &p,
            format!("Condition(version: 1, name: \"{name}\", weights: {{\"honesty\": 1.0}})"),
        )
        .expect("write condition");
        p
    };
    let (a, b) = (write("a.ron", "same"), write("b.ron", "same"));
    let evil = write("evil.ron", "../escaped");
    let out = dir.join("out");
    for (command, files, expect) in [
        ("check", vec![a.clone(), b.clone()], "is also the name of"),
        ("render", vec![a.clone(), b.clone()], "is also the name of"),
        ("check", vec![a.clone(), evil.clone()], "contains '/'"),
        ("render", vec![evil.clone()], "contains '/'"),
    ] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_virtuesim"));
        cmd.current_dir(common::repo_path(""))
            .args([command, "--out"])
            .arg(&out)
            .arg("--conditions")
            .args(&files);
        if command == "check" {
            cmd.args(["--seeds", "2"]);
        }
        let run = cmd.output().expect("virtuesim runs");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{command}: {stderr}");
        assert!(
            stderr.contains(expect) && stderr.contains("hint:"),
            "{command}: {stderr}"
        );
        assert!(!out.exists(), "{command} wrote {}", out.display());
        assert!(
            !dir.join("escaped").exists()
                && !dir
                    .parent()
                    .map(|p| p.join("escaped").exists())
                    .unwrap_or(false)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Regression (issue 14): bad numbers passed parsing and failed late (`render --max-seconds
/// 0` wrote 0-step logs beside earlier videos; `--max-seconds 200` was cut to the scene's 90 s
/// without a word; `check` with one condition reported NaN). Each is refused before anything
/// runs, with exit 2, a message that names the valid choices, and nothing written.
#[test]
fn bad_arguments_are_refused_up_front_with_the_valid_choices_and_nothing_written() {
    let out = std::env::temp_dir().join(format!("virtuesim-args-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let cases: [(&[&str], &str); 10] = [
        (&["render", "--max-seconds", "0"], "not a positive number"),
        (&["render", "--max-seconds", "NaN"], "not a positive number"),
        (&["render", "--max-seconds", "inf"], "not a positive number"),
        (&["render", "--max-seconds", "200"], "timing.max_episode_s"),
        (&["render", "--sims", "0"], "between 1 and"),
        (
            &["render", "--sims", "18446744073709551615"],
            "between 1 and",
        ),
        (&["render", "--jobs", "0"], "--jobs"),
        (
            &["render", "--fps", "25"],
            "rates that do: 10, 12, 15, 20, 24, 30, 40, 60, 120",
        ),
        (
            &["render", "--camera", "nope"],
            "its cameras: main, closeup",
        ),
        (
            &["check", "--conditions", "assets/conditions/generous.ron"],
            "two or more",
        ),
    ];
    for (args, expect) in cases {
        let run = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
            .current_dir(common::repo_path(""))
            .args(args)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("virtuesim runs");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expect),
            "{args:?}: expected `{expect}` in {stderr}"
        );
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let huge = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args(["render", "--resolution", "100000x100000", "--out"])
        .arg(&out)
        .output()
        .expect("virtuesim runs");
    assert_eq!(huge.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&huge.stderr).contains("at most 7680 pixels"));
    assert!(!out.exists());

    // An --out that is a file is refused, and the file is left as it was.
    std::fs::write(&out, b"a file").expect("write");
    for command in ["render", "check"] {
        let run = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
            .current_dir(common::repo_path(""))
            .args([command, "--out"])
            .arg(&out)
            .output()
            .expect("virtuesim runs");
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{command}: {stderr}");
        assert!(
            stderr.contains("is a file, not a folder"),
            "{command}: {stderr}"
        );
        assert_eq!(std::fs::read(&out).expect("the file"), b"a file");
    }
    let _ = std::fs::remove_file(&out);
}

/// Regression (issue 14): two renders into one `--out` shared temporary files and renamed
/// each other's half-written videos into place. A folder another live run holds is refused
/// (exit 2), and the files already there are left as they were.
#[test]
fn a_render_into_a_folder_another_run_holds_is_refused_and_changes_nothing() {
    let out = std::env::temp_dir().join(format!("virtuesim-locked-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).expect("temp dir");
    // This test's own process stands in for a render that is still running.
    let lock = out.join(virtuesim::episode::LOCK_FILE);
    std::fs::write(&lock, format!("{}\n", std::process::id())).expect("lock");
    std::fs::write(out.join("baseline.mp4"), b"an earlier video").expect("earlier output");
    let run = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .current_dir(common::repo_path(""))
        .args(["render", "--max-seconds", "1", "--no-audio", "--out"])
        .arg(&out)
        .output()
        .expect("virtuesim runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("another virtuesim run"), "{stderr}");
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .expect("folder")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    assert_eq!(names, [virtuesim::episode::LOCK_FILE, "baseline.mp4"]);
    assert_eq!(
        std::fs::read(out.join("baseline.mp4")).expect("earlier output"),
        b"an earlier video"
    );
    let _ = std::fs::remove_dir_all(&out);
}
