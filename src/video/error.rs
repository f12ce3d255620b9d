//! Typed errors of the video writer.

use crate::render::RenderError;
use std::path::PathBuf;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum VideoError {
    /// A required program is not installed (detected before any rendering starts).
    #[error(
        "`{program}` was not found on PATH: install the Debian package `{package}` (apt-get install {package})"
    )]
    MissingTool {
        program: &'static str,
        package: &'static str,
    },
    /// Width or height odd or zero (yuv420p needs even sizes), or fps zero.
    #[error("invalid video format: {0}")]
    InvalidFormat(String),
    #[error("file error on {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// ffmpeg, ffprobe or espeak-ng failed; carries the tail of its log.
    #[error("{program} failed: {message}")]
    Tool {
        program: &'static str,
        message: String,
    },
    /// A frame of the wrong byte length was pushed.
    #[error("frame has {got} bytes, expected {expected} (width x height x 4 RGBA)")]
    FrameSize { got: usize, expected: usize },
    /// The cancel flag was set (e.g. by a Ctrl-C handler); no output file was left behind.
    #[error("video writing was cancelled")]
    Cancelled,
    #[error(transparent)]
    Render(#[from] RenderError),
    /// ffprobe output could not be understood.
    #[error("could not parse ffprobe output for {path}: {message}")]
    Probe { path: PathBuf, message: String },
}

impl VideoError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        VideoError::Io {
            path: path.into(),
            source,
        }
    }
}
