//! The default item meshes (issue 16): the shipped glTF files are what the generator in the
//! repository writes, every default kind has a tool-shaped mesh of a real tool's size, the
//! kinds' colours stay apart under simulated colour-vision deficiency, researchers' own
//! glTF files (with node transforms and a separate .bin) load, and every item is large
//! enough on screen.

mod common;

use std::path::Path;

use virtuesim::render::colour_vision::{Deficiency, closest_pair};
use virtuesim::scene::mesh_asset::load_mesh;

fn meshes_dir() -> std::path::PathBuf {
    common::repo_path("assets/meshes")
}

#[test]
fn shipped_meshes_are_exactly_what_the_generator_writes() {
    let generated = virtuesim::meshgen::default_meshes();
    assert_eq!(generated.len(), 7);
    for (name, bytes) in generated {
        let path = meshes_dir().join(&name);
        let shipped = std::fs::read(&path).unwrap_or_else(|e| {
            panic!(
                "{} is missing ({e}): run `cargo run --example make_meshes`",
                path.display()
            )
        });
        assert!(
            shipped == bytes,
            "{} differs from what src/meshgen writes: run `cargo run --example make_meshes` and commit the result",
            path.display()
        );
    }
}

/// A range of lengths, metres.
type Span = (f32, f32);

/// Length and width (metres) a real tool of each kind has, loosely.
const REAL_SIZES: [(&str, Span, Span); 7] = [
    ("wrench", (0.17, 0.26), (0.025, 0.06)),
    ("screwdriver", (0.15, 0.26), (0.02, 0.04)),
    ("hex_key", (0.08, 0.16), (0.03, 0.07)),
    ("bolt", (0.06, 0.13), (0.015, 0.035)),
    ("pliers", (0.15, 0.25), (0.04, 0.09)),
    ("tape_measure", (0.06, 0.12), (0.05, 0.11)),
    ("hammer", (0.25, 0.36), (0.08, 0.16)),
];

#[test]
fn every_default_kind_is_drawn_with_a_mesh_of_a_real_tools_size() {
    let scene = common::default_scene();
    for (k, kind) in scene.file.kinds.iter().enumerate() {
        let m = scene.kind_mesh[k].unwrap_or_else(|| panic!("kind {} has no mesh", kind.id));
        let mesh = &scene.meshes.meshes[m];
        assert!(
            mesh.indices.len() / 3 >= 24,
            "{} is a real shape, not a box",
            mesh.name
        );
    }
    for (name, length, width) in REAL_SIZES {
        let (mesh, _) = load_mesh(&meshes_dir().join(format!("{name}.glb"))).expect("loads");
        let s = mesh.size;
        assert!(
            (length.0..=length.1).contains(&s.x) && (width.0..=width.1).contains(&s.y),
            "{name}: {:.3} x {:.3} m is not the size of a real one ({length:?} x {width:?})",
            s.x,
            s.y
        );
    }
    // Items without a shape of their own take their mesh's box as collision shape.
    for item in &scene.file.items {
        let k = scene.kind_index(&item.kind).expect("kind");
        let size = scene.meshes.meshes[scene.kind_mesh[k].expect("mesh")].size;
        assert_eq!(
            item.shape,
            Some(virtuesim::scene::ShapeSpec::Box {
                size: (size.x, size.y, size.z)
            }),
            "{}",
            item.id
        );
    }
}

/// The colour a viewer sees each tool as (its largest surface), linear RGB.
fn tool_colours() -> Vec<(String, [f64; 3])> {
    REAL_SIZES
        .iter()
        .map(|(name, _, _)| {
            let (mesh, _) = load_mesh(&meshes_dir().join(format!("{name}.glb"))).expect("loads");
            (name.to_string(), mesh.dominant_colour().map(f64::from))
        })
        .collect()
}

/// CIEDE2000 at least this far apart under every kind of vision tested (10 is "clearly
/// different colours" in print practice; 2.3 is just noticeable).
const MIN_DELTA_E: f64 = 10.0;

