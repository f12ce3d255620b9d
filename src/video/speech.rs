//! Speech synthesis with espeak-ng and the subtitle (SRT) file for the mux.

use super::error::VideoError;
use crate::scene::VoiceSpec;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// Characters per second a viewer reads a caption at (the usual subtitling guideline).
pub const READING_CHARS_PER_S: f64 = 17.0;
/// The shortest time a caption stays on screen.
pub const MIN_CAPTION_S: f64 = 1.5;
/// The pause between the end of one line (its caption) and the start of the next.
pub const TURN_GAP_S: f64 = 0.4;

/// How long a caption of `text` needs to be read: max(1.5 s, characters / 17 per second).
pub fn reading_seconds(text: &str) -> f64 {
    (text.chars().count() as f64 / READING_CHARS_PER_S).max(MIN_CAPTION_S)
}

/// One spoken line: synthesized, placed at `start_s` in the audio track, and shown in the
/// soft subtitle track for `caption_s` (at least its reading time).
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// Seconds from the start of the video.
    pub start_s: f64,
    pub text: String,
    /// Who speaks; prefixes the subtitle.
    pub speaker: String,
    /// The voice it is spoken in.
    pub voice: VoiceSpec,
    /// How long the line holds the floor and its caption stays on screen: its audio's
    /// length or its reading time, whichever is longer (see [`line_slot_seconds`]).
    pub caption_s: f64,
}

/// What espeak-ng said a line takes, per voice and text: the planner's model, the world
/// and the render all ask for the same lines, and synthesis takes ~30 ms a line.
static MEASURED: Mutex<BTreeMap<(VoiceSpec, String), f64>> = Mutex::new(BTreeMap::new());

/// The length of `text` spoken in `voice`, in seconds, synthesized by espeak-ng once per
/// process (then remembered).
pub fn spoken_seconds(voice: &VoiceSpec, text: &str) -> Result<f64, VideoError> {
    let key = (voice.clone(), text.to_string());
    if let Some(&s) = MEASURED.lock().map_err(|_| poisoned())?.get(&key) {
        return Ok(s);
    }
    // Unique per call: two threads may measure the same line at once.
    static CALLS: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let wav = crate::cleanup::TempPath::new(
        std::env::temp_dir().join(format!("virtuesim-measure-{}-{n}.wav", std::process::id())),
    );
    speak_to(voice, text, wav.path())?;
    let seconds = wav_duration(wav.path())?;
    MEASURED
        .lock()
        .map_err(|_| poisoned())?
        .insert(key, seconds);
    Ok(seconds)
}

fn poisoned() -> VideoError {
    VideoError::Tool {
        program: "espeak-ng",
        message: "a thread measuring speech panicked".into(),
    }
}

/// How long a line holds the floor: its synthesized audio or its reading time, whichever
/// is longer. The caption stays on screen that long, the next line starts
/// [`TURN_GAP_S`] after it, and the task model's clock counts it.
pub fn line_slot_seconds(voice: &VoiceSpec, text: &str) -> Result<f64, VideoError> {
    Ok(spoken_seconds(voice, text)?.max(reading_seconds(text)))
}

/// A synthesized utterance: its WAV file and length.
#[derive(Clone, Debug)]
pub struct SpokenClip {
    pub utterance: Utterance,
    pub wav: PathBuf,
    pub duration_s: f64,
}

/// Length of a PCM WAV from its header (espeak-ng writes a plain 44-byte header).
fn wav_duration(path: &Path) -> Result<f64, VideoError> {
    let bytes = std::fs::read(path).map_err(|e| VideoError::io(path, e))?;
    if bytes.len() < 44 || &bytes[0..4] != b"RIFF" {
        // Regression (issue 14): a full temp filesystem gave only "not a WAV file".
        let why = if bytes.len() < 44 {
            format!(
                "{} holds {} bytes, not a whole WAV file: espeak-ng could not write it (is the filesystem of the temp dir full? set TMPDIR to another one)",
                path.display(),
                bytes.len()
            )
        } else {
            format!("{} is not a WAV file", path.display())
        };
        return Err(VideoError::Tool {
            program: "espeak-ng",
            message: why,
        });
    }
    let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]) as f64;
    let u32_at =
        |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]) as f64;
    let (channels, rate, bits) = (u16_at(22), u32_at(24), u16_at(34));
    let bytes_per_s = (channels * rate * bits / 8.0).max(1.0);
    Ok((bytes.len() - 44) as f64 / bytes_per_s)
}

