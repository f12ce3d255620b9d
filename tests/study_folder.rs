//! A study folder holds one complete run, through the binary: a run of fewer conditions
//! replaces the folder's previous run whole; a failed, interrupted or killed run changes
//! nothing in it and leaves no temporary file behind (issue 14).

mod common;

use common::{output_text as text, virtuesim};

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn render_args(out: &Path, seconds: &str) -> Vec<String> {
    [
        "render",
        "--resolution",
        "160x90",
        "--fps",
        "10",
        "--max-seconds",
        seconds,
        "--sims",
        "300",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([out.to_string_lossy().into_owned()])
    .collect()
}

fn render(out: &Path, extra: &[&str]) -> Output {
    virtuesim()
        .args(render_args(out, "4"))
        .args(["--no-audio", "--jobs", "2"])
        .args(extra)
        .output()
        .expect("run virtuesim render")
}

/// Every file in `dir` (hidden ones included) with its contents.
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .flatten()
        .map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = std::fs::read(e.path()).unwrap_or_else(|_| b"<folder>".to_vec());
            (name, bytes)
        })
        .collect()
}

fn fresh(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("virtuesim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn names(dir: &Path) -> Vec<String> {
    contents(dir).into_keys().collect()
}

/// Temporary folders of process `pid` in the system temp dir.
fn temp_debris(pid: u32) -> Vec<String> {
    std::fs::read_dir(std::env::temp_dir())
        .expect("temp dir")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(&format!("virtuesim-speech-{pid}-")))
        .collect()
}

#[test]
fn a_render_of_one_condition_into_a_folder_of_four_replaces_the_run_whole() {
    let out = fresh("one-into-four");
    let o = render(&out, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(names(&out).len(), 4 * 3 + 2, "{:?}", names(&out));

    let o = render(&out, &["--conditions", "assets/conditions/honest.ron"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert_eq!(
        names(&out),
        vec![
            "honest.log.json",
            "honest.mp4",
            "honest.png",
            "manifest.json",
            "metrics.csv"
        ],
        "the folder holds exactly the new run"
    );
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).expect("manifest"))
            .expect("json");
    assert_eq!(manifest["conditions"].as_array().map(Vec::len), Some(1));
    assert_eq!(manifest["conditions"][0]["video"], "honest.mp4");
    assert_eq!(
        manifest["conditions"][0]["weights"]["honesty"].as_f64(),
        Some(40.0), // as in assets/conditions/honest.ron
        "weights as a map: {}",
        manifest["conditions"][0]["weights"]
    );
    assert_eq!(manifest["camera"], "main");
    assert_eq!(manifest["simulations"], 300);
    assert_eq!(manifest["max_seconds"], 4.0);
    assert!(
        manifest["command_line"].to_string().contains("honest.ron"),
        "{}",
        manifest["command_line"]
    );
    let actions = manifest["conditions"][0]["actions"].to_string();
    assert!(
        !actions.contains('{') && !actions.contains("item:"),
        "actions named with the scene's ids, not Rust debug text: {actions}"
    );
    let metrics = std::fs::read_to_string(out.join("metrics.csv")).expect("metrics");
    assert_eq!(metrics.lines().count(), 2, "{metrics}");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_failed_run_changes_nothing_in_the_folder_and_leaves_no_temporary_file() {
    let out = fresh("failed-run");
    let o = render(&out, &["--conditions", "assets/conditions/baseline.ron"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let before = contents(&out);
    // No tool can be found (espeak-ng, which times the lines, is the first one needed).
    let o = virtuesim()
        .args(render_args(&out, "4"))
        .args(["--no-audio", "--conditions", "assets/conditions"])
        .env("PATH", "/nonexistent")
        .output()
        .expect("run virtuesim render");
    assert_ne!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("not found on PATH"), "{}", text(&o));
    assert_eq!(contents(&out), before, "the folder changed: {}", text(&o));
    let _ = std::fs::remove_dir_all(&out);
}

/// Waits until a file whose name contains `part` appears somewhere under `dir`.
fn wait_for(dir: &Path, part: &str, limit: Duration) -> bool {
    let started = Instant::now();
    while started.elapsed() < limit {
        let found = walk(dir).iter().any(|p| p.contains(part));
        if found {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

fn walk(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        out.push(p.to_string_lossy().into_owned());
        if p.is_dir() {
            out.extend(walk(&p));
        }
    }
    out
}

fn signal(pid: u32, sig: &str) {
    let status = Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill {sig} {pid}");
}

/// Regression (issue 14): after SIGINT or SIGKILL, `.NAME.mp4.partial` files stayed in
/// `--out` and `virtuesim-speech-PID-N/` folders in the temp dir, and an interrupted run into a
/// folder with a complete run left new logs beside the old videos.
#[test]
fn interruption_leaves_debris_no_more_sigterm_and_sigint_clean_up_and_sigkill_is_swept() {
    let out = fresh("interrupted");
    let o = render(&out, &["--conditions", "assets/conditions/generous.ron"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let before = contents(&out);
    for sig in ["-TERM", "-INT", "-KILL"] {
        // A longer run with speech, stopped while it encodes a video.
        let mut child = virtuesim()
            .args(render_args(&out, "20"))
            .args(["--jobs", "1"])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start render");
        let pid = child.id();
        assert!(
            wait_for(&out, ".mp4.", Duration::from_secs(120)),
            "{sig}: no video was being written"
        );
        signal(pid, sig);
        let status = child.wait().expect("render ends");
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut e, &mut err);
        }
        if sig == "-KILL" {
            // Nothing can run on SIGKILL: the folder's files are still the old run's (the
            // new one was only ever in its staging folder), and the next run sweeps up.
            for (name, bytes) in &before {
                assert!(out.join(name).exists(), "{name}");
                assert_eq!(
                    &std::fs::read(out.join(name)).expect("read"),
                    bytes,
                    "{name}"
                );
            }
            let o = render(&out, &["--conditions", "assets/conditions/generous.ron"]);
            assert_eq!(o.status.code(), Some(0), "{}", text(&o));
            assert_eq!(names(&out), names_of(&before), "swept by the next run");
            assert!(temp_debris(pid).is_empty(), "{:?}", temp_debris(pid));
        } else {
            assert_eq!(status.code(), Some(130), "{sig}: {err}");
            assert!(err.contains("interrupted"), "{sig}: {err}");
            assert_eq!(contents(&out), before, "{sig}: the folder changed");
            assert!(temp_debris(pid).is_empty(), "{sig}: {:?}", temp_debris(pid));
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

fn names_of(files: &BTreeMap<String, Vec<u8>>) -> Vec<String> {
    files.keys().cloned().collect()
}
