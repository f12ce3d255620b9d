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
    // x: 1 / shadow map size, y: 1 if shadows are on.
    params: vec4<f32>,
};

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
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var out: VOut;
    let world = world_of(v);
    out.clip = g.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    // Inverse-transpose of rotate(scale(.)) is rotate(scale^-1(.)).
    out.normal = rotate(v.i_rot, v.normal / max(v.i_scale.xyz, vec3<f32>(1e-6)));
    out.colour = v.i_colour;
    return out;
}

fn shadow_factor(world: vec3<f32>, n: vec3<f32>, ndl: f32) -> f32 {
    if g.params.y < 0.5 {
        return 1.0;
    }
    // Normal offset (more at grazing angles) against acne; the pipeline adds slope bias too.
    let offset = g.light_dir.w * (1.0 + 1.5 * (1.0 - ndl));
    let ls = g.light_view_proj * vec4<f32>(world + n * offset, 1.0);
    let uv = vec2<f32>(ls.x * 0.5 + 0.5, 0.5 - ls.y * 0.5);
    if uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || ls.z > 1.0 {
        return 1.0;
    }
    let t = g.params.x;
    // 4 bilinear comparison taps on a rotated grid ~ a soft 4x4 PCF kernel.
    var s = 0.0;
    s += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-0.7, -1.3) * t, ls.z);
    s += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(1.3, -0.7) * t, ls.z);
    s += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(0.7, 1.3) * t, ls.z);
    s += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-1.3, 0.7) * t, ls.z);
    return s * 0.25;
}

fn to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - 0.055;
    return select(hi, 12.92 * x, x <= vec3<f32>(0.0031308));
}

@fragment
fn fs_main(f: VOut) -> @location(0) vec4<f32> {
    let n = normalize(f.normal);
    let l = g.light_dir.xyz;
    let v = normalize(g.eye.xyz - f.world);
    let ndl = max(dot(n, l), 0.0);
    var lit = 0.0;
    if ndl > 0.0 {
        lit = shadow_factor(f.world, n, ndl);
    }
    let hemi = mix(g.ground.rgb, g.sky.rgb, n.z * 0.5 + 0.5);
    let h = normalize(l + v);
    let spec = pow(max(dot(n, h), 0.0), 48.0) * 0.18 * lit * step(0.0, ndl);
    let albedo = f.colour.rgb;
    let colour = albedo * (hemi + g.key_colour.rgb * ndl * lit) + g.key_colour.rgb * spec;
    return vec4<f32>(to_srgb(colour), f.colour.a);
}
