//! Streams RGBA frames to the system ffmpeg (H.264, yuv420p, BT.709) on a writer thread.
//!
//! Output goes to a hidden `.name.mp4.partial` next to the destination and is renamed into
//! place only once complete: an error, a cancel or a panic leaves nothing under the final name.

use super::error::VideoError;
use super::mux::mux;
use super::options::{Poster, VideoOptions};
use super::progress::default_bar;
use super::speech::{SpokenClip, srt, synthesize};
use super::temp::{TempPath, sibling};
use super::tools::check_tools;
use crate::render::save_png;
use ffmpeg_sidecar::child::FfmpegChild;
use ffmpeg_sidecar::command::FfmpegCommand;
use indicatif::ProgressBar;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex, mpsc};
use std::thread::JoinHandle;

/// Frames queued between the renderer and the ffmpeg pipe (each is width x height x 4 bytes).
const QUEUE: usize = 3;

/// What a finished video is.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoSummary {
    pub path: PathBuf,
    pub frames: u64,
    pub duration_s: f64,
    pub poster: Option<PathBuf>,
}

/// An MP4 being written. Push frames with [`VideoWriter::push_frame`], then call
/// [`VideoWriter::finish`]. Dropping it unfinished kills ffmpeg and removes the temporary files.
pub struct VideoWriter {
    dest: PathBuf,
    width: u32,
    height: u32,
    fps: u32,
    frames: u64,
    tx: Option<SyncSender<Vec<u8>>>,
    recycle: Receiver<Vec<u8>>,
    pipe_thread: Option<JoinHandle<Result<Option<PathBuf>, VideoError>>>,
    child: Option<FfmpegChild>,
    log: Arc<Mutex<VecDeque<String>>>,
    log_thread: Option<JoinHandle<()>>,
    /// Pass-1 output (the final partial when nothing needs muxing).
    encoded: Option<TempPath>,
    /// Final partial when a mux pass follows.
    muxed: Option<TempPath>,
    speech_dir: Option<TempPath>,
    clips: Vec<SpokenClip>,
    utterances: Vec<super::speech::Utterance>,
    audio: bool,
    progress: ProgressBar,
    cancel: Option<Arc<AtomicBool>>,
}

fn validate(o: &VideoOptions) -> Result<(), VideoError> {
    if o.width == 0 || o.height == 0 || !o.width.is_multiple_of(2) || !o.height.is_multiple_of(2) {
        return Err(VideoError::InvalidFormat(format!(
            "{}x{}: width and height must be positive even numbers (yuv420p)",
            o.width, o.height
        )));
    }
    if o.fps == 0 {
        return Err(VideoError::InvalidFormat("fps must be at least 1".into()));
    }
    Ok(())
}

fn check_destination(dest: &Path) -> Result<(), VideoError> {
    let dir = dest
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(VideoError::io(
            dir,
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the output directory does not exist",
            ),
        ));
    }
    if dest.file_name().is_none() {
        return Err(VideoError::InvalidFormat(format!(
            "{} has no file name",
            dest.display()
        )));
    }
    Ok(())
}

