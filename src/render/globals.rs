//! The uniform block shared with the shaders (the layout must match `scene.wgsl`).

use super::camera::view_proj;
use super::frame::FrameScene;
use super::shadow_fit::LightFit;
use bytemuck::{Pod, Zeroable};
use glam::Vec3;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SceneGlobals {
    pub view_proj: [[f32; 4]; 4],
    pub light_view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub light_dir: [f32; 4],
    pub key_colour: [f32; 4],
    pub sky: [f32; 4],
    pub ground: [f32; 4],
    pub params: [f32; 4],
}

impl SceneGlobals {
    pub fn new(scene: &FrameScene, aspect: f32, shadow_size: u32, light: &LightFit) -> Self {
        let l = &scene.lighting;
        let towards_light = -l.key_direction.try_normalize().unwrap_or(Vec3::NEG_Z);
        // Hemispheric ambient: a bit brighter from the sky, warmer and darker from the floor.
        let sky = l.ambient * 1.15;
        let ground = l.ambient * Vec3::new(0.62, 0.56, 0.50);
        let v4 = |v: Vec3, w: f32| [v.x, v.y, v.z, w];
        Self {
            view_proj: view_proj(&scene.camera, aspect).to_cols_array_2d(),
            light_view_proj: light.view_proj.to_cols_array_2d(),
            eye: v4(scene.camera.eye, 1.0),
            light_dir: v4(towards_light, light.texel),
            key_colour: v4(l.key_colour, 0.0),
            sky: v4(sky, 0.0),
            ground: v4(ground, 0.0),
            params: [1.0 / shadow_size as f32, 0.0, 0.0, 0.0],
        }
    }
}
