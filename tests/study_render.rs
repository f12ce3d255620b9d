//! `virtuesim render` end to end: a short, low-resolution episode of each condition through
//! the real planner, world, renderer and ffmpeg; the outputs are probed and cross-checked.

mod common;

use std::process::Command;

use virtuesim::video::probe;

fn run_render(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "render",
        "--resolution",
        "160x90",
        "--fps",
        "10",
        "--max-seconds",
        "45",
        "--sims",
        "3000",
        "--no-audio",
        "--jobs",
        "2",
        "--out",
    ];
    let out_s = out.to_string_lossy().to_string();
    args.push(&out_s);
    args.extend_from_slice(extra);
    Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .args(&args)
        .current_dir(common::repo_path(""))
        .output()
        .expect("run virtuesim render")
}

#[test]
fn four_conditions_render_with_manifest_metrics_and_different_behaviour() {
    let out = std::env::temp_dir().join(format!("virtuesim-study-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let result = run_render(&out, &[]);
    assert!(
        result.status.success(),
        "render failed:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("manifest.json")).expect("manifest"),
    )
    .expect("manifest json");
    let conditions = manifest["conditions"].as_array().expect("conditions");
    let names: Vec<&str> = conditions
        .iter()
        .map(|c| c["condition"].as_str().unwrap_or(""))
        .collect();
    assert_eq!(names, ["baseline", "generous", "generous_honest", "honest"]);
    assert_eq!(manifest["scene_hash"].as_str().map(str::len), Some(64));
    assert_eq!(manifest["model_hash"].as_str().map(str::len), Some(64));
    assert_eq!(manifest["agent_hash"].as_str().map(str::len), Some(64));
    assert!(
        manifest["program_revision"]
            .as_str()
            .is_some_and(|r| r.len() >= 7),
        "{}",
        manifest["program_revision"]
    );
    let mut action_lists = Vec::new();
    for c in conditions {
        let name = c["condition"].as_str().unwrap_or("");
        let video = out.join(format!("{name}.mp4"));
        let info = probe(&video).unwrap_or_else(|e| panic!("probe {name}: {e}"));
        assert_eq!(info.codec, "h264", "{name}");
        assert_eq!((info.width, info.height), (160, 90), "{name}");
        assert!(
            info.duration_s > 20.0 && info.duration_s < 46.0,
            "{name}: {} s",
            info.duration_s
        );
        assert!(out.join(format!("{name}.png")).exists(), "{name} poster");
        let log: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("{name}.log.json"))).expect("log"),
        )
        .expect("log json");
        assert_eq!(log["format"], virtuesim::episode::LOG_FORMAT_VERSION);
        // The neutrality proof travels with the outputs: one agent hash for the study,
        // recorded by every episode itself.
        assert_eq!(log["agent_hash"], manifest["agent_hash"], "{name}");
        assert_eq!(c["agent_hash"], manifest["agent_hash"], "{name}");
        assert_eq!(
            log["program_revision"], manifest["program_revision"],
            "{name}"
        );
        assert_eq!(
            log["step_hashes"].as_array().map(|a| a.len() as u64),
            log["steps"].as_u64(),
            "{name}: one hash per step"
        );
        assert_eq!(c["video_blake3"].as_str().map(str::len), Some(64));
        // What render logged, replay reproduces step for step.
        let parsed = virtuesim::episode::EpisodeLog::load(&out.join(format!("{name}.log.json")))
            .unwrap_or_else(|e| panic!("{e}"));
        let (report, _) = virtuesim::episode::replay(
            &parsed,
            common::default_scene(),
            virtuesim::episode::ReplayMode::Playback,
            |_, _| {},
        )
        .expect("replay runs");
        assert!(report.identical(), "{name}: {report}");
        action_lists.push(c["actions"].clone());
    }
    // Only the weights differ between conditions, and they must show in the behaviour.
    let weights: Vec<String> = conditions
        .iter()
        .map(|c| c["weights"].to_string())
        .collect();
    assert_eq!(
        weights
            .iter()
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        4
    );
    let distinct: std::collections::BTreeSet<String> =
        action_lists.iter().map(|a| a.to_string()).collect();
    assert!(
        distinct.len() >= 3,
        "the conditions' action sequences differ: {action_lists:?}"
    );
    let csv = std::fs::read_to_string(out.join("metrics.csv")).expect("metrics.csv");
    assert_eq!(csv.lines().count(), 5, "{csv}");
    // Tidy: the columns that name the episode first (docs/data.md), counts as integers.
    assert!(
        csv.starts_with(
            "scene,seed,condition,weight_generosity,weight_honesty,items_offered,items_given,"
        ),
        "{csv}"
    );
    assert!(csv.contains("\ntoolkit,1,baseline,0,0,"), "{csv}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn the_wizard_of_oz_script_renders() {
    let out = std::env::temp_dir().join(format!("virtuesim-script-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let result = run_render(&out, &["--script", "assets/scripts/pilot.ron"]);
    assert!(
        result.status.success(),
        "render failed:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("manifest.json")).expect("manifest"),
    )
    .expect("json");
    assert_eq!(manifest["driver"], "script:pilot");
    let actions = manifest["conditions"][0]["actions"].to_string();
    assert!(
        actions.contains("PlaceInKit(wrench_1)") && actions.contains("Offer(screwdriver_1)"),
        "scripted actions were taken: {actions}"
    );
    // One video, named after the script, with its own metrics row (issue 14: it once wrote
    // the same episode four times under the conditions' names).
    assert!(probe(&out.join("pilot.mp4")).is_ok());
    assert_eq!(manifest["conditions"].as_array().map(|a| a.len()), Some(1));
    assert_eq!(manifest["conditions"][0]["condition"], "pilot");
    let csv = std::fs::read_to_string(out.join("metrics.csv")).expect("metrics.csv");
    assert_eq!(csv.lines().count(), 2, "{csv}");
    assert!(
        csv.lines()
            .nth(1)
            .is_some_and(|l| l.starts_with("toolkit,1,pilot,")),
        "{csv}"
    );
    for name in ["baseline", "generous", "honest", "generous_honest"] {
        assert!(
            !out.join(format!("{name}.mp4")).exists(),
            "{name}.mp4 written"
        );
    }
    let both = run_render(
        &out,
        &[
            "--script",
            "assets/scripts/pilot.ron",
            "--conditions",
            "assets/conditions",
        ],
    );
    assert_eq!(both.status.code(), Some(2), "--script with --conditions");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_bad_condition_or_script_file_is_a_clear_error_with_exit_code_2_and_no_video() {
    let out = std::env::temp_dir().join(format!("virtuesim-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let bad = std::env::temp_dir().join(format!("virtuesim-bad-script-{}.ron", std::process::id()));
    std::fs::write(
        &bad,
        "Script(version: 1, name: \"x\", steps: [(at: 0.0, action: Offer(item: \"spanner_9\"))])",
    )
    .expect("write");
    let result = run_render(&out, &["--script", bad.to_str().unwrap_or_default()]);
    assert_eq!(result.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("unknown item \"spanner_9\"") && stderr.contains("steps[0].action.item"),
        "{stderr}"
    );
    assert!(!out.join("baseline.mp4").exists());
    let _ = std::fs::remove_file(&bad);
}

/// Regression (issue 14): a script's `say: ""` panicked the render thread (the bubble's
/// layout), and a `\r` or `{\an8}` in a line forged or restyled subtitle cues. Lines that
/// the bubble and the subtitle track cannot show as written are refused up front.
#[test]
fn a_spoken_line_the_subtitles_could_not_show_as_written_is_refused_with_exit_code_2() {
    let out = std::env::temp_dir().join(format!("virtuesim-say-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    for (n, say) in ["", "x\\rForged", "{\\\\an8}Up here", "<b>bold</b>"]
        .iter()
        .enumerate()
    {
        let script =
            std::env::temp_dir().join(format!("virtuesim-say-{}-{n}.ron", std::process::id()));
        std::fs::write(
            &script,
            format!(
                "Script(version: 1, name: \"x\", steps: [(at: 0.0, action: Wait, say: \"{say}\")])"
            ),
        )
        .expect("write");
        let result = run_render(&out, &["--script", script.to_str().unwrap_or_default()]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{say}: {stderr}");
        assert!(
            stderr.contains("steps[0].say") && stderr.contains("hint:"),
            "{say}: {stderr}"
        );
        assert!(!out.exists(), "{say}: nothing is written");
        let _ = std::fs::remove_file(&script);
    }
}
