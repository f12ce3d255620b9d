//! Camera and shadow-camera matrices (right-handed, +Z up, wgpu depth range 0..1).

use super::frame::{CameraView, Lighting};
use glam::camera::rh::{proj::directx, view::look_at_mat4};
use glam::{Mat4, Vec2, Vec3, Vec4Swizzles};

const NEAR: f32 = 0.05;
const FAR: f32 = 200.0;

fn up_for(forward: Vec3) -> Vec3 {
    // Looking straight up or down: +Z is parallel to the view direction, use +Y instead.
    if forward.normalize_or_zero().cross(Vec3::Z).length_squared() < 1e-6 {
        Vec3::Y
    } else {
        Vec3::Z
    }
}

/// View-projection matrix of the scene camera for an image of `aspect` = width / height.
pub fn view_proj(camera: &CameraView, aspect: f32) -> Mat4 {
    let view = look_at_mat4(
        camera.eye,
        camera.target,
        up_for(camera.target - camera.eye),
    );
    let fov = camera.fov_y_deg.clamp(1.0, 170.0).to_radians();
    directx::perspective(fov, aspect, NEAR, FAR) * view
}

/// The key light's view matrix: looking along the light through `shadow_centre` from
/// `2 * shadow_radius` away (light-space x, y across the map, -z along the light).
pub fn light_view(lighting: &Lighting) -> Mat4 {
    let dir = lighting
        .key_direction
        .try_normalize()
        .unwrap_or(Vec3::NEG_Z);
    let r = lighting.shadow_radius.max(0.1);
    let eye = lighting.shadow_centre - dir * (2.0 * r);
    look_at_mat4(eye, lighting.shadow_centre, up_for(dir))
}

/// Orthographic light projection of the light-space rectangle `min..max` (x, y), with depth
/// covering the whole shadow sphere (`0..4 * shadow_radius` in front of the light).
pub fn light_proj(lighting: &Lighting, min: Vec2, max: Vec2) -> Mat4 {
    let r = lighting.shadow_radius.max(0.1);
    directx::orthographic(min.x, max.x, min.y, max.y, 0.0, 4.0 * r)
}

/// Projects a world point to pixel coordinates (origin top-left). `None` if behind the camera.
pub fn project(view_proj: &Mat4, world: Vec3, width: u32, height: u32) -> Option<(f32, f32)> {
    let clip = *view_proj * world.extend(1.0);
    if clip.w <= 1e-4 {
        return None;
    }
    let ndc = clip.xyz() / clip.w;
    Some((
        (ndc.x * 0.5 + 0.5) * width as f32,
        (0.5 - ndc.y * 0.5) * height as f32,
    ))
}
