//! One run at a time per output folder. Regression (issue 14): two renders into the same
//! `--out` wrote the same temporary files and renamed each other's half-written videos into
//! place; one of them reported success over undecodable MP4s.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock's file name inside the output folder.
pub const LOCK_FILE: &str = ".virtuesim.lock";

/// Held while a run writes a folder; removed when dropped (also when the run fails).
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    _on_interrupt: crate::cleanup::Registered,
}

#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error(
        "{0}: another virtuesim run (process {1}) is writing this folder\n    hint: wait for it to finish, or give another --out"
    )]
    Busy(PathBuf, u32),
    #[error("cannot lock {0}: {1}")]
    Io(PathBuf, std::io::Error),
}

impl OutputLock {
    /// Locks `folder` (which must exist) for this process. A lock left by a process that no
    /// longer runs (killed) is taken over.
    pub fn acquire(folder: &Path) -> Result<Self, LockError> {
        let path = folder.join(LOCK_FILE);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id())
                        .map_err(|e| LockError::Io(path.clone(), e))?;
                    return Ok(Self {
                        _on_interrupt: crate::cleanup::register(&path),
                        path,
                    });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|s| s.trim().parse::<u32>().ok());
                    match holder {
                        Some(pid) if crate::cleanup::process_runs(pid) => {
                            return Err(LockError::Busy(folder.to_path_buf(), pid));
                        }
                        // Stale (its process is gone) or unreadable: take it over.
                        _ => {
                            let _ = std::fs::remove_file(&path);
                        }
                    }
                }
                Err(e) => return Err(LockError::Io(path, e)),
            }
        }
        Err(LockError::Io(
            path,
            std::io::Error::other("the lock file keeps coming back"),
        ))
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_run_is_refused_while_the_first_holds_the_folder_and_a_stale_lock_is_taken_over() {
        let dir = std::env::temp_dir().join(format!("virtuesim-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let first = OutputLock::acquire(&dir).expect("first lock");
        let e = OutputLock::acquire(&dir).expect_err("a second lock");
        assert!(
            matches!(e, LockError::Busy(_, pid) if pid == std::process::id()),
            "{e}"
        );
        drop(first);
        assert!(!dir.join(LOCK_FILE).exists(), "released");
        // A lock whose process is gone (no process has id u32::MAX - 1).
        std::fs::write(dir.join(LOCK_FILE), format!("{}\n", u32::MAX - 1)).expect("write");
        let taken = OutputLock::acquire(&dir).expect("a stale lock is taken over");
        drop(taken);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
