//! Video writer tests: real ffmpeg, ffprobe, espeak-ng and the software renderer.
//! They never skip: a missing tool fails with the Debian package to install.

use indicatif::ProgressBar;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use virtuesim::render::{RenderOptions, Renderer, demo::demo_scene};
use virtuesim::video::{
    Poster, Utterance, VideoError, VideoOptions, check_tools, decode_audio_mono, decode_frame_at,
    probe, render_video,
};

const W: u32 = 320;
const H: u32 = 180;
const FPS: u32 = 10;

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create test dir");
    d
}

fn renderer() -> Renderer {
    Renderer::new(W, H, RenderOptions::default())
        .unwrap_or_else(|e| panic!("cannot create the renderer (this test never skips): {e}"))
}

fn options() -> VideoOptions {
    let mut o = VideoOptions::new(W, H, FPS);
    o.progress = Some(ProgressBar::hidden());
    o
}

fn utterance() -> Utterance {
    Utterance {
        start_s: 1.0,
        text: "Here is your cup.".into(),
        speaker: "Robot".into(),
        voice: virtuesim::scene::default_robot_voice(),
        caption_s: 1.5,
    }
}

fn scenes(n: u32) -> Vec<virtuesim::render::FrameScene> {
    (0..n).map(|i| demo_scene(i as f32 / FPS as f32)).collect()
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn tools_are_installed() {
    if let Err(e) = check_tools(true) {
        panic!("{e}");
    }
}

/// 2 s at 10 fps with one utterance: H.264, yuv420p, BT.709, 20 frames, audio + subtitles,
/// the decoded frame matches the render, the speech is where it was placed.
#[test]
fn encode_probe_decode_and_speech() {
    let dir = out_dir("encode");
    let path = dir.join("clip.mp4");
    let poster = dir.join("clip.png");
    let mut r = renderer();
    let frames = scenes(20);
    let mut o = options();
    o.utterances = vec![utterance()];
    o.poster = Some(Poster {
        frame: 5,
        path: poster.clone(),
    });
    o.expected_frames = Some(20);
    let summary = render_video(&mut r, &frames, &path, o).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.frames, 20);
    assert_eq!(summary.poster.as_deref(), Some(poster.as_path()));

    let info = probe(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(info.codec, "h264");
    assert_eq!(info.pix_fmt, "yuv420p");
    assert_eq!(info.color_space.as_deref(), Some("bt709"));
    assert_eq!(info.color_primaries.as_deref(), Some("bt709"));
    assert_eq!(info.color_transfer.as_deref(), Some("bt709"));
    assert_eq!((info.width, info.height), (W, H));
    assert_eq!(info.frames, 20);
    assert!(
        (info.duration_s - 2.0).abs() < 0.15,
        "duration {}",
        info.duration_s
    );
    assert!(info.has_audio, "no audio stream: {info:?}");
    assert!(info.has_subtitles, "no subtitle stream: {info:?}");
    assert_eq!(info.subtitle_codec.as_deref(), Some("mov_text"));
    assert!(
        leftovers(&dir).iter().all(|n| !n.contains("partial")),
        "{:?}",
        leftovers(&dir)
    );

    // Frame at t = 0.55 s is frame 5 (the poster); compare with a fresh render of it.
    let decoded = decode_frame_at(&path, 0.55).unwrap_or_else(|e| panic!("{e}"));
    let rendered = r.render_to_image(&frames[5]).expect("render");
    let poster_img = image::open(&poster).expect("poster").to_rgba8();
    assert_eq!(poster_img, rendered, "poster is frame 5");
    let mean = decoded
        .as_raw()
        .iter()
        .zip(rendered.as_raw())
        .enumerate()
        .filter(|(i, _)| i % 4 != 3)
        .map(|(_, (a, b))| a.abs_diff(*b) as f64)
        .sum::<f64>()
        / (W * H * 3) as f64;
    assert!(
        mean < 6.0,
        "decoded frame differs from the render: mean abs error {mean:.2}"
    );

    // Speech: silent well before 1.0 s, loud within the utterance.
    let pcm = decode_audio_mono(&path, 16_000).unwrap_or_else(|e| panic!("{e}"));
    let rms = |a: f64, b: f64| {
        let s = &pcm[(a * 16_000.0) as usize..((b * 16_000.0) as usize).min(pcm.len())];
        (s.iter().map(|&v| (v as f64).powi(2)).sum::<f64>() / s.len().max(1) as f64).sqrt()
    };
    let before = rms(0.0, 0.8);
    let during = rms(1.05, 1.9);
    assert!(
        before < 50.0,
        "audio before the utterance should be silent, rms {before:.1}"
    );
    assert!(
        during > 500.0,
        "audio during the utterance should be speech, rms {during:.1}"
    );
}

#[test]
fn audio_off_still_has_subtitles() {
    let dir = out_dir("no_audio");
    let path = dir.join("quiet.mp4");
    let mut r = renderer();
    let mut o = options();
    o.utterances = vec![utterance()];
    o.audio = false;
    render_video(&mut r, scenes(15), &path, o).unwrap_or_else(|e| panic!("{e}"));
    let info = probe(&path).unwrap_or_else(|e| panic!("{e}"));
    assert!(!info.has_audio);
    assert!(info.has_subtitles);
    assert_eq!(info.frames, 15);
}

/// An utterance starting after the last frame adds nothing (and does not break the mux).
#[test]
fn utterance_after_the_end_is_dropped() {
    let dir = out_dir("late");
    let path = dir.join("late.mp4");
    let mut r = renderer();
    let mut o = options();
    o.utterances = vec![Utterance {
        start_s: 5.0,
        ..utterance()
    }];
    render_video(&mut r, scenes(10), &path, o).unwrap_or_else(|e| panic!("{e}"));
    let info = probe(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(info.frames, 10);
    assert!(!info.has_subtitles);
    assert!(
        (info.duration_s - 1.0).abs() < 0.15,
        "duration {}",
        info.duration_s
    );
}

#[test]
fn missing_directory_is_an_error_and_leaves_nothing() {
    let dir = out_dir("missing");
    let path = dir.join("no/such/dir/clip.mp4");
    let mut r = renderer();
    let err = render_video(&mut r, scenes(3), &path, options()).expect_err("must fail");
    assert!(matches!(err, VideoError::Io { .. }), "wrong error: {err}");
    assert!(err.to_string().contains("does not exist"), "{err}");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}

#[test]
fn odd_size_is_rejected() {
    let dir = out_dir("odd");
    let mut o = options();
    o.width = 321;
    let err = virtuesim::video::VideoWriter::create(&dir.join("x.mp4"), o).err();
    assert!(matches!(err, Some(VideoError::InvalidFormat(_))), "{err:?}");
}

#[test]
fn cancel_leaves_no_file() {
    let dir = out_dir("cancel");
    let path = dir.join("cancelled.mp4");
    let mut r = renderer();
    let flag = Arc::new(AtomicBool::new(false));
    let mut o = options();
    o.cancel = Some(flag.clone());
    let f2 = flag.clone();
    let frames = scenes(10);
    let iter = frames.iter().enumerate().map(move |(i, s)| {
        if i == 5 {
            f2.store(true, std::sync::atomic::Ordering::Relaxed);
        }
        s
    });
    let err = render_video(&mut r, iter, &path, o).expect_err("must be cancelled");
    assert!(matches!(err, VideoError::Cancelled), "{err}");
    assert!(!path.exists());
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
}
