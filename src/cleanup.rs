//! Nothing left behind: temporary paths that an interrupted run removes, and the debris of
//! killed runs swept up by the next one.
//!
//! Regression (issue 14): after SIGINT or SIGKILL, `.NAME.mp4.partial` files stayed in
//! `--out` (27 of 31 trials) and `virtuesim-speech-PID-N/` folders in the temp dir. Every
//! temporary path is now registered while it exists ([`register`]); the binary's interrupt
//! handler removes them all before it exits ([`remove_registered`]). A SIGKILL cannot be
//! handled, so a later run removes what a process that no longer runs left
//! ([`sweep_stale`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

static PATHS: Mutex<BTreeMap<u64, PathBuf>> = Mutex::new(BTreeMap::new());
static NEXT: AtomicU64 = AtomicU64::new(0);

/// A path registered for removal on interrupt; unregistered when dropped.
#[derive(Debug)]
pub struct Registered(u64);

/// Registers `path` (a file or a directory tree) for removal if the process is interrupted.
pub fn register(path: &Path) -> Registered {
    let id = NEXT.fetch_add(1, Ordering::Relaxed);
    if let Ok(mut paths) = PATHS.lock() {
        paths.insert(id, path.to_path_buf());
    }
    Registered(id)
}

impl Drop for Registered {
    fn drop(&mut self) {
        if let Ok(mut paths) = PATHS.lock() {
            paths.remove(&self.0);
        }
    }
}

/// Removes every registered path (newest first, so a file goes before the folder that holds
/// it). Called by the interrupt handler; returns how many paths existed.
pub fn remove_registered() -> usize {
    remove_registered_matching(|_| true)
}

fn remove_registered_matching(wanted: impl Fn(&Path) -> bool) -> usize {
    let paths: Vec<PathBuf> = match PATHS.lock() {
        Ok(mut p) => {
            let ids: Vec<u64> = p
                .iter()
                .filter(|(_, path)| wanted(path))
                .map(|(id, _)| *id)
                .collect();
            ids.iter().rev().filter_map(|id| p.remove(id)).collect()
        }
        Err(_) => return 0,
    };
    let mut removed = 0;
    for path in paths {
        removed += usize::from(remove_path(&path).is_ok());
    }
    removed
}

/// Removes a file or a whole directory tree.
fn remove_path(path: &Path) -> std::io::Result<()> {
    if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    }
}

/// Whether a process of that id runs (Linux: it has a /proc entry).
pub fn process_runs(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

/// The process id a temporary name of this program carries, if it is one: a name with
/// `partial` in it and an all-digit dot-separated part (`.x.mp4.123.video.partial`,
/// `manifest.123.partial`), or `<prefix>-<pid>[-<n>]` for one of `prefixes`.
fn temporary_owner(name: &str, prefixes: &[&str]) -> Option<u32> {
    if name.contains("partial") {
        return name
            .split('.')
            .find(|part| !part.is_empty() && part.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|pid| pid.parse().ok());
    }
    prefixes.iter().find_map(|prefix| {
        let rest = name.strip_prefix(prefix)?.strip_prefix('-')?;
        rest.split('-').next()?.parse().ok()
    })
}

/// Removes from `dir` the temporary files and folders of this program whose process no
/// longer runs (a killed run's debris); `prefixes` name folders like `virtuesim-speech`.
/// Returns how many were removed. Never touches a name it did not make.
pub fn sweep_stale(dir: &Path, prefixes: &[&str]) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return 0;
    };
    let mut names: Vec<(PathBuf, u32)> = entries
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let pid = temporary_owner(&name, prefixes)?;
            Some((e.path(), pid))
        })
        .collect();
    names.sort();
    let mut removed = 0;
    for (path, pid) in names {
        if pid == std::process::id() || process_runs(pid) {
            continue;
        }
        removed += usize::from(remove_path(&path).is_ok());
    }
    removed
}

