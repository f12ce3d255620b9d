//! MP4 writing through the system ffmpeg: H.264 yuv420p BT.709, speech audio, soft subtitles.

pub mod bench;
pub mod cpu_time;
pub mod error;
mod mux;
pub mod options;
pub mod probe;
pub mod progress;
mod render_video;
pub mod speech;
mod temp;
pub mod tools;
pub mod writer;

pub use bench::{RenderBenchReport, bench};
pub use error::VideoError;
pub use options::{Poster, VideoOptions};
pub use probe::{ProbeInfo, decode_audio_mono, decode_frame_at, probe};
pub use render_video::render_video;
pub use speech::{
    MIN_CAPTION_S, READING_CHARS_PER_S, TURN_GAP_S, Utterance, line_slot_seconds, reading_seconds,
    spoken_seconds,
};
pub use tools::check_tools;
pub use writer::{VideoSummary, VideoWriter};
