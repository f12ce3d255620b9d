//! Temporary names of the video writer (the guard itself is [`crate::cleanup::TempPath`]).

use std::path::{Path, PathBuf};

pub use crate::cleanup::TempPath;

/// A hidden name next to `dest`, unique to this process: `dir/.name.mp4.<pid>.<tag>partial`.
pub fn sibling(dest: &Path, tag: &str) -> PathBuf {
    let name = dest
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "video.mp4".into());
    let dir = dest
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    dir.join(format!(".{name}.{}.{tag}partial", std::process::id()))
}