/// Prefixes of this program's folders in the system temp dir.
pub const TEMP_PREFIXES: &[&str] = &["virtuesim-speech", "virtuesim-run"];

/// Sweeps the system temp dir and `out` (when given) of killed runs' debris.
pub fn sweep_after_killed_runs(out: Option<&Path>) -> usize {
    let mut n = sweep_stale(&std::env::temp_dir(), TEMP_PREFIXES);
    if let Some(out) = out {
        n += sweep_stale(out, &[".virtuesim-run"]);
    }
    n
}

static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// A path removed on drop (file or directory tree) unless [`TempPath::keep`] was called,
/// and by the interrupt handler while it exists ([`remove_registered`]).
#[derive(Debug)]
pub struct TempPath {
    path: PathBuf,
    armed: bool,
    _on_interrupt: crate::cleanup::Registered,
}

impl TempPath {
    pub fn new(path: PathBuf) -> Self {
        Self {
            _on_interrupt: register(&path),
            path,
            armed: true,
        }
    }

    /// A fresh, empty directory under the system temp dir.
    pub fn new_dir(prefix: &str) -> std::io::Result<Self> {
        let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("{prefix}-{}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path)?;
        Ok(Self::new(path))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Disarms the guard (the path was renamed into place).
    pub fn keep(mut self) {
        self.armed = false;
    }
}

impl Drop for TempPath {
    fn drop(&mut self) {
        if self.armed {
            let _ = remove_path(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_give_their_process_and_other_names_none() {
        assert_eq!(
            temporary_owner(".baseline.mp4.4242.video.partial", &[]),
            Some(4242)
        );
        assert_eq!(temporary_owner("manifest.77.partial", &[]), Some(77));
        assert_eq!(temporary_owner("check.9.partial.png", &[]), Some(9));
        assert_eq!(
            temporary_owner("virtuesim-speech-31-2", TEMP_PREFIXES),
            Some(31)
        );
        assert_eq!(
            temporary_owner(".virtuesim-run-5", &[".virtuesim-run"]),
            Some(5)
        );
        for name in [
            "baseline.mp4",
            "2024.results.csv",
            "virtuesim-speechless",
            "notes",
        ] {
            assert_eq!(temporary_owner(name, TEMP_PREFIXES), None, "{name}");
        }
    }

    #[test]
    fn a_killed_runs_debris_is_swept_and_a_live_runs_and_users_files_are_kept() {
        let dir = std::env::temp_dir().join(format!("virtuesim-sweep-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("dir");
        let dead = u32::MAX - 1; // no process has this id
        let me = std::process::id();
        let files = [
            format!(".baseline.mp4.{dead}.video.partial"),
            format!("manifest.{dead}.partial"),
            format!(".honest.mp4.{me}.partial"),
            "baseline.mp4".to_string(),
        ];
        for f in &files {
            std::fs::write(dir.join(f), b"x").expect("write");
        }
        std::fs::create_dir_all(dir.join(format!(".virtuesim-run-{dead}"))).expect("dir");
        assert_eq!(sweep_stale(&dir, &[".virtuesim-run"]), 3);
        assert!(!dir.join(&files[0]).exists() && !dir.join(&files[1]).exists());
        assert!(dir.join(&files[2]).exists(), "this process's file is kept");
        assert!(dir.join(&files[3]).exists(), "a user's file is kept");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn registered_paths_are_removed_on_interrupt_and_dropped_ones_are_not() {
        let dir = std::env::temp_dir().join(format!("virtuesim-reg-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let kept = dir.join("kept");
        std::fs::write(&kept, b"x").expect("write");
        drop(register(&kept));
        let doomed = dir.join("doomed");
        std::fs::create_dir_all(doomed.join("inner")).expect("dir");
        let _guard = register(&doomed);
        // (Only this test's paths: other tests of this process have theirs registered.)
        assert_eq!(remove_registered_matching(|p| p.starts_with(&dir)), 1);
        assert!(!doomed.exists() && kept.exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
