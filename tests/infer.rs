//! `virtuesim infer`: the weights come back from the golden logs' behaviour (not from what the
//! logs say about themselves), wizard-of-oz logs work, and bad input is exit 2 with the reason.
//! The full round trip (10 episodes per condition) is measured by `virtuesim infer
//! --round-trip`, see docs/infer.md.

mod common;

use std::path::{Path, PathBuf};

use common::{output_text, repo_path, virtuesim};
use serde_json::Value;
use virtuesim::episode::{Driver, EpisodeConfig, EpisodeLog, PlanConfig, Script};

/// Reference plans with fewer simulations than the logs' 10,000: the test's budget.
const TEST_SIMS: &str = "4000";

fn golden(name: &str) -> PathBuf {
    repo_path(&format!("tests/golden/logs/{name}.log.json"))
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("virtuesim-infer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch folder");
    d
}

/// One weight of a fit: name, estimate, interval low and high, on.
type Estimate = (String, f64, f64, f64, bool);

/// `infer --json` on `logs`: the JSON and the fit's weights.
fn infer(logs: &[&Path]) -> (Value, Vec<Estimate>) {
    let out = virtuesim()
        .arg("infer")
        .args(logs)
        .args(["--json", "--sims", TEST_SIMS])
        .output()
        .expect("run virtuesim infer");
    assert!(out.status.success(), "infer failed:\n{}", output_text(&out));
    let json: Value = serde_json::from_slice(&out.stdout).expect("infer --json prints JSON");
    let weights = json["fit"]["weights"]
        .as_array()
        .expect("fit.weights")
        .iter()
        .map(|w| {
            (
                w["name"].as_str().expect("name").to_string(),
                w["estimate"].as_f64().expect("estimate"),
                w["low"].as_f64().expect("low"),
                w["high"].as_f64().expect("high"),
                w["on"].as_bool().expect("on"),
            )
        })
        .collect();
    (json, weights)
}

/// The condition's weight of `name`, from its file.
fn true_weight(condition: &str, name: &str) -> f64 {
    let c = virtuesim::virtue::load_conditions(&[repo_path(&format!(
        "assets/conditions/{condition}.ron"
    ))])
    .expect("condition file");
    c[0].weight(name)
}

#[test]
fn each_golden_log_gives_back_its_conditions_on_off_pattern_and_an_interval_with_its_weights() {
    for condition in ["baseline", "generous", "honest", "generous_honest"] {
        let (json, weights) = infer(&[&golden(condition)]);
        assert_eq!(weights.len(), 2, "{json}");
        for (name, estimate, low, high, on) in weights {
            let w = true_weight(condition, &name);
            assert_eq!(
                on,
                w > 0.0,
                "{condition}: {name} inferred {} (estimate {estimate}, interval [{low}, {high}]), its weight is {w}",
                if on { "on" } else { "off" }
            );
            assert!(
                low <= w && w <= high,
                "{condition}: {name}'s interval [{low}, {high}] misses its weight {w}"
            );
        }
    }
}

