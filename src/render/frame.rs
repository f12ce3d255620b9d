//! What the renderer draws at one instant: a plain description, independent of Rapier.
//!
//! The world turns its physics state into a [`FrameScene`] (one [`DrawItem`] per collider,
//! plus labels and speech), and the renderer draws exactly that. Keeping this boundary plain
//! data means replays, previews and videos share one render path, and the renderer never
//! needs to know what a "robot" or an "item" is.
//!
//! Conventions: metres, right-handed, **+Z up** everywhere. Colours are *linear* RGB(A) in
//! [0, 1]; the renderer converts to sRGB on output. Primitive axes follow parry's: a cylinder
//! or capsule extends along its local **Y** axis.

use std::sync::Arc;

use glam::{Quat, Vec3};

pub use crate::scene::{MeshAsset, MeshLibrary};

/// One primitive shape, sized in metres (parry's conventions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Primitive {
    /// Axis-aligned box in local space with these half extents.
    Cuboid {
        half_extents: Vec3,
    },
    /// Cylinder along local Y.
    Cylinder {
        radius: f32,
        half_height: f32,
    },
    Ball {
        radius: f32,
    },
    /// Capsule along local Y: `half_height` is half the length of the straight segment.
    Capsule {
        radius: f32,
        half_height: f32,
    },
    /// Mesh `index` of the frame's [`FrameScene::meshes`], at its own size.
    Mesh {
        index: usize,
    },
}

/// A primitive placed in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawItem {
    pub primitive: Primitive,
    pub position: Vec3,
    pub rotation: Quat,
    /// Linear RGBA; alpha < 1 is drawn blended after opaque geometry.
    pub colour: [f32; 4],
    /// Whether it casts a shadow (area mats and the floor do not need to).
    pub casts_shadow: bool,
}

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    pub eye: Vec3,
    pub target: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_deg: f32,
}

/// Scene lighting: one shadow-casting key light plus ambient fill.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lighting {
    /// Direction the key light *travels* (from the light towards the scene), need not be unit.
    pub key_direction: Vec3,
    /// Linear RGB multiplied by intensity.
    pub key_colour: Vec3,
    /// Constant ambient/fill term, linear RGB.
    pub ambient: Vec3,
    /// Centre and radius of the region the shadow map must cover.
    pub shadow_centre: Vec3,
    pub shadow_radius: f32,
}

/// Where a text appears.
#[derive(Clone, Debug, PartialEq)]
pub enum TextAnchor {
    /// Subtitle line at the bottom centre of the image.
    Subtitle,
    /// Speech bubble beside the speaker: `speaker` is the centre of its head (or what stands
    /// for it) and `radius` the head's size, which the bubble and its tail keep clear of.
    Bubble { speaker: Vec3, radius: f32 },
    /// Draws nothing: a region (e.g. a face that is not speaking) bubbles keep clear of.
    KeepClear { world: Vec3, radius: f32 },
    /// Draws nothing: a part of the image bubbles keep clear of (e.g. an inset), as
    /// fractions of the width and height: (x0, y0, x1, y1).
    KeepClearOfImage { rect: [f32; 4] },
    /// Small label at a world position (e.g. an area name).
    Label { world: Vec3 },
    /// Researcher overlay, top-left, one line per entry, monospace-ish small text.
    Overlay,
}

/// A text to draw on top of the image.
#[derive(Clone, Debug, PartialEq)]
pub struct TextItem {
    pub text: String,
    pub anchor: TextAnchor,
}

/// Everything to draw for one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameScene {
    pub camera: CameraView,
    pub lighting: Lighting,
    /// Background (sky) colour, linear RGB.
    pub clear_colour: Vec3,
    pub items: Vec<DrawItem>,
    pub texts: Vec<TextItem>,
    /// The meshes [`Primitive::Mesh`] items refer to (shared between frames: the renderer
    /// uploads a library once, when its key changes).
    pub meshes: Arc<MeshLibrary>,
    /// A second view drawn in a corner (picture in picture), if any.
    pub inset: Option<Box<Inset>>,
}

/// Picture in picture: another camera's view of the same instant in a corner of the frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Inset {
    /// What the inset shows (its own camera; its texts are drawn too).
    pub scene: FrameScene,
    pub corner: crate::scene::Corner,
    /// Width as a fraction of the frame's width; the height keeps the frame's aspect.
    pub width_fraction: f32,
}
