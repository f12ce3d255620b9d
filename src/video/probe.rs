//! Reading videos back: ffprobe metadata, one decoded frame, the audio as PCM.

use super::error::VideoError;
use super::mux::tail;
use serde::Serialize;
use serde_json::Value;
use std::path::Path;
use std::process::Command;

/// What ffprobe reports about an MP4's first video stream (and whether audio/subtitles exist).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeInfo {
    pub codec: String,
    pub pix_fmt: String,
    pub color_space: Option<String>,
    pub color_primaries: Option<String>,
    pub color_transfer: Option<String>,
    pub color_range: Option<String>,
    pub width: u32,
    pub height: u32,
    /// Decoded frame count (`-count_frames`): exact, but decodes the whole video.
    pub frames: u64,
    pub duration_s: f64,
    pub fps: f64,
    pub has_audio: bool,
    pub has_subtitles: bool,
    pub audio_codec: Option<String>,
    pub subtitle_codec: Option<String>,
}

fn run(program: &'static str, args: &[&str], path: &Path) -> Result<Vec<u8>, VideoError> {
    let out = Command::new(program)
        .args(args)
        .arg(path)
        .output()
        .map_err(|_| VideoError::MissingTool {
            program,
            package: "ffmpeg",
        })?;
    if !out.status.success() {
        return Err(VideoError::Tool {
            program,
            message: format!("{}: {}", path.display(), tail(&out.stderr)),
        });
    }
    Ok(out.stdout)
}

fn probe_json(path: &Path, count_frames: bool) -> Result<Value, VideoError> {
    let mut args = vec![
        "-v",
        "error",
        "-show_streams",
        "-show_format",
        "-of",
        "json",
    ];
    if count_frames {
        args.push("-count_frames");
    }
    let out = run("ffprobe", &args, path)?;
    serde_json::from_slice(&out).map_err(|e| VideoError::Probe {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn text(v: &Value, key: &str) -> Option<String> {
    v.get(key).and_then(Value::as_str).map(str::to_string)
}

fn number(v: &Value, key: &str) -> Option<f64> {
    match v.get(key)? {
        Value::String(s) => s.parse().ok(),
        Value::Number(n) => n.as_f64(),
        _ => None,
    }
}

fn rate(s: &str) -> f64 {
    match s.split_once('/') {
        Some((a, b)) => {
            let (a, b): (f64, f64) = (a.parse().unwrap_or(0.0), b.parse().unwrap_or(1.0));
            if b == 0.0 { 0.0 } else { a / b }
        }
        None => s.parse().unwrap_or(0.0),
    }
}

fn streams<'a>(json: &'a Value, kind: &str) -> Vec<&'a Value> {
    json.get("streams")
        .and_then(Value::as_array)
        .map(|a| {
            a.iter()
                .filter(|s| s.get("codec_type").and_then(Value::as_str) == Some(kind))
                .collect()
        })
        .unwrap_or_default()
}

/// Probes `path` with `ffprobe -count_frames -show_streams -show_format -of json`.
pub fn probe(path: &Path) -> Result<ProbeInfo, VideoError> {
    let json = probe_json(path, true)?;
    let bad = |m: &str| VideoError::Probe {
        path: path.to_path_buf(),
        message: m.to_string(),
    };
    let video = *streams(&json, "video")
        .first()
        .ok_or_else(|| bad("no video stream"))?;
    let audio = streams(&json, "audio");
    let subs = streams(&json, "subtitle");
    let duration_s = json
        .get("format")
        .and_then(|f| number(f, "duration"))
        .or_else(|| number(video, "duration"))
        .unwrap_or(0.0);
    Ok(ProbeInfo {
        codec: text(video, "codec_name").unwrap_or_default(),
        pix_fmt: text(video, "pix_fmt").unwrap_or_default(),
        color_space: text(video, "color_space"),
        color_primaries: text(video, "color_primaries"),
        color_transfer: text(video, "color_transfer"),
        color_range: text(video, "color_range"),
        width: number(video, "width").unwrap_or(0.0) as u32,
        height: number(video, "height").unwrap_or(0.0) as u32,
        frames: number(video, "nb_read_frames")
            .or_else(|| number(video, "nb_frames"))
            .unwrap_or(0.0) as u64,
        duration_s,
        fps: text(video, "avg_frame_rate")
            .map(|r| rate(&r))
            .unwrap_or(0.0),
        has_audio: !audio.is_empty(),
        has_subtitles: !subs.is_empty(),
        audio_codec: audio.first().and_then(|a| text(a, "codec_name")),
        subtitle_codec: subs.first().and_then(|s| text(s, "codec_name")),
    })
}

/// Decodes the frame shown at `t_s` seconds to RGBA8 sRGB (assumes BT.709 limited range, as
/// this crate writes). Hazard: ffmpeg seeks to the nearest frame at or after `t_s`.
pub fn decode_frame_at(path: &Path, t_s: f64) -> Result<image::RgbaImage, VideoError> {
    let json = probe_json(path, false)?;
    let video = *streams(&json, "video")
        .first()
        .ok_or_else(|| VideoError::Probe {
            path: path.to_path_buf(),
            message: "no video stream".into(),
        })?;
    let w = number(video, "width").unwrap_or(0.0) as u32;
    let h = number(video, "height").unwrap_or(0.0) as u32;
    let t = format!("{:.4}", t_s.max(0.0));
    let out = Command::new("ffmpeg")
        .args([
            "-hide_banner",
            "-nostdin",
            "-loglevel",
            "error",
            "-ss",
            &t,
            "-i",
        ])
        .arg(path)
        .args([
            "-frames:v",
            "1",
            "-vf",
            "scale=in_color_matrix=bt709:in_range=tv,format=rgba",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
            "pipe:1",
        ])
        .output()
        .map_err(|_| VideoError::MissingTool {
            program: "ffmpeg",
            package: "ffmpeg",
        })?;
    if !out.status.success() {
        return Err(VideoError::Tool {
            program: "ffmpeg",
            message: tail(&out.stderr),
        });
    }
    let got = out.stdout.len();
    image::RgbaImage::from_raw(w, h, out.stdout).ok_or(VideoError::FrameSize {
        got,
        expected: (w * h * 4) as usize,
    })
}

/// Decodes the first audio stream to mono signed 16-bit PCM at `sample_rate`.
pub fn decode_audio_mono(path: &Path, sample_rate: u32) -> Result<Vec<i16>, VideoError> {
    let ar = sample_rate.to_string();
    let out = Command::new("ffmpeg")
        .args(["-hide_banner", "-nostdin", "-loglevel", "error", "-i"])
        .arg(path)
        .args([
            "-vn", "-map", "0:a:0", "-f", "s16le", "-ac", "1", "-ar", &ar, "pipe:1",
        ])
        .output()
        .map_err(|_| VideoError::MissingTool {
            program: "ffmpeg",
            package: "ffmpeg",
        })?;
    if !out.status.success() {
        return Err(VideoError::Tool {
            program: "ffmpeg",
            message: tail(&out.stderr),
        });
    }
    Ok(out
        .stdout
        .chunks_exact(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect())
}
