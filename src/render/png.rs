//! Writing PNGs atomically.

use super::error::RenderError;
use std::path::Path;

/// Writes `image` as PNG to `path` via a temporary file in the same directory and a rename,
/// so a reader never sees a half-written file (and an error leaves no file under `path`).
pub fn save_png(image: &image::RgbaImage, path: &Path) -> Result<(), RenderError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "image.png".into());
    let tmp =
        crate::cleanup::TempPath::new(dir.join(format!(".{name}.{}.partial", std::process::id())));
    let io = |source, p: &Path| RenderError::Io {
        path: p.to_path_buf(),
        source,
    };
    image
        .save_with_format(tmp.path(), image::ImageFormat::Png)
        .map_err(|source| RenderError::Png {
            path: path.to_path_buf(),
            source,
        })
        .and_then(|()| std::fs::rename(tmp.path(), path).map_err(|e| io(e, path)))?;
    tmp.keep();
    Ok(())
}
