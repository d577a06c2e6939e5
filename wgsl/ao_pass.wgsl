// The AO pass: reads the G-buffer and writes the raw AO term and the bent normal, the average
// open direction (the normal where the estimator has none), as an AO texel (ao_texel.wgsl)
// with the point's distance and normal for the filters. The scene's generated code supplies
// ao_estimate(x, normal, view, jitter) -> vec4 (AO, bent normal),
// which calls the chosen estimator, pixel_jitter (pattern_*.wgsl), the pixel's turn and
// shifts of the sample set, and ao_output, which stores the estimate or blends it into the
// accumulated frames (accumulate.wgsl).

// One sample of the set, filled by `gpu::params::sample_buffer` from contract::samples (a test
// holds the fields to naga's layout).
struct Sample {
    // (x_i, y_i) in the unit disk (Eqs. 7-8).
    disk: vec2<f32>,
    // The containment test's r_i = mu^-1(xi_i), and xi_i on its lattice.
    radius: f32,
    xi: f32,
    // The per-pixel pattern's view of the disk point: its direction, and its r^2 on the lattice
    // of one point per equal-area ring (contract::samples::DiskStrata).
    direction: vec2<f32>,
    area: f32,
    // Crytek's kernel point's height zeta_i on its lattice.
    ball_height: f32,
    // Crytek's kernel point in the unit ball, and its azimuth's (cos, sin).
    ball: vec3<f32>,
    ball_direction: vec2<f32>,
}

// How the pixel turns and shifts its samples (contract::Jitter): (cos, sin) about the axis, and
// the Cranley-Patterson shifts of the stratified coordinates.
struct Jitter {
    rotation: vec2<f32>,
    shift: vec2<f32>,
}

@group(0) @binding(1) var<storage, read> samples: array<Sample>;
@group(0) @binding(4) var<storage, read> ray_dirs: array<vec4<f32>>;

// p turned by (cos, sin).
fn turn(p: vec2<f32>, rotation: vec2<f32>) -> vec2<f32> {
    return vec2<f32>(rotation.x * p.x - rotation.y * p.y, rotation.y * p.x + rotation.x * p.y);
}

@fragment
fn fs_ao(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    load_scene_values();
    let pixel = vec2<u32>(frag.xy);
    // Lanes outside the target (llvmpipe shades whole 4x4 blocks) return before any estimator
    // runs: see fs_ao_points.
    if f32(pixel.x) >= params.size.x || f32(pixel.y) >= params.size.y {
        return ao_texel_miss();
    }
    let pd = gbuffer_load(gbuf_position, pixel);
    if pd.w < 0.0 {
        return ao_texel_miss();
    }
    let n = gbuffer_load(gbuf_normal, pixel).xyz;
    let view = normalize(pd.xyz - params.camera_position.xyz);
    let v = ao_output(pixel, ao_estimate(pd.xyz, n, view, pixel_jitter(pixel)));
    return ao_texel_pack(AoTexel(v.x, pd.w, n, v.yzw));
}

// The probe: AO at given points instead of G-buffer pixels, one point per pixel of a 1-row
// target (numerical tests). CPU twin: `cpu::ao_at_points`.
struct ProbePoint {
    position: vec4<f32>,
    normal: vec4<f32>,
    view: vec4<f32>,
    // xy: (cos, sin) of the sample set's rotation; zw: its shifts.
    jitter: vec4<f32>,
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
    let ao = ao_estimate(p.position.xyz, p.normal.xyz, p.view.xyz, Jitter(p.jitter.xy, p.jitter.zw)).x;
    return vec4<u32>(bitcast<u32>(ao));
}
