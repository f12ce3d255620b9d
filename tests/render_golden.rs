//! Renderer tests on whatever adapter is present (CI: the software driver lavapipe).
//!
//! They never skip: without a GPU or lavapipe they fail with the package to install.
//!
//! Golden image: `tests/golden/render/study_scene_320x180.png`. To (re)create it, delete the
//! file and run with `VIRTUESIM_BLESS=1` (it is only written when missing); look at it before
//! committing. On a mismatch the actual image and an amplified difference image are written
//! under cargo's target tmp dir and named in the failure message.

use glam::{Quat, Vec3};
use std::path::{Path, PathBuf};
use virtuesim::render::{
    CameraView, DrawItem, FrameScene, Lighting, Primitive, RenderError, RenderOptions, Renderer,
    TextAnchor, TextItem,
};

fn golden_dir() -> PathBuf {
    // Relative to this file, so it works whichever crate compiles the test.
    let here = Path::new(file!()).parent().unwrap_or(Path::new("tests"));
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(here)
        .join("golden/render")
}

fn renderer(w: u32, h: u32) -> Renderer {
    match Renderer::new(w, h, RenderOptions::default()) {
        Ok(r) => r,
        Err(e) => panic!("cannot create the renderer (this test never skips): {e}"),
    }
}

fn item(primitive: Primitive, position: Vec3, rotation: Quat, colour: [f32; 3]) -> DrawItem {
    DrawItem {
        primitive,
        position,
        rotation,
        colour: [colour[0], colour[1], colour[2], 1.0],
        casts_shadow: true,
    }
}

fn cuboid(h: Vec3, p: Vec3, c: [f32; 3]) -> DrawItem {
    item(Primitive::Cuboid { half_extents: h }, p, Quat::IDENTITY, c)
}

fn upright() -> Quat {
    Quat::from_rotation_arc(Vec3::Y, Vec3::Z)
}