/// Speaks `text` in `voice` into the WAV file `wav` (the text goes after `--`, so a line
/// that looks like an option is spoken, not obeyed).
fn speak_to(voice: &VoiceSpec, text: &str, wav: &Path) -> Result<(), VideoError> {
    let out = Command::new("espeak-ng")
        .arg("-v")
        .arg(&voice.name)
        .arg("-s")
        .arg(voice.rate_wpm.to_string())
        .arg("-p")
        .arg(voice.pitch.to_string())
        .arg("-w")
        .arg(wav)
        .arg("--")
        .arg(text)
        .output()
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => VideoError::MissingTool {
                program: "espeak-ng",
                package: "espeak-ng",
            },
            // Regression (issue 14): a NUL in the text was reported as a missing espeak-ng.
            _ => VideoError::Tool {
                program: "espeak-ng",
                message: format!("cannot run it on {text:?}: {e}"),
            },
        })?;
    if !out.status.success() {
        return Err(VideoError::Tool {
            program: "espeak-ng",
            message: String::from_utf8_lossy(&out.stderr).trim().to_string(),
        });
    }
    Ok(())
}

/// Synthesizes each utterance into `dir/utterance_<i>.wav`.
pub fn synthesize(utterances: &[Utterance], dir: &Path) -> Result<Vec<SpokenClip>, VideoError> {
    utterances
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let wav = dir.join(format!("utterance_{i}.wav"));
            speak_to(&u.voice, &u.text, &wav)?;
            Ok(SpokenClip {
                utterance: u.clone(),
                duration_s: wav_duration(&wav)?,
                wav,
            })
        })
        .collect()
}

fn srt_time(t: f64) -> String {
    let ms = (t.max(0.0) * 1000.0).round() as u64;
    format!(
        "{:02}:{:02}:{:02},{:03}",
        ms / 3_600_000,
        ms / 60_000 % 60,
        ms / 1000 % 60,
        ms % 1000
    )
}

/// SRT text: one cue per utterance from its start for its caption time (at least its
/// reading time), cut at `video_end_s` (cues starting after it are dropped, so the track
/// never outlasts the video).
pub fn srt(utterances: &[Utterance], video_end_s: f64) -> String {
    let mut s = String::new();
    let mut n = 0;
    for u in utterances {
        if u.start_s >= video_end_s {
            continue;
        }
        n += 1;
        let i = n - 1;
        let shown = u.caption_s.max(reading_seconds(&u.text));
        let end = (u.start_s + shown).min(video_end_s);
        let who = if u.speaker.is_empty() {
            String::new()
        } else {
            format!("{}: ", u.speaker)
        };
        let _ = write!(
            s,
            "{}\n{} --> {}\n{}{}\n\n",
            i + 1,
            srt_time(u.start_s),
            srt_time(end),
            who,
            // No control character reaches the track: a `\r` or `\n` would start a cue of
            // its own (the sources refuse them; this is the last line of defence).
            u.text
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect::<String>()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srt_times_format() {
        assert_eq!(srt_time(3725.5), "01:02:05,500");
        let u = Utterance {
            start_s: 1.0,
            text: "Hi".into(),
            speaker: "Robot".into(),
            voice: crate::scene::default_robot_voice(),
            caption_s: 0.5,
        };
        // Shown for its reading time (1.5 s), not the 0.5 s asked for.
        assert_eq!(
            srt(std::slice::from_ref(&u), 10.0),
            "1\n00:00:01,000 --> 00:00:02,500\nRobot: Hi\n\n"
        );
        assert_eq!(
            srt(std::slice::from_ref(&u), 1.5),
            "1\n00:00:01,000 --> 00:00:01,500\nRobot: Hi\n\n"
        );
        assert_eq!(srt(&[u], 1.0), "");
    }
}
