//! Detects the external programs before any rendering starts.

use super::error::VideoError;
use std::process::{Command, Stdio};

fn check(program: &'static str, arg: &str, package: &'static str) -> Result<(), VideoError> {
    match Command::new(program)
        .arg(arg)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
    {
        Ok(_) => Ok(()),
        Err(_) => Err(VideoError::MissingTool { program, package }),
    }
}

/// Checks that `ffmpeg` and `ffprobe` (package `ffmpeg`) and, when `speech` is set,
/// `espeak-ng` (package `espeak-ng`) can be run. Never downloads anything.
pub fn check_tools(speech: bool) -> Result<(), VideoError> {
    check("ffmpeg", "-version", "ffmpeg")?;
    check("ffprobe", "-version", "ffmpeg")?;
    if speech {
        check("espeak-ng", "--version", "espeak-ng")?;
    }
    Ok(())
}