/// A fixed study-like scene: floor, two tables, every primitive kind, a human with a nose
/// (facing -X, towards the robot), a chain-of-boxes arm, a translucent mat and all text kinds.
fn study_scene() -> FrameScene {
    let mut items = Vec::new();
    let mut floor = cuboid(
        Vec3::new(4.0, 3.0, 0.02),
        Vec3::new(0.0, 0.0, -0.02),
        [0.45, 0.45, 0.43],
    );
    floor.casts_shadow = false;
    items.push(floor);
    let mut mat = cuboid(
        Vec3::new(0.5, 0.4, 0.002),
        Vec3::new(0.2, -1.3, 0.002),
        [0.9, 0.2, 0.2],
    );
    mat.colour[3] = 0.5;
    mat.casts_shadow = false;
    items.push(mat);
    let wood = [0.42, 0.26, 0.13];
    for (c, top) in [
        (Vec3::new(-0.9, 0.0, 0.0), 0.75),
        (Vec3::new(0.9, 0.2, 0.0), 0.72),
    ] {
        items.push(cuboid(
            Vec3::new(0.45, 0.35, 0.025),
            c + Vec3::Z * (top - 0.025),
            wood,
        ));
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            items.push(item(
                Primitive::Cylinder {
                    radius: 0.03,
                    half_height: top * 0.5 - 0.025,
                },
                c + Vec3::new(sx * 0.38, sy * 0.28, top * 0.5 - 0.025),
                upright(),
                [0.25, 0.16, 0.09],
            ));
        }
    }
    // Items of every kind on the left table.
    items.push(cuboid(
        Vec3::splat(0.05),
        Vec3::new(-1.15, -0.1, 0.80),
        [0.85, 0.1, 0.1],
    ));
    items.push(item(
        Primitive::Cylinder {
            radius: 0.04,
            half_height: 0.06,
        },
        Vec3::new(-0.95, -0.15, 0.81),
        upright(),
        [0.1, 0.6, 0.2],
    ));
    items.push(item(
        Primitive::Ball { radius: 0.05 },
        Vec3::new(-0.75, -0.1, 0.80),
        Quat::IDENTITY,
        [0.15, 0.3, 0.85],
    ));
    items.push(item(
        Primitive::Capsule {
            radius: 0.03,
            half_height: 0.06,
        },
        Vec3::new(-0.6, -0.2, 0.78),
        Quat::from_rotation_arc(Vec3::Y, Vec3::X),
        [0.9, 0.75, 0.1],
    ));
    // Arm: base cylinder and a chain of boxes reaching towards the human.
    items.push(item(
        Primitive::Cylinder {
            radius: 0.08,
            half_height: 0.05,
        },
        Vec3::new(-0.9, 0.2, 0.80),
        upright(),
        [0.2, 0.2, 0.22],
    ));
    let mut p = Vec3::new(-0.9, 0.2, 0.85);
    for (i, (len, elev)) in [(0.3f32, 1.4f32), (0.28, 0.5), (0.18, -0.1), (0.1, -0.4)]
        .into_iter()
        .enumerate()
    {
        let dir = Vec3::new(elev.cos(), 0.0, elev.sin());
        items.push(item(
            Primitive::Cuboid {
                half_extents: Vec3::new(0.04, 0.045, len * 0.5),
            },
            p + dir * len * 0.5,
            Quat::from_rotation_arc(Vec3::Z, dir),
            if i % 2 == 0 {
                [0.95, 0.45, 0.08]
            } else {
                [0.75, 0.76, 0.78]
            },
        ));
        p += dir * len;
    }
    // Human at x = 1.9 facing -X: legs, torso capsule, arms, head ball, nose box.
    let feet = Vec3::new(1.9, -0.6, 0.0);
    let trousers = [0.18, 0.18, 0.22];
    let shirt = [0.12, 0.32, 0.65];
    for side in [-1.0f32, 1.0] {
        items.push(item(
            Primitive::Capsule {
                radius: 0.07,
                half_height: 0.33,
            },
            feet + Vec3::new(0.0, side * 0.1, 0.42),
            upright(),
            trousers,
        ));
        items.push(item(
            Primitive::Capsule {
                radius: 0.045,
                half_height: 0.26,
            },
            feet + Vec3::new(0.0, side * 0.25, 1.12),
            upright(),
            shirt,
        ));
    }
    items.push(item(
        Primitive::Capsule {
            radius: 0.17,
            half_height: 0.2,
        },
        feet + Vec3::Z * 1.18,
        upright(),
        shirt,
    ));
    let head = feet + Vec3::Z * 1.66;
    items.push(item(
        Primitive::Ball { radius: 0.12 },
        head,
        Quat::IDENTITY,
        [0.8, 0.58, 0.45],
    ));
    items.push(cuboid(
        Vec3::new(0.05, 0.022, 0.03),
        head + Vec3::new(-0.12, 0.0, -0.01),
        [0.72, 0.45, 0.35],
    ));
    FrameScene {
        camera: CameraView {
            eye: Vec3::new(0.6, -4.4, 2.2),
            target: Vec3::new(0.3, 0.0, 0.75),
            fov_y_deg: 45.0,
        },
        lighting: Lighting {
            key_direction: Vec3::new(-0.45, 0.35, -1.0),
            key_colour: Vec3::new(1.05, 1.0, 0.93),
            ambient: Vec3::new(0.24, 0.26, 0.30),
            shadow_centre: Vec3::new(0.0, 0.0, 0.5),
            shadow_radius: 3.0,
        },
        clear_colour: Vec3::new(0.55, 0.68, 0.85),
        items,
        texts: vec![
            TextItem {
                text: "Robot: here is your cup.".into(),
                anchor: TextAnchor::Subtitle,
            },
            TextItem {
                text: "Thanks!".into(),
                anchor: TextAnchor::Bubble {
                    speaker: head,
                    radius: 0.14,
                },
            },
            TextItem {
                text: "mat".into(),
                anchor: TextAnchor::Label {
                    world: Vec3::new(0.2, -1.3, 0.02),
                },
            },
            TextItem {
                text: "t = 1.00 s".into(),
                anchor: TextAnchor::Overlay,
            },
        ],
        meshes: Default::default(),
        inset: None,
    }
}

/// Per-pixel error = max channel difference. Returns (mean, 99th percentile, diff image).
fn compare(a: &image::RgbaImage, b: &image::RgbaImage) -> (f64, u8, image::RgbaImage) {
    let mut errs: Vec<u8> = Vec::with_capacity((a.width() * a.height()) as usize);
    let mut diff = image::RgbaImage::new(a.width(), a.height());
    for ((pa, pb), pd) in a.pixels().zip(b.pixels()).zip(diff.pixels_mut()) {
        let e = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
        errs.push(e);
        let v = e.saturating_mul(8);
        *pd = image::Rgba([v, v, v, 255]);
    }
    let mean = errs.iter().map(|&e| e as f64).sum::<f64>() / errs.len().max(1) as f64;
    errs.sort_unstable();
    let p99 = errs[((errs.len() as f64 * 0.99) as usize).min(errs.len() - 1)];
    (mean, p99, diff)
}

