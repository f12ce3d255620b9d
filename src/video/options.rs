//! What a video is written as.

use super::speech::Utterance;
use indicatif::ProgressBar;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Which frame becomes the poster PNG, and where it goes.
#[derive(Clone, Debug, PartialEq)]
pub struct Poster {
    /// 0-based frame index; if the video is shorter, the last frame is used.
    pub frame: u64,
    pub path: PathBuf,
}

/// Options of one video. `VideoOptions::new(w, h, fps)` gives the study defaults.
#[derive(Clone, Debug)]
pub struct VideoOptions {
    pub width: u32,
    pub height: u32,
    pub fps: u32,
    /// x264 constant rate factor (lower is better quality; ~20 is visually clean).
    pub crf: u32,
    /// x264 preset. `superfast` leaves the CPU to the software renderer: measured on the demo
    /// scene at 720p, crf 20: ~7-9 ms CPU a frame against ~9-10 for `veryfast`, SSIM 0.9967
    /// against 0.9962, at ~2.3x the file size (~40 kB per second of video).
    pub preset: String,
    /// Spoken lines: muxed as one AAC track (if `audio`) and always as a mov_text subtitle track.
    pub utterances: Vec<Utterance>,
    /// Synthesize and mux speech audio. Off: no espeak-ng needed, subtitles still written.
    pub audio: bool,
    pub poster: Option<Poster>,
    /// Checked before every frame; when set, writing stops with `VideoError::Cancelled` and the
    /// temporary files are removed. Share it with a Ctrl-C handler.
    pub cancel: Option<Arc<AtomicBool>>,
    /// Progress bar to drive (e.g. from a `MultiProgress`). `None`: one is made on stderr,
    /// hidden when stderr is not a terminal. Use `ProgressBar::hidden()` for silence.
    pub progress: Option<ProgressBar>,
    /// Expected number of frames (for the progress bar's length and ETA), if known.
    pub expected_frames: Option<u64>,
}

impl VideoOptions {
    pub fn new(width: u32, height: u32, fps: u32) -> Self {
        Self {
            width,
            height,
            fps,
            crf: 20,
            preset: "superfast".into(),
            utterances: Vec::new(),
            audio: true,
            poster: None,
            cancel: None,
            progress: None,
            expected_frames: None,
        }
    }
}
