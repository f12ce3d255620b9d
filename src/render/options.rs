//! Renderer options.

/// Quality switches of the renderer. The defaults are what study videos use.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// FXAA post-process anti-aliasing (MSAA is ~3x slower on a software rasterizer).
    pub anti_aliasing: bool,
    /// Key-light shadow mapping.
    pub shadows: bool,
    /// Shadow map edge in texels (square), fitted each frame to the shadow casters (see
    /// `shadow_fit.rs`). Larger is sharper and slower.
    pub shadow_map_size: u32,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            anti_aliasing: true,
            shadows: true,
            shadow_map_size: 1024,
        }
    }
}
