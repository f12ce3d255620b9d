// Final pass: optional FXAA on the lit image, then the text overlay composited on top.
// All images hold sRGB-encoded bytes in Rgba8Unorm textures: FXAA and the overlay blend work
// on encoded (perceptual) values, which is what FXAA expects and how UI text is usually blended.

struct Post {
    // xy: 1 / image size, z: 1 if FXAA is on, w: 1 if the overlay has content.
    params: vec4<f32>,
};

@group(0) @binding(0) var scene_tex: texture_2d<f32>;
@group(0) @binding(1) var overlay_tex: texture_2d<f32>;
@group(0) @binding(2) var lin: sampler;
@group(0) @binding(3) var<uniform> p: Post;

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_full(@builtin(vertex_index) i: u32) -> VOut {
    // One triangle covering the screen; uv (0,0) is the top-left of the image.
    let x = f32((i << 1u) & 2u);
    let y = f32(i & 2u);
    var out: VOut;
    out.clip = vec4<f32>(x * 2.0 - 1.0, 1.0 - y * 2.0, 0.0, 1.0);
    out.uv = vec2<f32>(x, y);
    return out;
}

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.299, 0.587, 0.114));
}

fn tap(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(scene_tex, lin, uv, 0.0).rgb;
}

// FXAA (the cheap "console" variant): 5 taps, and 4 more only on edges.
fn fxaa(uv: vec2<f32>, px: vec2<f32>) -> vec3<f32> {
    let m = tap(uv);
    let l_nw = luma(tap(uv + vec2<f32>(-1.0, -1.0) * px));
    let l_ne = luma(tap(uv + vec2<f32>(1.0, -1.0) * px));
    let l_sw = luma(tap(uv + vec2<f32>(-1.0, 1.0) * px));
    let l_se = luma(tap(uv + vec2<f32>(1.0, 1.0) * px));
    let l_m = luma(m);
    let l_min = min(l_m, min(min(l_nw, l_ne), min(l_sw, l_se)));
    let l_max = max(l_m, max(max(l_nw, l_ne), max(l_sw, l_se)));
    if l_max - l_min < max(0.0312, l_max * 0.125) {
        return m;
    }
    var dir = vec2<f32>(-((l_nw + l_ne) - (l_sw + l_se)), (l_nw + l_sw) - (l_ne + l_se));
    let reduce = max((l_nw + l_ne + l_sw + l_se) * 0.25 * (1.0 / 8.0), 1.0 / 128.0);
    let rcp_min = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * rcp_min, vec2<f32>(-8.0), vec2<f32>(8.0)) * px;
    let a = 0.5 * (tap(uv + dir * (1.0 / 3.0 - 0.5)) + tap(uv + dir * (2.0 / 3.0 - 0.5)));
    let b = a * 0.5 + 0.25 * (tap(uv - dir * 0.5) + tap(uv + dir * 0.5));
    let l_b = luma(b);
    if l_b < l_min || l_b > l_max {
        return a;
    }
    return b;
}

@fragment
fn fs_post(f: VOut) -> @location(0) vec4<f32> {
    var c: vec3<f32>;
    if p.params.z > 0.5 {
        c = fxaa(f.uv, p.params.xy);
    } else {
        c = textureLoad(scene_tex, vec2<i32>(f.clip.xy), 0).rgb;
    }
    if p.params.w > 0.5 {
        let o = textureLoad(overlay_tex, vec2<i32>(f.clip.xy), 0);
        c = mix(c, o.rgb, o.a);
    }
    return vec4<f32>(c, 1.0);
}
