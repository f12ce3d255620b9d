//! `virtuesim render`: until the planner-driven study conditions exist (issue 6), this renders
//! the scripted demo of the scene: the arm and the human working, a hand-over, spoken lines.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use virtuesim::episode::render_demo;

use super::validate::load_scene;

#[derive(clap::Args)]
pub struct Args {
    #[arg(long, default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
    /// Output folder (default: videos/<scene name>/).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Camera id from the scene (default: its first camera).
    #[arg(long)]
    camera: Option<String>,
    /// Override the camera's resolution, e.g. 640x360 (even numbers).
    #[arg(long, value_parser = parse_resolution)]
    resolution: Option<(u32, u32)>,
    /// Override the camera's frame rate (must divide the physics rate).
    #[arg(long)]
    fps: Option<u32>,
    /// Stop after this many simulated seconds.
    #[arg(long, default_value_t = 90.0)]
    max_seconds: f64,
    /// Leave speech audio out (subtitles stay).
    #[arg(long)]
    no_audio: bool,
    /// Draw the researcher overlay (time, current actions). Off for participants.
    #[arg(long)]
    overlay: bool,
}

pub fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or("write the resolution as WIDTHxHEIGHT, e.g. 1280x720")?;
    let w: u32 = w.trim().parse().map_err(|_| format!("`{w}` is not a width in pixels"))?;
    let h: u32 = h.trim().parse().map_err(|_| format!("`{h}` is not a height in pixels"))?;
    if w == 0 || h == 0 || w % 2 == 1 || h % 2 == 1 {
        return Err(format!("{w}x{h}: width and height must be even and non-zero (H.264 yuv420p)"));
    }
    Ok((w, h))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let scene = Arc::new(load_scene(&args.scene)?);
    let mut camera = match &args.camera {
        Some(id) => scene.file.cameras.iter().find(|c| &c.id == id).cloned().ok_or_else(|| anyhow::anyhow!("the scene has no camera `{id}`"))?,
        None => scene.file.cameras[0].clone(),
    };
    if let Some(res) = args.resolution {
        camera.resolution = res;
    }
    if let Some(fps) = args.fps {
        anyhow::ensure!(fps > 0 && scene.file.timing.physics_hz % fps == 0, "--fps {fps} must divide the physics rate ({} Hz)", scene.file.timing.physics_hz);
        camera.fps = fps;
    }
    let out = args.out.unwrap_or_else(|| PathBuf::from("videos").join(&scene.file.name));
    let started = Instant::now();
    let output = render_demo(scene, &camera, &out, args.max_seconds, !args.no_audio, args.overlay, None)?;
    let wall = started.elapsed().as_secs_f64();
    let duration = output.summary.duration_s;
    eprintln!(
        "wrote {} ({:.1} s of video, {} frames) and {} in {:.1} s wall ({:.2}x the video's duration)",
        output.video.display(),
        duration,
        output.summary.frames,
        output.poster.display(),
        wall,
        wall / duration.max(1e-9)
    );
    Ok(())
}
