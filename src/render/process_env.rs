//! Process environment the graphics stack needs: silences the Vulkan device-select layer.
//!
//! Mesa's implicit `VK_LAYER_MESA_device_select` calls `wl_display_connect` while wgpu
//! enumerates adapters (wgpu always enables `VK_KHR_wayland_surface`), and libwayland prints
//! `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` for every renderer on
//! a headless machine where that variable is unset. Pointing it to a private (0700) directory
//! makes the probe fail quietly; nothing is created inside it.

use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::path::PathBuf;
use std::sync::Once;

static ONCE: Once = Once::new();

/// A private runtime directory under the temp dir, owned by this user with mode 0700.
fn private_runtime_dir() -> Option<PathBuf> {
    let uid = std::fs::metadata("/proc/self").ok()?.uid();
    let dir = std::env::temp_dir().join(format!("virtuesim-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    let meta = std::fs::symlink_metadata(&dir).ok()?;
    let private = meta.is_dir() && meta.uid() == uid && meta.permissions().mode() & 0o077 == 0;
    private.then_some(dir)
}

/// Sets `XDG_RUNTIME_DIR` to a private temp directory if it is unset (once per process).
///
/// Call it at the start of `main`, before any thread is spawned. [`crate::render::Renderer::new`]
/// calls it too, as a fallback. Hazard: changing the environment is only sound while no other
/// thread reads it without Rust's lock (C code calling `getenv`, e.g. a graphics driver or
/// `localtime`); before the first renderer no driver is loaded, and concurrent
/// `Renderer::new` calls wait for this one, so the remaining risk is other C code running
/// in parallel with the first renderer's creation. Children (ffmpeg) inherit the variable.
pub fn prepare_process_env() {
    ONCE.call_once(|| {
        if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
            return;
        }
        if let Some(dir) = private_runtime_dir() {
            // SAFETY: see the hazard above: called before threads in `main`, or on the first
            // renderer creation, before any graphics driver that could read the environment
            // concurrently has been loaded.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir) };
        }
    });
}