impl VideoWriter {
    /// Checks the tools and the destination, synthesizes the speech, and starts ffmpeg.
    ///
    /// Errors here (missing ffmpeg/ffprobe/espeak-ng, missing directory, odd size) happen
    /// before any frame is rendered.
    pub fn create(dest: &Path, mut options: VideoOptions) -> Result<Self, VideoError> {
        validate(&options)?;
        let speech = options.audio && !options.utterances.is_empty();
        check_tools(speech)?;
        check_destination(dest)?;
        let needs_mux = !options.utterances.is_empty();
        let mut speech_dir = None;
        let mut clips = Vec::new();
        if needs_mux {
            let dir = TempPath::new_dir("virtuesim-speech")
                .map_err(|e| VideoError::io(std::env::temp_dir(), e))?;
            if speech {
                clips = synthesize(&options.utterances, dir.path())?;
            }
            speech_dir = Some(dir);
        }
        let encoded = TempPath::new(sibling(dest, if needs_mux { "video." } else { "" }));
        let muxed = needs_mux.then(|| TempPath::new(sibling(dest, "")));

        let mut cmd = FfmpegCommand::new();
        cmd.hide_banner()
            .args(["-nostats", "-f", "rawvideo", "-pix_fmt", "rgba", "-s"])
            .arg(format!("{}x{}", options.width, options.height))
            .args(["-framerate", &options.fps.to_string()])
            .input("pipe:0")
            .args([
                "-vf",
                "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
                "-c:v",
                "libx264",
                "-preset",
                &options.preset,
                "-crf",
                &options.crf.to_string(),
                "-pix_fmt",
                "yuv420p",
                "-colorspace",
                "bt709",
                "-color_primaries",
                "bt709",
                "-color_trc",
                "bt709",
                "-color_range",
                "tv",
                "-r",
                &options.fps.to_string(),
                "-movflags",
                "+faststart",
                "-f",
                "mp4",
            ])
            .overwrite()
            .output(encoded.path());
        let mut child = cmd.spawn().map_err(|_| VideoError::MissingTool {
            program: "ffmpeg",
            package: "ffmpeg",
        })?;
        let log = Arc::new(Mutex::new(VecDeque::new()));
        let log_thread = child.take_stderr().map(|stderr| {
            let log = log.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                    if let Ok(mut l) = log.lock() {
                        if l.len() >= 20 {
                            l.pop_front();
                        }
                        l.push_back(line);
                    }
                }
            })
        });
        let stdin = child.take_stdin().ok_or_else(|| VideoError::Tool {
            program: "ffmpeg",
            message: "no stdin pipe".into(),
        })?;
        let (tx, rx) = sync_channel::<Vec<u8>>(QUEUE);
        let (recycle_tx, recycle) = mpsc::channel();
        let poster = options.poster.take();
        let (w, h) = (options.width, options.height);
        let pipe_thread =
            std::thread::spawn(move || pipe_frames(stdin, rx, recycle_tx, poster, w, h));
        let progress = options
            .progress
            .take()
            .unwrap_or_else(|| default_bar(options.expected_frames, &display_name(dest)));
        if let Some(n) = options.expected_frames {
            progress.set_length(n);
        }
        Ok(Self {
            dest: dest.to_path_buf(),
            width: options.width,
            height: options.height,
            fps: options.fps,
            frames: 0,
            tx: Some(tx),
            recycle,
            pipe_thread: Some(pipe_thread),
            child: Some(child),
            log,
            log_thread,
            encoded: Some(encoded),
            muxed,
            speech_dir,
            clips,
            utterances: options.utterances,
            audio: options.audio,
            progress,
            cancel: options.cancel,
        })
    }

    /// A frame buffer to fill (recycled from frames already written, or empty).
    pub fn take_buffer(&self) -> Vec<u8> {
        self.recycle.try_recv().unwrap_or_default()
    }

    pub fn frames(&self) -> u64 {
        self.frames
    }

    fn cancelled(&self) -> bool {
        self.cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed))
    }

    fn log_tail(&self) -> String {
        self.log
            .lock()
            .map(|l| l.iter().cloned().collect::<Vec<_>>().join("\n"))
            .unwrap_or_default()
    }

    /// Queues one frame: tightly packed RGBA8 sRGB, row 0 at the top. Blocks when the
    /// encoder is `QUEUE` frames behind.
    pub fn push_frame(&mut self, frame: Vec<u8>) -> Result<(), VideoError> {
        if self.cancelled() {
            return Err(VideoError::Cancelled);
        }
        let expected = self.width as usize * self.height as usize * 4;
        if frame.len() != expected {
            return Err(VideoError::FrameSize {
                got: frame.len(),
                expected,
            });
        }
        let sent = self.tx.as_ref().map(|tx| tx.send(frame).is_ok());
        if sent != Some(true) {
            return Err(self.pipe_failure());
        }
        self.frames += 1;
        self.progress.inc(1);
        Ok(())
    }

    /// The writer thread ended early: report its error with ffmpeg's last words.
    fn pipe_failure(&mut self) -> VideoError {
        self.tx = None;
        let thread_err = self
            .pipe_thread
            .take()
            .and_then(|t| t.join().ok())
            .and_then(|r| r.err());
        if let Some(mut c) = self.child.take() {
            let _ = c.wait();
        }
        if let Some(t) = self.log_thread.take() {
            let _ = t.join();
        }
        match thread_err {
            Some(VideoError::Io { source, .. })
                if source.kind() == std::io::ErrorKind::BrokenPipe =>
            {
                VideoError::Tool {
                    program: "ffmpeg",
                    message: self.log_tail(),
                }
            }
            Some(e) => e,
            None => VideoError::Tool {
                program: "ffmpeg",
                message: self.log_tail(),
            },
        }
    }

    /// Closes the stream, waits for ffmpeg, muxes speech and subtitles, renames into place.
    pub fn finish(mut self) -> Result<VideoSummary, VideoError> {
        if self.cancelled() {
            return Err(VideoError::Cancelled);
        }
        self.tx = None;
        let poster = match self.pipe_thread.take().map(|t| t.join()) {
            Some(Ok(Ok(p))) => p,
            Some(Ok(Err(e))) => return Err(e),
            Some(Err(_)) => {
                return Err(VideoError::Tool {
                    program: "ffmpeg",
                    message: "frame writer thread panicked".into(),
                });
            }
            None => None,
        };
        let status = match self.child.take() {
            Some(mut c) => Some(c.wait().map_err(|e| VideoError::io(&self.dest, e))?),
            None => None,
        };
        if let Some(t) = self.log_thread.take() {
            let _ = t.join();
        }
        if status.is_some_and(|s| !s.success()) {
            return Err(VideoError::Tool {
                program: "ffmpeg",
                message: self.log_tail(),
            });
        }
        if self.frames == 0 {
            return Err(VideoError::InvalidFormat("no frames were written".into()));
        }
        if self.cancelled() {
            return Err(VideoError::Cancelled);
        }
        let duration_s = self.frames as f64 / self.fps as f64;
        let encoded = self.encoded.take();
        let final_tmp = match (self.muxed.take(), encoded) {
            (Some(muxed), Some(encoded)) => {
                let dir = self
                    .speech_dir
                    .as_ref()
                    .map(|d| d.path().to_path_buf())
                    .unwrap_or_else(std::env::temp_dir);
                let srt_path = dir.join("subtitles.srt");
                let cues = srt(&self.utterances, duration_s);
                let audible =
                    self.audio && self.clips.iter().any(|c| c.utterance.start_s < duration_s);
                if cues.is_empty() && !audible {
                    // Every utterance starts after the end: nothing to add.
                    encoded
                } else {
                    if !cues.is_empty() {
                        std::fs::write(&srt_path, cues)
                            .map_err(|e| VideoError::io(&srt_path, e))?;
                    }
                    let clips: Vec<SpokenClip> = self
                        .clips
                        .iter()
                        .filter(|c| c.utterance.start_s < duration_s)
                        .cloned()
                        .collect();
                    mux(
                        encoded.path(),
                        &clips,
                        audible,
                        srt_path.exists().then_some(srt_path.as_path()),
                        duration_s,
                        muxed.path(),
                    )?;
                    muxed
                }
            }
            (None, Some(encoded)) => encoded,
            _ => {
                return Err(VideoError::InvalidFormat("writer already finished".into()));
            }
        };
        std::fs::rename(final_tmp.path(), &self.dest).map_err(|e| VideoError::io(&self.dest, e))?;
        final_tmp.keep();
        self.progress.finish();
        Ok(VideoSummary {
            path: self.dest.clone(),
            frames: self.frames,
            duration_s,
            poster,
        })
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        self.tx = None;
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
        if let Some(t) = self.pipe_thread.take() {
            let _ = t.join();
        }
        if let Some(t) = self.log_thread.take() {
            let _ = t.join();
        }
        if !self.progress.is_finished() {
            self.progress.abandon();
        }
        // TempPath guards remove the partial files and the speech directory.
    }
}

