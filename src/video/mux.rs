//! Second pass: adds the speech audio (AAC) and the soft subtitles (mov_text) to the encoded
//! video, copying the video stream.

use super::error::VideoError;
use super::speech::SpokenClip;
use std::path::Path;
use std::process::Command;

/// Tail of a tool's stderr for error messages.
pub fn tail(stderr: &[u8]) -> String {
    let s = String::from_utf8_lossy(stderr);
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// Muxes `video` (H.264 MP4) + the clips (each delayed to its start) + `srt` into `out`,
/// cut to exactly `duration_s`. `with_audio` false leaves the audio out; `srt` `None` (no cue
/// inside the video) leaves the subtitle track out.
pub fn mux(
    video: &Path,
    clips: &[SpokenClip],
    with_audio: bool,
    srt: Option<&Path>,
    duration_s: f64,
    out: &Path,
) -> Result<(), VideoError> {
    let mut cmd = Command::new("ffmpeg");
    cmd.args(["-hide_banner", "-nostdin", "-loglevel", "error", "-y", "-i"])
        .arg(video);
    let audio_inputs: &[SpokenClip] = if with_audio { clips } else { &[] };
    for c in audio_inputs {
        cmd.arg("-i").arg(&c.wav);
    }
    if let Some(srt) = srt {
        cmd.arg("-i").arg(srt);
    }
    let srt_index = 1 + audio_inputs.len();
    cmd.args(["-map", "0:v"]);
    if !audio_inputs.is_empty() {
        let mut graph = String::new();
        for (i, c) in audio_inputs.iter().enumerate() {
            let ms = (c.utterance.start_s.max(0.0) * 1000.0).round() as u64;
            graph.push_str(&format!("[{}:a]adelay={ms}:all=1[a{i}];", i + 1));
        }
        for i in 0..audio_inputs.len() {
            graph.push_str(&format!("[a{i}]"));
        }
        graph.push_str(&format!(
            "amix=inputs={}:normalize=0:duration=longest,aresample=48000,apad[aout]",
            audio_inputs.len()
        ));
        cmd.arg("-filter_complex").arg(graph);
        cmd.args(["-map", "[aout]", "-c:a", "aac", "-b:a", "128k"]);
    }
    if srt.is_some() {
        cmd.args(["-map", &format!("{srt_index}:s")]);
        cmd.args(["-c:s", "mov_text", "-metadata:s:s:0", "language=eng"]);
    }
    cmd.args([
        "-c:v",
        "copy",
        "-t",
        &format!("{duration_s:.3}"),
        "-movflags",
        "+faststart",
        "-f",
        "mp4",
    ])
    .arg(out);
    let output = cmd.output().map_err(|_| VideoError::MissingTool {
        program: "ffmpeg",
        package: "ffmpeg",
    })?;
    if !output.status.success() {
        return Err(VideoError::Tool {
            program: "ffmpeg (mux)",
            message: tail(&output.stderr),
        });
    }
    Ok(())
}