#[test]
fn default_tools_stay_distinguishable_under_simulated_colour_vision_deficiency() {
    let tools = tool_colours();
    let colours: Vec<[f64; 3]> = tools.iter().map(|(_, c)| *c).collect();
    let visions = [
        None,
        Some(Deficiency::Protanopia),
        Some(Deficiency::Deuteranopia),
        Some(Deficiency::Tritanopia),
    ];
    for vision in visions {
        let (d, i, j) = closest_pair(&colours, vision).expect("pairs");
        eprintln!(
            "{vision:?}: closest pair {} / {}, CIEDE2000 {d:.1}",
            tools[i].0, tools[j].0
        );
        assert!(
            d >= MIN_DELTA_E,
            "under {vision:?} {} and {} are only {d:.1} apart (need {MIN_DELTA_E})",
            tools[i].0,
            tools[j].0
        );
    }
}

#[test]
fn the_colour_check_fails_for_the_first_releases_red_and_green_bars() {
    // The planted violation: the old wrench (red) and screwdriver (green) primitives.
    let lin = |c: (f32, f32, f32)| {
        let [r, g, b, _] = virtuesim::scene::geometry::linear_rgba(c);
        [r, g, b].map(f64::from)
    };
    let old = [lin((0.80, 0.16, 0.14)), lin((0.15, 0.62, 0.30))];
    let (typical, _, _) = closest_pair(&old, None).expect("pair");
    let (deutan, _, _) = closest_pair(&old, Some(Deficiency::Deuteranopia)).expect("pair");
    assert!(
        typical >= MIN_DELTA_E && deutan < MIN_DELTA_E,
        "{typical} {deutan}"
    );
}

/// A researcher's .gltf with a separate .bin and a scaled node: the loader applies the
/// node transform, reads the external buffer and turns glTF's +Y up into the scene's +Z.
#[test]
fn a_gltf_with_a_separate_bin_and_a_node_transform_loads() {
    let glb = std::fs::read(meshes_dir().join("wrench.glb")).expect("glb");
    let json_len = u32::from_le_bytes(glb[12..16].try_into().expect("4 bytes")) as usize;
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).expect("json");
    let bin_at = 20 + json_len;
    let bin_len = u32::from_le_bytes(glb[bin_at..bin_at + 4].try_into().expect("4 bytes")) as usize;
    let bin = &glb[bin_at + 8..bin_at + 8 + bin_len];
    let mut doc = json.clone();
    doc["buffers"][0]["uri"] = "wrench_parts.bin".into();
    // Scaled twice and turned a quarter about glTF's up axis (+Y): the scene's +Z.
    doc["nodes"][0]["scale"] = serde_json::json!([2.0, 2.0, 2.0]);
    doc["nodes"][0]["rotation"] = serde_json::json!([
        0.0,
        std::f64::consts::FRAC_1_SQRT_2,
        0.0,
        std::f64::consts::FRAC_1_SQRT_2
    ]);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gltf_with_bin");
    std::fs::create_dir_all(&dir).expect("dir");
    std::fs::write(dir.join("wrench_parts.bin"), bin).expect("bin");
    let path = dir.join("wrench.gltf");
    std::fs::write(&path, serde_json::to_vec(&doc).expect("json")).expect("gltf");
    let (original, _) = load_mesh(&meshes_dir().join("wrench.glb")).expect("glb loads");
    let (mesh, _) = load_mesh(&path).expect("gltf loads");
    let close = |a: f32, b: f32| (a - b).abs() < 1e-4;
    // Turned about the vertical: length and width swap, height stays; all doubled.
    assert!(
        close(mesh.size.y, 2.0 * original.size.x)
            && close(mesh.size.x, 2.0 * original.size.y)
            && close(mesh.size.z, 2.0 * original.size.z),
        "{:?} vs {:?}",
        mesh.size,
        original.size
    );
    // Without its .bin the file is refused with the path in the message.
    std::fs::remove_file(dir.join("wrench_parts.bin")).expect("rm");
    let err = load_mesh(&path).expect_err("no bin");
    assert!(err.contains("wrench_parts.bin"), "{err}");
}

/// Every item is at least 40 px long from the default camera at the start (the render's
/// legibility report checks every frame of every video).
#[test]
fn every_item_is_at_least_40_px_long_in_the_default_camera() {
    let scene = common::default_scene();
    let world = virtuesim::world::World::new(scene.clone()).expect("world");
    let sizes = virtuesim::render::world_view::item_pixel_sizes(&world, &scene.file.cameras[0]);
    for (item, px) in scene.file.items.iter().zip(&sizes) {
        eprintln!("{}: {px:.0} px", item.id);
        assert!(*px >= 40.0, "{} is only {px:.0} px long", item.id);
    }
}