fn display_name(dest: &Path) -> String {
    dest.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Writer thread: frames to ffmpeg's stdin; saves the poster frame; recycles buffers.
fn pipe_frames(
    mut stdin: std::process::ChildStdin,
    rx: Receiver<Vec<u8>>,
    recycle: mpsc::Sender<Vec<u8>>,
    poster: Option<Poster>,
    width: u32,
    height: u32,
) -> Result<Option<PathBuf>, VideoError> {
    let mut last: Option<Vec<u8>> = None;
    let mut poster_done = None;
    let save = |frame: &[u8], p: &Poster| -> Result<PathBuf, VideoError> {
        let img = image::RgbaImage::from_raw(width, height, frame.to_vec()).ok_or(
            VideoError::FrameSize {
                got: frame.len(),
                expected: (width * height * 4) as usize,
            },
        )?;
        save_png(&img, &p.path)?;
        Ok(p.path.clone())
    };
    for (index, frame) in rx.into_iter().enumerate() {
        if let Some(p) = poster.as_ref().filter(|p| p.frame == index as u64) {
            poster_done = Some(save(&frame, p)?);
        }
        stdin
            .write_all(&frame)
            .map_err(|e| VideoError::io("ffmpeg stdin", e))?;
        if let Some(old) = last.replace(frame) {
            let _ = recycle.send(old);
        }
    }
    if let (Some(p), None, Some(frame)) = (&poster, &poster_done, &last) {
        poster_done = Some(save(frame, p)?);
    }
    drop(stdin);
    Ok(poster_done)
}
