// Lit scene: instanced unit meshes, directional key light with a PCF shadow map,
// hemispheric ambient, Lambert + a little Blinn-Phong. Shading is linear; the result is
// sRGB-encoded here and written to an Rgba8Unorm target (the software rasterizer's automatic
// sRGB conversion is much slower). Translucent blending therefore happens on encoded values.

struct Globals {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // xyz: unit vector towards the light; w: world size of one shadow texel.
    light_dir: vec4<f32>,
    key_colour: vec4<f32>,
    sky: vec4<f32>,
    ground: vec4<f32>,
    // x: 1 / shadow map size.
    params: vec4<f32>,
};

// Set per pipeline, so the shadow code is compiled out when off: llvmpipe runs both sides of
// a branch, even one on a uniform, so a runtime switch would not save anything.
override SHADOWS: bool = true;

@group(0) @binding(0) var<uniform> g: Globals;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

struct VIn {
    @location(0) pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) i_pos: vec4<f32>,
    @location(3) i_scale: vec4<f32>,
    @location(4) i_rot: vec4<f32>,
    @location(5) i_colour: vec4<f32>,
    // Per-vertex linear colour (white for the unit meshes; a glTF mesh's material colours).
    @location(6) v_colour: vec3<f32>,
};

fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

fn world_of(v: VIn) -> vec3<f32> {
    return v.i_pos.xyz + rotate(v.i_rot, v.pos * v.i_scale.xyz);
}

@vertex
fn vs_shadow(v: VIn) -> @builtin(position) vec4<f32> {
    return g.light_view_proj * vec4<f32>(world_of(v), 1.0);
}

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec4<f32>,
    // Shadow-map uv and depth. Light space is affine in world space (orthographic light), so
    // interpolating it per vertex is exact and saves a matrix product per pixel.
    @location(3) shadow: vec3<f32>,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var out: VOut;
    let world = world_of(v);
    out.clip = g.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    // Inverse-transpose of rotate(scale(.)) is rotate(scale^-1(.)).
    out.normal = rotate(v.i_rot, v.normal / max(v.i_scale.xyz, vec3<f32>(1e-6)));
    out.colour = vec4<f32>(v.i_colour.rgb * v.v_colour, v.i_colour.a);
    // Normal offset (more at grazing angles) against acne; the pipeline adds slope bias too.
    let n = normalize(out.normal);
    let ndl = max(dot(n, g.light_dir.xyz), 0.0);
    let offset = g.light_dir.w * (1.0 + 1.5 * (1.0 - ndl));
    let ls = g.light_view_proj * vec4<f32>(world + n * offset, 1.0);
    out.shadow = vec3<f32>(ls.x * 0.5 + 0.5, 0.5 - ls.y * 0.5, ls.z);
    return out;
}

// One comparison sample on the linear-filtering comparison sampler: a 2x2 PCF in hardware.
// (Each full-screen texture sample costs ~4 ms at 720p on llvmpipe, so one tap, not four.)
fn shadow_factor(s: vec3<f32>) -> f32 {
    if !SHADOWS {
        return 1.0;
    }
    if any(s.xy < vec2<f32>(0.0)) || any(s.xy > vec2<f32>(1.0)) || s.z > 1.0 {
        return 1.0;
    }
    return textureSampleCompareLevel(shadow_map, shadow_sampler, s.xy, s.z);
}

// Linear to sRGB encoding. x^(1/2.4) from three square roots (max error ~0.4/255 above the
// linear toe): pow() is exp2(log2()) in software and cost ~4 ms a frame at 720p.
fn to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let s1 = sqrt(x);
    let s2 = sqrt(s1);
    let hi = 0.585122381 * s1 + 0.783140355 * s2 - 0.368262736 * sqrt(s2);
    return select(hi, 12.92 * x, x <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(f: VOut) -> @location(0) vec4<f32> {
    let n = normalize(f.normal);
    let l = g.light_dir.xyz;
    let v = normalize(g.eye.xyz - f.world);
    let ndl = max(dot(n, l), 0.0);
    // Both sides of a branch run on llvmpipe anyway: select instead of if.
    let lit = select(0.0, shadow_factor(f.shadow), ndl > 0.0);
    let hemi = mix(g.ground.rgb, g.sky.rgb, n.z * 0.5 + 0.5);
    // Blinn-Phong, exponent 48 by squaring (h^48 = h^32 * h^16).
    let h1 = max(dot(n, normalize(l + v)), 0.0);
    let h2 = h1 * h1;
    let h4 = h2 * h2;
    let h16 = h4 * h4 * h4 * h4;
    let spec = h16 * h16 * h16 * 0.18 * lit;
    let albedo = f.colour.rgb;
    let colour = albedo * (hemi + g.key_colour.rgb * ndl * lit) + g.key_colour.rgb * spec;
    return vec4<f32>(to_srgb(colour), f.colour.a);
}
