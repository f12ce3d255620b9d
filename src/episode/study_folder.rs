//! A study folder holds one complete run: the last one that finished.
//!
//! A run writes everything into a hidden staging folder inside `--out`. Only when every
//! condition has finished are its files moved into `--out` (the manifest last), and the files
//! of the previous run that this one did not replace (those its manifest listed) removed. A
//! run that is refused, fails, or is interrupted leaves `--out` as it was; its staging folder
//! is removed (after a SIGKILL, by the next run into that folder).
//!
//! Regression (issue 14): a render of one condition into a folder of four rewrote
//! `manifest.json` and `metrics.csv` with one row and left the other conditions' stale
//! files beside them; an interrupted run left new logs beside old videos under a manifest
//! whose hashes no longer matched.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::cleanup::TempPath;

/// Prefix of a run's staging folder inside the output folder (`.virtuesim-run-<pid>`).
pub const STAGING_PREFIX: &str = ".virtuesim-run";

/// Files every study run writes besides its conditions' own.
pub const STUDY_FILES: &[&str] = &["metrics.csv", "manifest.json"];

/// A fresh staging folder for this process inside `out` (removed unless published).
pub fn staging_folder(out: &Path) -> anyhow::Result<TempPath> {
    let path = out.join(format!("{STAGING_PREFIX}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    std::fs::create_dir(&path).with_context(|| format!("cannot create {}", path.display()))?;
    Ok(TempPath::new(path))
}

/// The file names (no folders) the manifest in `out` lists as its run's files.
fn previous_run_files(out: &Path) -> Vec<String> {
    let Ok(bytes) = crate::input::read_bytes(&out.join("manifest.json"), 64 << 20) else {
        return Vec::new();
    };
    let Ok(manifest) = serde_json::from_slice::<serde_json::Value>(&bytes) else {
        return Vec::new();
    };
    let mut names = Vec::new();
    for c in manifest["conditions"].as_array().into_iter().flatten() {
        for key in ["video", "poster", "log"] {
            // Only a plain file name inside `out`: an edited manifest cannot make this
            // remove anything elsewhere.
            if let Some(name) = c[key].as_str().and_then(|p| Path::new(p).file_name()) {
                names.push(name.to_string_lossy().into_owned());
            }
        }
    }
    names
}

/// Moves the staged run into `out`: its condition files first, then `metrics.csv`, then
/// `manifest.json`; then removes the previous run's files that were not replaced. Returns
/// the names of the removed files.
pub fn publish(staging: TempPath, out: &Path) -> anyhow::Result<Vec<String>> {
    let previous = previous_run_files(out);
    let mut names: Vec<String> = std::fs::read_dir(staging.path())
        .with_context(|| format!("cannot read {}", staging.path().display()))?
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    // The study files last (the manifest the very last): a reader who finds the new manifest
    // finds the files it names.
    names.sort_by_key(|n| {
        (
            STUDY_FILES.iter().position(|s| s == n).unwrap_or(0),
            n.clone(),
        )
    });
    for name in &names {
        let (from, to): (PathBuf, PathBuf) = (staging.path().join(name), out.join(name));
        std::fs::rename(&from, &to)
            .with_context(|| format!("cannot move {} to {}", from.display(), to.display()))?;
    }
    let mut removed = Vec::new();
    for old in previous {
        if !names.contains(&old) && std::fs::remove_file(out.join(&old)).is_ok() {
            removed.push(old);
        }
    }
    removed.sort();
    removed.dedup();
    drop(staging);
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn publishing_replaces_the_previous_run_whole_and_leaves_other_files() {
        let out =
            std::env::temp_dir().join(format!("virtuesim-publish-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        std::fs::create_dir_all(&out).expect("out");
        // A previous run of two conditions, and a file of the user's.
        for f in [
            "a.mp4",
            "a.png",
            "a.log.json",
            "b.mp4",
            "b.png",
            "b.log.json",
        ] {
            std::fs::write(out.join(f), b"old").expect("write");
        }
        std::fs::write(out.join("notes.txt"), b"mine").expect("write");
        let manifest = serde_json::json!({"conditions": [
            {"video": "a.mp4", "poster": "a.png", "log": "a.log.json"},
            {"video": "b.mp4", "poster": "b.png", "log": "../../outside.log.json"},
        ]});
        std::fs::write(out.join("manifest.json"), manifest.to_string()).expect("write");
        // This run: condition a only.
        let staging = staging_folder(&out).expect("staging");
        for f in [
            "a.mp4",
            "a.png",
            "a.log.json",
            "metrics.csv",
            "manifest.json",
        ] {
            std::fs::write(staging.path().join(f), b"new").expect("write");
        }
        let removed = publish(staging, &out).expect("publish");
        assert_eq!(
            removed,
            vec!["b.mp4", "b.png"],
            "b's files, and nothing outside"
        );
        let mut left: Vec<String> = std::fs::read_dir(&out)
            .expect("read")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            vec![
                "a.log.json",
                "a.mp4",
                "a.png",
                "b.log.json", // named by a path outside the folder: not touched
                "manifest.json",
                "metrics.csv",
                "notes.txt"
            ]
        );
        assert_eq!(std::fs::read(out.join("a.mp4")).expect("a"), b"new");
        let _ = std::fs::remove_dir_all(&out);
    }
}
