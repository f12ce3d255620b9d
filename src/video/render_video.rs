//! Rendering a sequence of scenes straight into an MP4 with overlapping render / read-back /
//! encode (pipelined read-back on this thread, x264 on ffmpeg's threads via the writer thread).

use super::error::VideoError;
use super::options::VideoOptions;
use super::writer::{VideoSummary, VideoWriter};
use crate::render::{FrameScene, Renderer};
use std::borrow::Borrow;
use std::path::Path;

/// Renders every scene of `scenes` (one per frame, at `options.fps`) into `dest`.
///
/// Tools, destination directory and sizes are checked before the first frame is rendered.
/// The renderer's size must equal `options.width` x `options.height`.
pub fn render_video<I>(
    renderer: &mut Renderer,
    scenes: I,
    dest: &Path,
    options: VideoOptions,
) -> Result<VideoSummary, VideoError>
where
    I: IntoIterator,
    I::Item: Borrow<FrameScene>,
{
    if (renderer.width(), renderer.height()) != (options.width, options.height) {
        return Err(VideoError::InvalidFormat(format!(
            "renderer is {}x{} but the video is {}x{}",
            renderer.width(),
            renderer.height(),
            options.width,
            options.height
        )));
    }
    let mut writer = VideoWriter::create(dest, options)?;
    // Drop any frame left in flight by an earlier, aborted pipelined run.
    let mut stale = Vec::new();
    renderer.finish_pipelined(&mut stale)?;
    drop(stale);
    let mut spare = Vec::new();
    for scene in scenes {
        let mut buf = if spare.is_empty() {
            writer.take_buffer()
        } else {
            std::mem::take(&mut spare)
        };
        if renderer.render_pipelined(scene.borrow(), &mut buf)? {
            writer.push_frame(buf)?;
        } else {
            spare = buf;
        }
    }
    let mut buf = writer.take_buffer();
    if renderer.finish_pipelined(&mut buf)? {
        writer.push_frame(buf)?;
    }
    writer.finish()
}
