//! Speech synthesis with espeak-ng and the subtitle (SRT) file for the mux.

use super::error::VideoError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

/// One spoken line: synthesized, placed at `start_s` in the audio track, and shown in the
/// soft subtitle track for as long as the speech lasts.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// Seconds from the start of the video.
    pub start_s: f64,
    pub text: String,
    /// Who speaks; picks the voice (a name containing "robot" gets a male-ish robot voice,
    /// anyone else a female-ish voice) and prefixes the subtitle.
    pub speaker: String,
}

/// A synthesized utterance: its WAV file and length.
#[derive(Clone, Debug)]
pub struct SpokenClip {
    pub utterance: Utterance,
    pub wav: PathBuf,
    pub duration_s: f64,
}

fn voice_for(speaker: &str) -> &'static str {
    if speaker.to_lowercase().contains("robot") {
        "en-us+m3"
    } else {
        "en-us+f2"
    }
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

/// Synthesizes each utterance into `dir/utterance_<i>.wav`.
pub fn synthesize(utterances: &[Utterance], dir: &Path) -> Result<Vec<SpokenClip>, VideoError> {
    utterances
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let wav = dir.join(format!("utterance_{i}.wav"));
            let out = Command::new("espeak-ng")
                .arg("-v")
                .arg(voice_for(&u.speaker))
                .arg("-s")
                .arg("160")
                .arg("-w")
                .arg(&wav)
                .arg("--")
                .arg(&u.text)
                .output()
                .map_err(|e| match e.kind() {
                    std::io::ErrorKind::NotFound => VideoError::MissingTool {
                        program: "espeak-ng",
                        package: "espeak-ng",
                    },
                    // Regression (issue 14): a NUL in the text was reported as a missing
                    // espeak-ng.
                    _ => VideoError::Tool {
                        program: "espeak-ng",
                        message: format!("cannot run it on {:?}: {e}", u.text),
                    },
                })?;
            if !out.status.success() {
                return Err(VideoError::Tool {
                    program: "espeak-ng",
                    message: String::from_utf8_lossy(&out.stderr).trim().to_string(),
                });
            }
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

/// SRT text: one cue per utterance from its start for its spoken length (at least 1 s),
/// cut at `video_end_s` (cues starting after it are dropped, so the track never outlasts the
/// video).
pub fn srt(utterances: &[Utterance], durations: &[f64], video_end_s: f64) -> String {
    let mut s = String::new();
    let mut n = 0;
    for (u, d) in utterances.iter().zip(durations) {
        if u.start_s >= video_end_s {
            continue;
        }
        n += 1;
        let i = n - 1;
        let end = (u.start_s + d.max(1.0)).min(video_end_s);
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
        };
        assert_eq!(
            srt(std::slice::from_ref(&u), &[0.5], 10.0),
            "1\n00:00:01,000 --> 00:00:02,000\nRobot: Hi\n\n"
        );
        assert_eq!(
            srt(std::slice::from_ref(&u), &[0.5], 1.5),
            "1\n00:00:01,000 --> 00:00:01,500\nRobot: Hi\n\n"
        );
        assert_eq!(srt(&[u], &[0.5], 1.0), "");
    }
}
