//! Offscreen rendering of [`frame::FrameScene`]s with wgpu (GPU, or lavapipe / llvmpipe).

mod bubble_layout;
mod camera;
mod canvas;
pub mod colour_vision;
pub mod demo;
pub mod error;
pub mod frame;
mod globals;
mod gpu;
mod instances;
mod mesh;
mod options;
mod overlay;
mod pipelines;
mod png;
mod post;
mod process_env;
mod readback;
mod renderer;
mod shadow_fit;
pub mod sketch;
mod text;
pub mod world_view;

pub use camera::project;
pub use error::RenderError;
pub use frame::{
    CameraView, DrawItem, FrameScene, Inset, Lighting, Primitive, TextAnchor, TextItem,
};
pub use gpu::adapter_summary;
pub use options::RenderOptions;
pub use overlay::{BubbleAudit, BubbleReport};
pub use png::save_png;
pub use process_env::prepare_process_env;
pub use renderer::Renderer;
