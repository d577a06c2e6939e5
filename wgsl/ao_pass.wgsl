// The AO pass: reads the G-buffer and writes the raw AO term and the bent normal (f32 bits, see
// raymarch.wgsl): x = AO, yzw = the average open direction (the normal where the estimator has
// none). The scene's generated code supplies ao_estimate(x, normal, view, rotation) -> vec4,
// which calls the chosen estimator.

@group(0) @binding(1) var<storage, read> samples: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> ray_dirs: array<vec4<f32>>;

fn rotation_at(pixel: vec2<u32>) -> vec2<f32> {
    if params.counts.w == 0u {
        return vec2<f32>(1.0, 0.0);
    }
    return params.rotations[(pixel.x % 4u) + 4u * (pixel.y % 4u)].xy;
}

@fragment
fn fs_ao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    load_scene_values();
    let pixel = vec2<u32>(frag.xy);
    // Lanes outside the target (llvmpipe shades whole 4x4 blocks) return before any estimator
    // runs: see fs_ao_points.
    if f32(pixel.x) >= params.size.x || f32(pixel.y) >= params.size.y {
        return bitcast<vec4<u32>>(vec4<f32>(1.0, 0.0, 0.0, 0.0));
    }
    let pd = gbuffer_load(gbuf_position, pixel);
    if pd.w < 0.0 {
        return bitcast<vec4<u32>>(vec4<f32>(1.0, 0.0, 0.0, 0.0));
    }
    let n = gbuffer_load(gbuf_normal, pixel).xyz;
    let view = normalize(pd.xyz - params.camera_position.xyz);
    return bitcast<vec4<u32>>(ao_estimate(pd.xyz, n, view, rotation_at(pixel)));
}

// The probe: AO at given points instead of G-buffer pixels, one point per pixel of a 1-row
// target (numerical tests). CPU twin: `cpu::ao_at_points`.
struct ProbePoint {
    position: vec4<f32>,
    normal: vec4<f32>,
    view: vec4<f32>,
    // xy: (cos, sin) of the sample set's rotation.
    rotation: vec4<f32>,
}

@group(0) @binding(8) var<storage, read> probe_points: array<ProbePoint>;

@fragment
fn fs_ao_points(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    load_scene_values();
    // llvmpipe shades whole 4x4 blocks and caps a loop at 65535 iterations over the whole
    // block. Lanes outside the one-row target kept the ray tracer's inner loop running to its
    // 512 steps, using up that budget, so that the real lane's later rays got no steps at all
    // (docs/numerics.md). Lanes past the last point or below the first row return at once.
    let index = u32(frag.x);
    if index >= arrayLength(&probe_points) || frag.y >= 1.0 {
        return vec4<u32>(0u);
    }
    let p = probe_points[index];
    let ao = ao_estimate(p.position.xyz, p.normal.xyz, p.view.xyz, p.rotation.xy).x;
    return vec4<u32>(bitcast<u32>(ao));
}