#[test]
fn golden_study_scene() {
    let mut r = renderer(320, 180);
    let actual = r.render_to_image(&study_scene()).expect("render");
    assert_golden(&r, &actual, "study_scene_320x180.png");
}

/// The default scene as a participant first sees it, at 640x360 (the smallest size the
/// bubbles must stay readable at): the tool meshes, the area labels, and each speaker's
/// longest line beside its head, as `virtuesim preview` draws it.
#[test]
fn golden_default_scene_with_meshes_labels_and_bubbles() {
    let scene = std::sync::Arc::new(
        virtuesim::scene::Scene::load(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/toolkit.ron"),
        )
        .expect("default scene"),
    );
    let world = virtuesim::world::World::new(scene.clone()).expect("world");
    let mut camera = scene.file.cameras[0].clone();
    camera.resolution = (640, 360);
    let labels = virtuesim::render::world_view::Labels::of_scene(&scene.file.labels);
    let mut frame = virtuesim::render::world_view::frame_scene(&world, &camera, labels);
    let samples = virtuesim::episode::sample_lines(&scene);
    assert_eq!(samples.len(), 2, "one sample line per speaker");
    virtuesim::episode::add_speech_bubbles(&world, &mut frame, samples.iter());
    let mut r = renderer(640, 360);
    let actual = r.render_to_image(&frame).expect("render");
    assert_golden(&r, &actual, "default_scene_640x360.png");
    let mut audit = virtuesim::render::BubbleAudit::new(640, 360).expect("audit");
    let report = audit.audit(&frame);
    assert_eq!(
        (report.bubbles, report.clipped, report.overlapping),
        (2, 0, 0),
        "both bubbles inside the frame and clear of faces and each other"
    );
}

/// Every shipped tool mesh in a row, each with its name, from above the table.
#[test]
fn golden_tool_meshes() {
    let names = [
        "wrench",
        "screwdriver",
        "hex_key",
        "bolt",
        "pliers",
        "tape_measure",
        "hammer",
    ];
    let meshes: Vec<_> = names
        .iter()
        .map(|n| {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/meshes/{n}.glb"));
            virtuesim::scene::mesh_asset::load_mesh(&path)
                .expect("mesh")
                .0
        })
        .collect();
    let library = std::sync::Arc::new(virtuesim::scene::MeshLibrary {
        key: "golden tool meshes".into(),
        meshes,
    });
    let mut items = vec![cuboid(
        Vec3::new(0.9, 0.3, 0.02),
        Vec3::new(0.0, 0.0, -0.02),
        [0.70, 0.62, 0.50],
    )];
    let mut texts = Vec::new();
    for (i, n) in names.iter().enumerate() {
        let x = -0.75 + 0.25 * i as f32;
        let h = library.meshes[i].size.z * 0.5;
        items.push(DrawItem {
            primitive: Primitive::Mesh { index: i },
            position: Vec3::new(x, 0.0, h),
            rotation: Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            colour: [1.0; 4],
            casts_shadow: true,
        });
        texts.push(TextItem {
            text: n.replace('_', " "),
            anchor: TextAnchor::Label {
                world: Vec3::new(x, -0.2, 0.0),
            },
        });
    }
    let frame = FrameScene {
        camera: CameraView {
            eye: Vec3::new(0.0, -0.9, 1.1),
            target: Vec3::new(0.0, 0.0, 0.0),
            fov_y_deg: 45.0,
        },
        lighting: Lighting {
            key_direction: Vec3::new(-0.45, 0.35, -1.0),
            key_colour: Vec3::new(1.05, 1.0, 0.93),
            ambient: Vec3::new(0.24, 0.26, 0.30),
            shadow_centre: Vec3::ZERO,
            shadow_radius: 1.0,
        },
        clear_colour: Vec3::new(0.55, 0.68, 0.85),
        items,
        texts,
        meshes: library,
        inset: None,
    };
    let mut r = renderer(640, 360);
    let actual = r.render_to_image(&frame).expect("render");
    assert_golden(&r, &actual, "tool_meshes_640x360.png");
}