/// Regression guard for the mechanism: the inference reads behaviour only. A log whose
/// recorded weights and condition name are swapped for another condition's (digest renewed,
/// so it is a valid log) gives exactly the same fit.
#[test]
fn the_weights_a_log_records_do_not_reach_the_inference() {
    let dir = scratch("relabelled");
    let original = golden("honest");
    let mut log = EpisodeLog::load(&original).expect("golden log");
    log.weights = vec![("generosity".into(), 0.35), ("honesty".into(), 0.0)];
    log.condition = "generous".into();
    let relabelled = dir.join("relabelled.log.json");
    std::fs::write(
        &relabelled,
        log.with_digest().to_json().expect("json").as_bytes(),
    )
    .expect("write");
    let (a, _) = infer(&[&original]);
    let (b, _) = infer(&[&relabelled]);
    assert_eq!(a["fit"], b["fit"], "the recorded weights changed the fit");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_wizard_of_oz_log_is_inferred_from_the_operators_choices() {
    let scene = common::default_scene();
    let task = virtuesim::episode::task_model(&scene).expect("task model");
    let script = Script::load(&repo_path("assets/scripts/pilot.ron"), &scene, &task.spec)
        .expect("pilot script");
    let condition =
        virtuesim::virtue::Condition::without_virtues(&script.name, "wizard-of-oz", &script.path);
    let config = EpisodeConfig {
        plan: PlanConfig::default(),
        seed: 1,
        max_seconds: 30.0,
    };
    let log = virtuesim::episode::record_episode(
        &scene,
        &std::sync::Arc::new(task),
        &condition,
        &Driver::Script(script),
        &config,
    )
    .expect("scripted episode");
    let dir = scratch("woz");
    let path = dir.join("pilot.log.json");
    std::fs::write(&path, log.to_json().expect("json")).expect("write");
    let (json, weights) = infer(&[&path]);
    assert_eq!(json["logs"][0]["driver"], "script:pilot", "{json}");
    let used = json["fit"]["decisions"].as_u64().expect("decisions");
    let skipped = json["logs"][0]["skipped"]
        .as_array()
        .expect("skipped")
        .len() as u64;
    assert_eq!(
        used + skipped,
        log.decisions.len() as u64,
        "every decision is used or reported skipped: {json}"
    );
    assert!(used >= 4, "the pilot's decisions were left out: {json}");
    // The operator offers a screwdriver the human needs, at a cost to the robot's own kit:
    // some generosity explains that better than none.
    let generosity = weights
        .iter()
        .find(|w| w.0 == "generosity")
        .expect("generosity");
    assert!(generosity.1 > 0.0, "{json}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `infer` with `args` and expects exit 2 with `needle` in its error.
fn refused(args: &[&str], needle: &str) {
    let out = virtuesim()
        .arg("infer")
        .args(args)
        .output()
        .expect("run virtuesim infer");
    let text = output_text(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}:\n{text}");
    assert!(
        text.contains(needle),
        "{args:?}: expected {needle:?} in:\n{text}"
    );
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn a_log_from_another_scene_is_refused_with_exit_2_before_any_planning() {
    let dir = scratch("other-scene");
    // Another scene: the default one with one more comment is another file (its hash
    // differs); the folders it names relative to itself are linked beside it.
    for sub in ["robots", "meshes", "dialogue", "fonts"] {
        std::os::unix::fs::symlink(repo_path(&format!("assets/{sub}")), dir.join(sub))
            .expect("link");
    }
    std::fs::create_dir_all(dir.join("scenes")).expect("scenes");
    let text = std::fs::read_to_string(repo_path("assets/scenes/toolkit.ron")).expect("scene");
    let other = dir.join("scenes/other.ron");
    std::fs::write(&other, format!("// another study\n{text}")).expect("write scene");
    let log = golden("honest");
    let (log_s, other_s) = (log.to_string_lossy(), other.to_string_lossy());
    refused(&[&log_s, "--scene", &other_s], "scene_hash");
    refused(&[&log_s, "--scene", &other_s], "honest.log.json");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_is_exit_2_with_what_to_do() {
    let log = golden("baseline");
    let log_s = log.to_string_lossy();
    refused(&[], "give one or more episode logs");
    refused(&[&log_s, "--weights", "generosity=0:1"], "name=lo:hi:count");
    refused(&[&log_s, "--weights", "kindness=0:1:3"], "unknown virtue");
    refused(
        &[&log_s, "--weights", "honesty=0:0:1"],
        "one reference weight",
    );
    refused(&[&log_s, "--sims", "0"], "--sims 0");
    refused(&[&log_s, "--beta-max=-1"], "--beta-max");
    refused(&[&log_s, "--round-trip"], "leave out the LOGs");
    // Round-trip settings without --round-trip would be silently unused.
    refused(&[&log_s, "--seeds", "3"], "--round-trip");
    refused(&[&log_s, "--out", "/tmp/x"], "--round-trip");
    let dir = scratch("damaged");
    let bytes = std::fs::read(&log).expect("log");
    let cut = dir.join("cut.log.json");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).expect("write");
    refused(&[&cut.to_string_lossy()], "not a complete episode log");
    let edited = dir.join("edited.log.json");
    let text = String::from_utf8(bytes)
        .expect("utf8")
        .replacen("\"seed\":3", "\"seed\":4", 1);
    std::fs::write(&edited, text).expect("write");
    refused(&[&edited.to_string_lossy()], "digest");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_round_trip_runs_end_to_end_and_writes_its_logs_and_report() {
    let dir = scratch("round-trip");
    let out = dir.join("out");
    let o = virtuesim()
        .args([
            "infer",
            "--round-trip",
            "--seeds",
            "1",
            "--max-seconds",
            "8",
        ])
        .args([
            "--sims",
            "300",
            "--resolution",
            "9",
            "--replan-check",
            "1",
            "--out",
        ])
        .arg(&out)
        .output()
        .expect("run the round trip");
    let text = output_text(&o);
    assert!(o.status.success(), "{text}");
    for c in ["baseline", "generous", "honest", "generous_honest"] {
        let log = out.join(format!("{c}-seed1.log.json"));
        // Each log it wrote is a valid log that `infer` reads back.
        EpisodeLog::load(&log).unwrap_or_else(|e| panic!("{}: {e}", log.display()));
        assert!(
            text.contains(&format!("| {c} |")),
            "{c} missing from:\n{text}"
        );
    }
    let report = std::fs::read_to_string(out.join("round_trip.md")).expect("round_trip.md");
    assert!(
        report.contains("Single episodes with the whole on/off pattern right"),
        "{report}"
    );
    assert!(report.contains("against re-planning"), "{report}");
    let json: Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("round_trip.json")).expect("round_trip.json"),
    )
    .expect("JSON");
    assert_eq!(
        json["conditions"].as_array().map(Vec::len),
        Some(4),
        "{json}"
    );
    assert!(
        json["replan_check"]["decisions"].as_u64().unwrap_or(0) > 0,
        "{json}"
    );
    // Nothing staged is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .expect("out")
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
