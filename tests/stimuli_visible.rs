//! Issue 16: what a participant can see. The scene's switches for labels and the
//! picture-in-picture inset reach the frames and the rendered video, and the render's
//! legibility report carries the new figures.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use virtuesim::render::TextAnchor;

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("virtuesim-visible-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The default scene with `extra` fields added at its end, written into `dir` (its relative
/// paths made absolute).
fn variant_scene(dir: &Path, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::repo_path("assets/scenes/toolkit.ron"))
        .expect("scene")
        .replace(
            "\"../robots/",
            &format!("\"{}/", common::repo_path("assets/robots").display()),
        )
        .replace(
            "\"../meshes/",
            &format!("\"{}/", common::repo_path("assets/meshes").display()),
        );
    let end = text.rfind(')').expect("closing parenthesis");
    let text = format!("{}    {extra}\n)\n", &text[..end]);
    let path = dir.join("toolkit.ron");
    std::fs::write(&path, text).expect("write");
    path
}

fn labels_in(scene: &Path) -> (usize, Vec<String>) {
    let scene = std::sync::Arc::new(virtuesim::scene::Scene::load(scene).expect("scene loads"));
    let world = virtuesim::world::World::new(scene.clone()).expect("world");
    let frame = virtuesim::episode::episode_frame(&world, &scene.file.cameras[0], &[], None);
    let labels: Vec<String> = frame
        .texts
        .iter()
        .filter(|t| matches!(t.anchor, TextAnchor::Label { .. }))
        .map(|t| t.text.clone())
        .collect();
    (frame.texts.len(), labels)
}

#[test]
fn area_labels_are_on_in_the_default_videos_and_switched_in_the_scene() {
    let (_, labels) = labels_in(&common::repo_path("assets/scenes/toolkit.ron"));
    assert_eq!(
        labels,
        [
            "Robot's parts",
            "Robot's kit",
            "Shared",
            "Human's kit",
            "Human's parts"
        ],
        "the default scene labels its areas in the videos"
    );
    let dir = temp_dir("labels");
    let (_, labels) = labels_in(&variant_scene(&dir, "labels: (areas: false, items: true),"));
    assert_eq!(
        labels.len(),
        10,
        "one label per item, none per area: {labels:?}"
    );
    assert!(labels.iter().any(|l| l == "hex key") && labels.iter().any(|l| l == "tape measure"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The inset is drawn in its corner inside a white frame, shows another camera's view, and
/// the manifest's legibility report carries the figures.
#[test]
fn an_inset_scene_renders_a_close_up_in_the_corner_and_the_report_has_the_new_figures() {
    let dir = temp_dir("inset");
    let scene = variant_scene(
        &dir,
        "inset: (camera: \"closeup\", corner: TopRight, width: 0.3),",
    );
    let out = dir.join("out");
    let r = Command::new(env!("CARGO_BIN_EXE_virtuesim"))
        .args([
            "render",
            "--resolution",
            "640x360",
            "--fps",
            "10",
            "--sims",
            "2000",
            "--max-seconds",
            "4",
            "--no-audio",
        ])
        .arg("--scene")
        .arg(&scene)
        .arg("--conditions")
        .arg(common::repo_path("assets/conditions/baseline.ron"))
        .arg("--out")
        .arg(&out)
        .current_dir(common::repo_path(""))
        .output()
        .expect("run virtuesim render");
    assert!(
        r.status.success(),
        "render failed:\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let png = dir.join("frame.png");
    let f = Command::new("ffmpeg")
        .args(["-y", "-loglevel", "error", "-ss", "1", "-i"])
        .arg(out.join("baseline.mp4"))
        .args(["-frames:v", "1"])
        .arg(&png)
        .output()
        .expect("ffmpeg must be installed (scripts/setup.sh installs it)");
    assert!(f.status.success(), "{}", String::from_utf8_lossy(&f.stderr));
    let image = image::open(&png).expect("frame").to_rgb8();
    // The inset: 30 % of 640 = 192 x 108, 9 px from the top and the right, in a white frame.
    let (x0, y0, w, h) = (640 - 9 - 192, 9, 192, 108);
    let white = |x: u32, y: u32| image.get_pixel(x, y).0.iter().all(|&c| c > 200);
    let border: Vec<bool> = (x0..x0 + w).step_by(8).map(|x| white(x, y0 - 1)).collect();
    assert!(
        border.iter().filter(|&&b| b).count() * 10 >= border.len() * 9,
        "white frame above the inset: {border:?}"
    );
    // The close-up looks down at the tables: its middle is table, not the sky the main
    // camera shows in that corner.
    let sky = image.get_pixel(640 - 5, 4).0;
    let inside = image.get_pixel(x0 + w / 2, y0 + h / 2).0;
    let differ = sky
        .iter()
        .zip(inside)
        .map(|(a, b)| a.abs_diff(b) as u32)
        .sum::<u32>();
    assert!(
        differ > 60,
        "the inset shows the sky, not the close-up: {sky:?} {inside:?}"
    );
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("manifest.json")).expect("manifest"))
            .expect("json");
    let l = &manifest["conditions"][0]["legibility"];
    assert!(
        l["smallest_item_px"].as_f64().is_some_and(|px| px > 5.0),
        "{l}"
    );
    assert_eq!(l["frames_bubble_clipped"], 0, "{l}");
    assert_eq!(l["frames_bubble_overlapping"], 0, "{l}");
    assert_eq!(l["frames_interpenetrating"], 0, "{l}");
    let _ = std::fs::remove_dir_all(&dir);
}