/// Compares `actual` with the golden image `name` (blessing it when missing and
/// `VIRTUESIM_BLESS=1`), writing the actual and a difference image on a mismatch.
fn assert_golden(r: &Renderer, actual: &image::RgbaImage, name: &str) {
    let golden_path = golden_dir().join(name);
    if !golden_path.exists() {
        if std::env::var("VIRTUESIM_BLESS").as_deref() == Ok("1") {
            virtuesim::render::save_png(actual, &golden_path).expect("write golden");
            eprintln!(
                "blessed {} on {}",
                golden_path.display(),
                r.adapter_summary()
            );
            return;
        }
        panic!(
            "golden image {} is missing: run with VIRTUESIM_BLESS=1 to create it",
            golden_path.display()
        );
    }
    let golden = image::open(&golden_path).expect("read golden").to_rgba8();
    assert_eq!(
        golden.dimensions(),
        actual.dimensions(),
        "golden size differs"
    );
    let (mean, p99, diff) = compare(actual, &golden);
    // Software and hardware rasterizers differ on edges and in filtering: allow a little.
    if mean > 1.5 || p99 > 40 {
        let out = Path::new(env!("CARGO_TARGET_TMPDIR"));
        let stem = name.trim_end_matches(".png");
        let a = out.join(format!("{stem}_actual.png"));
        let d = out.join(format!("{stem}_diff.png"));
        actual.save(&a).ok();
        diff.save(&d).ok();
        panic!(
            "render differs from {} on {}: mean error {mean:.2} (max 1.5), p99 {p99} (max 40); \
             actual: {}, difference (x8): {}",
            golden_path.display(),
            r.adapter_summary(),
            a.display(),
            d.display()
        );
    }
}

/// A red cube at the top-left of the view and a blue one at the bottom-right pin orientation.
#[test]
fn orientation_top_left_is_top_left() {
    let mut r = renderer(160, 90);
    let cube = |p: Vec3, c: [f32; 3]| {
        let mut d = cuboid(Vec3::splat(0.4), p, c);
        d.casts_shadow = false;
        d
    };
    // Camera above looking down the -Z axis with +Y up on screen (up_for picks Y): x right.
    let scene = FrameScene {
        camera: CameraView {
            eye: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            fov_y_deg: 30.0,
        },
        lighting: Lighting {
            key_direction: Vec3::new(0.0, 0.0, -1.0),
            key_colour: Vec3::splat(0.8),
            ambient: Vec3::splat(0.3),
            shadow_centre: Vec3::ZERO,
            shadow_radius: 3.0,
        },
        clear_colour: Vec3::ZERO,
        // Visible half extents at the cubes' top (z = 0.4): 9.6 * tan(15 deg) = 2.572 high, 16:9 wide.
        items: vec![
            cube(Vec3::new(-2.286, 1.286, 0.0), [1.0, 0.0, 0.0]),
            cube(Vec3::new(2.286, -1.286, 0.0), [0.0, 0.0, 1.0]),
        ],
        texts: vec![],
        meshes: Default::default(),
        inset: None,
    };
    let img = r.render_to_image(&scene).expect("render");
    let (w, h) = img.dimensions();
    let tl = img.get_pixel(w / 4, h / 4);
    let br = img.get_pixel(3 * w / 4, 3 * h / 4);
    let centre = img.get_pixel(w / 2, h / 2);
    assert!(
        tl[0] > 150 && tl[0] > tl[2] + 100 && tl[0] > tl[1] + 100,
        "top-left should be red, got {tl:?}"
    );
    assert!(
        br[2] > 150 && br[2] > br[0] + 100 && br[2] > br[1] + 100,
        "bottom-right should be blue, got {br:?}"
    );
    assert!(
        centre[0] < 20 && centre[2] < 20,
        "centre should be background, got {centre:?}"
    );
}

#[test]
fn odd_or_zero_size_is_rejected() {
    for (w, h) in [(321, 180), (320, 181), (0, 180)] {
        match Renderer::new(w, h, RenderOptions::default()) {
            Err(e @ RenderError::InvalidSize { .. }) => {
                let msg = e.to_string();
                assert!(msg.contains("even"), "message should say why: {msg}");
            }
            Err(e) => panic!("{w}x{h}: wrong error {e}"),
            Ok(_) => panic!("{w}x{h} was accepted"),
        }
    }
}

/// Pipelined read-back returns frames one call late, and they equal the one-shot read-back.
#[test]
fn pipelined_readback_matches_one_shot() {
    let mut r = renderer(320, 180);
    let scene = study_scene();
    let one = r.render_to_image(&scene).expect("render");
    let mut buf = Vec::new();
    assert!(!r.render_pipelined(&scene, &mut buf).expect("frame 0"));
    assert!(r.render_pipelined(&scene, &mut buf).expect("frame 1"));
    assert_eq!(buf, one.as_raw().as_slice());
    assert!(r.finish_pipelined(&mut buf).expect("flush"));
    assert_eq!(buf, one.as_raw().as_slice());
    assert!(!r.finish_pipelined(&mut buf).expect("nothing left"));
}
