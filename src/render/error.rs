//! Typed errors of the renderer.

use thiserror::Error;

/// Everything that can go wrong while creating the renderer or drawing a frame.
#[derive(Debug, Error)]
pub enum RenderError {
    /// No GPU and no software driver was found.
    #[error(
        "no graphics adapter found (no GPU, no lavapipe, no GL/EGL llvmpipe); \
         install the software Vulkan driver: `apt-get install mesa-vulkan-drivers libvulkan1` \
         (or `libegl1 libegl-mesa0 libgl1-mesa-dri` for GL over EGL)"
    )]
    NoAdapter,
    /// The adapter refused to create a device.
    #[error("the graphics adapter `{adapter}` could not create a device: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// Width or height is zero, odd, or beyond the device's texture limit.
    #[error(
        "invalid image size {width}x{height}: width and height must be positive even numbers \
         (H.264 yuv420p needs even sizes) and at most {max}"
    )]
    InvalidSize { width: u32, height: u32, max: u32 },
    /// A wgpu validation or out-of-memory error caught by an error scope.
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Waiting for the device failed (device lost or timeout).
    #[error("waiting for the GPU failed: {0}")]
    Poll(#[from] wgpu::PollError),
    /// Mapping a read-back buffer failed.
    #[error("mapping the read-back buffer failed: {0}")]
    Map(String),
    /// The shipped font could not be parsed (a corrupted build).
    #[error("the built-in font could not be loaded: {0}")]
    Font(String),
    /// Writing a PNG failed.
    #[error("writing PNG {path}: {source}")]
    Png {
        path: std::path::PathBuf,
        #[source]
        source: image::ImageError,
    },
    /// File-system error (temporary file, rename).
    #[error("file error on {path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
}
