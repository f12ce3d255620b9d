//! The generator of the default item meshes in `assets/meshes/` (`cargo run --example
//! make_meshes`): each tool built from a few solids and written as binary glTF.
//!
//! The shipped files are exactly what this code writes (a test compares the bytes), so their
//! licence is the project's: made here, dedicated to the public domain (CC0-1.0).

mod builder;
mod glb;
mod tools;

pub use builder::{Material, MeshBuilder};
pub use glb::write_glb;

/// Every default mesh as (file name, .glb bytes), in a fixed order.
pub fn default_meshes() -> Vec<(String, Vec<u8>)> {
    tools::all()
        .into_iter()
        .map(|(name, mesh)| (format!("{name}.glb"), write_glb(name, &mesh)))
        .collect()
}
