//! Speed benchmark: render + read-back, encode only, and end to end into a real MP4.

use super::cpu_time::{CpuTime, load_average};
use super::error::VideoError;
use super::options::VideoOptions;
use super::render_video::render_video;
use super::temp::TempPath;
use super::writer::VideoWriter;
use crate::render::{FrameScene, RenderOptions, Renderer};
use indicatif::ProgressBar;
use serde::Serialize;
use std::fmt;
use std::time::Instant;

/// What to benchmark.
#[derive(Clone, Debug)]
pub struct BenchConfig {
    pub width: u32,
    pub height: u32,
    pub fps: u32,
    pub frames: u32,
    pub render: RenderOptions,
    pub preset: String,
    pub crf: u32,
}

impl Default for BenchConfig {
    fn default() -> Self {
        Self {
            width: 1280,
            height: 720,
            fps: 30,
            frames: 150,
            render: RenderOptions::default(),
            preset: VideoOptions::new(1280, 720, 30).preset,
            crf: 20,
        }
    }
}

/// Measured throughput, frames per second.
#[derive(Clone, Debug, Serialize)]
pub struct RenderBenchReport {
    pub adapter: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub items: usize,
    pub anti_aliasing: bool,
    pub shadow_map_size: u32,
    pub preset: String,
    pub first_frame_ms: f64,
    pub render_readback_fps: f64,
    pub encode_only_fps: f64,
    pub end_to_end_fps: f64,
    /// CPU milliseconds per frame (user + system, all threads; `None` off Linux): this
    /// process while rendering and reading back.
    pub render_cpu_ms: Option<f64>,
    /// ffmpeg (x264 and the RGB to YUV conversion) while encoding pre-rendered frames.
    pub encode_cpu_ms: Option<f64>,
    /// This process and ffmpeg together, end to end.
    pub end_to_end_cpu_ms: Option<f64>,
    /// 1-minute load average when the benchmark started (other processes skew wall times).
    pub load_average: Option<f64>,
    pub mp4_bytes: u64,
}

impl fmt::Display for RenderBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "adapter:            {}", self.adapter)?;
        writeln!(
            f,
            "scene:              {} items, {}x{}, {} frames, FXAA {}, shadow map {}, x264 {}",
            self.items,
            self.width,
            self.height,
            self.frames,
            if self.anti_aliasing { "on" } else { "off" },
            self.shadow_map_size,
            self.preset
        )?;
        writeln!(f, "first frame:        {:.1} ms", self.first_frame_ms)?;
        writeln!(f, "render + read-back: {:.1} fps", self.render_readback_fps)?;
        writeln!(f, "encode only:        {:.1} fps", self.encode_only_fps)?;
        let ms = |v: Option<f64>| v.map_or("?".into(), |v| format!("{v:.1}"));
        writeln!(
            f,
            "end to end:         {:.1} fps ({} bytes MP4)",
            self.end_to_end_fps, self.mp4_bytes
        )?;
        write!(
            f,
            "CPU ms per frame:   render {}, encode {}, end to end {} (load average {})",
            ms(self.render_cpu_ms),
            ms(self.encode_cpu_ms),
            ms(self.end_to_end_cpu_ms),
            self.load_average.map_or("?".into(), |l| format!("{l:.2}"))
        )
    }
}

/// Benchmarks `scene_at(frame)` (called once per frame, so motion can be included).
pub fn bench(
    scene_at: impl Fn(u32) -> FrameScene,
    config: &BenchConfig,
) -> Result<RenderBenchReport, VideoError> {
    let n = config.frames.max(2);
    let load_average = load_average();
    let per_frame = |a: Option<CpuTime>, b: Option<CpuTime>, pick: fn((f64, f64)) -> f64| {
        Some(pick(b?.since(&a?)) * 1000.0 / n as f64)
    };
    let mut renderer = Renderer::new(config.width, config.height, config.render.clone())?;
    let dir = TempPath::new_dir("virtuesim-bench")
        .map_err(|e| VideoError::io(std::env::temp_dir(), e))?;
    let scenes: Vec<FrameScene> = (0..n).map(&scene_at).collect();

    let t0 = Instant::now();
    renderer.render_to_image(&scenes[0])?;
    let first_frame_ms = t0.elapsed().as_secs_f64() * 1000.0;

    // Render + read-back, pipelined; keep up to 30 distinct frames for the encode test.
    let mut kept: Vec<Vec<u8>> = Vec::new();
    let mut buf = Vec::new();
    let t0 = Instant::now();
    let c0 = CpuTime::now();
    for s in &scenes {
        if renderer.render_pipelined(s, &mut buf)? && kept.len() < 30 {
            kept.push(buf.clone());
        }
    }
    renderer.finish_pipelined(&mut buf)?;
    let render_readback_fps = n as f64 / t0.elapsed().as_secs_f64();
    let render_cpu_ms = per_frame(c0, CpuTime::now(), |(own, _)| own);

    let options = || {
        let mut o = VideoOptions::new(config.width, config.height, config.fps);
        o.preset = config.preset.clone();
        o.crf = config.crf;
        o.audio = false;
        o.progress = Some(ProgressBar::hidden());
        o
    };
    let t0 = Instant::now();
    let c0 = CpuTime::now();
    let mut writer = VideoWriter::create(&dir.path().join("encode.mp4"), options())?;
    for i in 0..n as usize {
        let mut frame = writer.take_buffer();
        frame.clear();
        frame.extend_from_slice(&kept[i % kept.len().max(1)]);
        writer.push_frame(frame)?;
    }
    writer.finish()?;
    let encode_only_fps = n as f64 / t0.elapsed().as_secs_f64();
    let encode_cpu_ms = per_frame(c0, CpuTime::now(), |(_, children)| children);

    let path = dir.path().join("end_to_end.mp4");
    let t0 = Instant::now();
    let c0 = CpuTime::now();
    render_video(&mut renderer, &scenes, &path, options())?;
    let end_to_end_fps = n as f64 / t0.elapsed().as_secs_f64();
    let end_to_end_cpu_ms = per_frame(c0, CpuTime::now(), |(own, children)| own + children);
    let mp4_bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);

    Ok(RenderBenchReport {
        adapter: renderer.adapter_summary(),
        width: config.width,
        height: config.height,
        frames: n,
        items: scenes[0].items.len(),
        anti_aliasing: renderer.options().anti_aliasing,
        shadow_map_size: renderer.options().shadow_map_size,
        preset: config.preset.clone(),
        first_frame_ms,
        render_readback_fps,
        encode_only_fps,
        end_to_end_fps,
        render_cpu_ms,
        encode_cpu_ms,
        end_to_end_cpu_ms,
        load_average,
        mp4_bytes,
    })
}
