//! A video's captions, read back from its subtitle track with ffmpeg (the track the
//! participant's MP4 carries), so the page shows exactly what the video file holds.

use std::path::Path;
use std::process::{Command, Stdio};

use super::design::Cue;

/// The cues of the first subtitle stream of `video` (none when it has no subtitle stream).
pub fn read_captions(video: &Path, has_subtitles: bool) -> Result<Vec<Cue>, String> {
    if !has_subtitles {
        return Ok(Vec::new());
    }
    let out = Command::new("ffmpeg")
        .args(["-v", "error", "-i"])
        .arg(video)
        .args(["-map", "0:s:0", "-f", "srt", "-"])
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("cannot run ffmpeg ({e}); ./scripts/setup.sh installs it"))?;
    if !out.status.success() {
        return Err(format!(
            "ffmpeg could not read the subtitles of {}: {}",
            video.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    parse_srt(&String::from_utf8_lossy(&out.stdout))
}

/// Parses SRT text: blocks of an index, `hh:mm:ss,mmm --> hh:mm:ss,mmm`, and text lines.
pub fn parse_srt(text: &str) -> Result<Vec<Cue>, String> {
    let mut cues = Vec::new();
    let normalised = text.replace("\r\n", "\n");
    for block in normalised.split("\n\n") {
        let lines: Vec<&str> = block.lines().filter(|l| !l.trim().is_empty()).collect();
        let Some(timing_at) = lines.iter().position(|l| l.contains("-->")) else {
            continue;
        };
        let (a, b) = lines[timing_at]
            .split_once("-->")
            .ok_or("a cue without -->")?;
        let start_s = srt_seconds(a.trim())?;
        let end_s = srt_seconds(b.trim())?;
        let text = lines[timing_at + 1..].join(" ");
        cues.push(Cue {
            start_s,
            end_s,
            text,
        });
    }
    Ok(cues)
}

fn srt_seconds(t: &str) -> Result<f64, String> {
    let bad = || format!("`{t}` is not an SRT time");
    let t = t.split_whitespace().next().ok_or_else(bad)?;
    let (hms, ms) = t.split_once([',', '.']).ok_or_else(bad)?;
    let parts: Vec<u64> = hms
        .split(':')
        .map(|p| p.parse().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    let [h, m, s] = parts[..] else {
        return Err(bad());
    };
    let ms: u64 = ms.parse().map_err(|_| bad())?;
    Ok((h * 3600 + m * 60 + s) as f64 + ms as f64 / 1000.0)
}

/// A plain-text transcript: one line per caption with its times.
pub fn transcript(cues: &[Cue]) -> String {
    let clock = |t: f64| {
        let tenths = (t * 10.0).round() as u64;
        format!(
            "{:02}:{:02}.{}",
            tenths / 600,
            tenths / 10 % 60,
            tenths % 10
        )
    };
    cues.iter()
        .map(|c| format!("[{} – {}] {}\n", clock(c.start_s), clock(c.end_s), c.text))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srt_blocks_become_cues_with_seconds() {
        let cues = parse_srt(
            "1\n00:00:07,900 --> 00:00:10,450\nHuman: Is there a bolt?\n\n2\n00:01:02,000 --> 00:01:03,500\nRobot: Yes.\n",
        )
        .unwrap();
        assert_eq!(cues.len(), 2);
        assert_eq!(cues[0].start_s, 7.9);
        assert_eq!(cues[0].end_s, 10.45);
        assert_eq!(cues[1].start_s, 62.0);
        assert_eq!(cues[1].text, "Robot: Yes.");
        assert_eq!(transcript(&cues[1..]), "[01:02.0 – 01:03.5] Robot: Yes.\n");
    }

    #[test]
    fn a_malformed_time_is_an_error() {
        assert!(parse_srt("1\n00:00:07 --> 00:00:10,450\nx\n").is_err());
    }
}
