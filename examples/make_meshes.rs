//! Writes the default item meshes to `assets/meshes/` (see `src/meshgen`).
//!
//! `cargo run --example make_meshes` after changing a tool in `src/meshgen/tools.rs`;
//! `tests/item_meshes.rs` fails until the shipped files match the generator again.

fn main() -> anyhow::Result<()> {
    let folder = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/meshes");
    std::fs::create_dir_all(&folder)?;
    for (name, bytes) in virtuesim::meshgen::default_meshes() {
        let path = folder.join(&name);
        std::fs::write(&path, &bytes)?;
        println!("{} ({} bytes)", path.display(), bytes.len());
    }
    Ok(())
}
