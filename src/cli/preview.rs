//! `virtuesim preview SCENE`: a still PNG of the scene's initial state from each camera, so a
//! researcher editing a scene sees the result at once; `--watch` re-renders on every save.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant, SystemTime};

use virtuesim::render::world_view::frame_scene;
use virtuesim::render::{RenderOptions, Renderer, save_png};
use virtuesim::world::World;

use virtuesim::scene::{Scene, SceneError};

use super::validate::reported;

#[derive(clap::Args)]
pub struct Args {
    #[arg(default_value = "assets/scenes/toolkit.ron")]
    scene: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "videos/preview")]
    out: PathBuf,
    /// Re-render whenever the scene file changes (Ctrl-C to stop).
    #[arg(long)]
    watch: bool,
    /// Hide the area labels.
    #[arg(long)]
    no_labels: bool,
}

/// For a scene that parses but does not validate: a top-down sketch of what can be drawn,
/// the problems marked (issue 14), then the validator's refusal (exit 2).
fn sketch_invalid(path: &Path, out: &Path, error: SceneError) -> anyhow::Error {
    let diagnostics = error.diagnostics().to_vec();
    let refusal = reported(error);
    if diagnostics.is_empty() {
        return refusal;
    }
    let Ok(text) = virtuesim::input::read_text(path, virtuesim::input::MAX_INPUT_BYTES) else {
        return refusal;
    };
    let Ok(file) = virtuesim::scene::parse_scene(&text) else {
        return refusal;
    };
    let name = if virtuesim::input::check_plain_name(&file.name).is_ok() {
        file.name.clone()
    } else {
        "scene".to_string()
    };
    let sketch = out.join(format!("{name}_problems.png"));
    let drawn = std::fs::create_dir_all(out)
        .map_err(anyhow::Error::from)
        .and_then(|()| {
            virtuesim::render::sketch::write_layout_sketch(&file, &diagnostics, &sketch)
        });
    match drawn {
        Ok(()) => {
            eprintln!(
                "the scene does not validate; wrote a sketch of its layout with the problems marked: {}",
                sketch.display()
            );
        }
        Err(e) => eprintln!("the scene does not validate, and no sketch could be drawn: {e:#}"),
    }
    refusal
}

fn render_once(path: &Path, out: &Path, labels: bool) -> anyhow::Result<()> {
    let started = Instant::now();
    let scene = Arc::new(Scene::load(path).map_err(|e| sketch_invalid(path, out, e))?);
    let world = World::new(scene.clone())?;
    std::fs::create_dir_all(out)?;
    for camera in &scene.file.cameras {
        let (w, h) = camera.resolution;
        let mut renderer = Renderer::new(w, h, RenderOptions::default())?;
        let mut frame = frame_scene(&world, camera, preview_labels(&scene, labels));
        // What a scene author needs to see coming: where each speaker's longest line goes.
        let samples = virtuesim::episode::sample_lines(&scene);
        virtuesim::episode::add_speech_bubbles(&world, &mut frame, samples.iter());
        let image = renderer.render_to_image(&frame)?;
        let file = out.join(format!("{}_{}.png", scene.file.name, camera.id));
        save_png(&image, &file)?;
        eprintln!(
            "wrote {} ({w}x{h}, {})",
            file.display(),
            renderer.adapter_summary()
        );
    }
    eprintln!("preview took {:.2} s", started.elapsed().as_secs_f64());
    Ok(())
}

fn modified(path: &Path) -> Option<SystemTime> {
    std::fs::metadata(path).and_then(|m| m.modified()).ok()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    if !args.watch {
        return render_once(&args.scene, &args.out, !args.no_labels);
    }
    let mut last = None;
    loop {
        let now = modified(&args.scene);
        if now != last {
            last = now;
            // In watch mode a broken scene is reported and watching goes on.
            if let Err(e) = render_once(&args.scene, &args.out, !args.no_labels) {
                eprintln!("{e:#}");
            }
            eprintln!(
                "watching {} for changes (Ctrl-C to stop)",
                args.scene.display()
            );
        }
        std::thread::sleep(Duration::from_millis(300));
    }
}

/// Previews show area labels (unless turned off) and item labels when the scene asks for them.
fn preview_labels(scene: &Scene, labels: bool) -> virtuesim::render::world_view::Labels {
    virtuesim::render::world_view::Labels {
        areas: labels,
        items: labels && scene.file.labels.items,
    }
}
