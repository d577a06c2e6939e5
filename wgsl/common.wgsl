// Shared by every pass: the uniform block, the fullscreen triangle and the tangent frame.
// The uniform block is filled by `src/gpu/params.rs` from the same `AoParams` and `StepPolicy`
// the CPU mirror reads.

struct Params {
    // xyz: camera position; w: tan(fov_y / 2).
    camera_position: vec4<f32>,
    // xyz: camera right; w: width / height.
    camera_right: vec4<f32>,
    camera_up: vec4<f32>,
    camera_forward: vec4<f32>,
    // x: width, y: height (pixels); z: the smallest slope of the Newton steps of the surface
    // projection, 0 for none (StepPolicy::newton_floor).
    size: vec4<f32>,
    // x: t_max, y: min_eps, z: pixel_cone, w: normal_step (see raymarch.wgsl).
    march: vec4<f32>,
    // The tangent sphere's radius R; the step of the derivative dF/dz; the slope below which a
    // pipe counts as parallel to the surface; the depth-aware filter's limit.
    radius: f32,
    derivative_step: f32,
    parallel_eps: f32,
    filter_depth_limit: f32,
    // The raymarch's step budget; n, the pipes or samples; the ray tracer's rays.
    max_steps: u32,
    samples: u32,
    rays: u32,
    counts_pad: u32,
    // The normalization (NORMALIZATION_*); the frame index of the per-pixel pattern
    // (pattern_per_pixel.wgsl); the membership (MEMBERSHIP_*). The codes are emitted before
    // this file (contract::codes).
    normalization: u32,
    frame_index: u32,
    membership_kind: u32,
    modes_pad: u32,
    // The exponential membership's tau; the membership's cut-off distance.
    tau: f32,
    membership_cutoff: f32,
    membership_pad: vec2<f32>,
    // The floor of the derivative step per unit of distance from the camera; the slope below
    // which Newton refinement stops; chords a side of the exact reference; the weight of this
    // frame in the accumulated mean, 1 / (k + 1) (accumulate.wgsl).
    derivative_step_per_distance: f32,
    newton_min_slope: f32,
    chords: f32,
    frame_weight: f32,
    // The edge-aware filter's scales (denoise.wgsl, contract::EdgeAware): the tangent plane's, its
    // cut-off, the distance's, and the least cosine between the normals of a tap that counts.
    denoise_plane: f32,
    denoise_plane_cutoff: f32,
    denoise_distance: f32,
    denoise_normal_cutoff: f32,
    // The shadow ray's step budget (StepPolicy::shadow_steps); the reach's planes. The AO knobs
    // are not here: Newton steps and the derivative are baked in by codegen (a constant, the
    // slope file), so that code for a knob that is off is not generated.
    shadow_steps: u32,
    reach_plane_count: u32,
    knobs_pad: vec2<u32>,
    sky: vec4<f32>,
    // xyz: unit vector towards the sun; w: 1 if there is a sun.
    sun_direction: vec4<f32>,
    sun_color: vec4<f32>,
    // xy: (cos, sin) of the 16 rotations of the 4x4 tile (pattern_tile4.wgsl).
    rotations: array<vec4<f32>, 16>,
    // x, y: the environment map's kept size; z: 1 if there is one; w: 1 to light by the bent
    // normal.
    environment: vec4<f32>,
    // rgb: irradiance over pi per SH basis function (src/environment.rs).
    environment_sh: array<vec4<f32>, 9>,
    // The reach (contract::Reach): xyz the centre of the sphere around the bounded objects, w its
    // radius (0: none; -1: no reach, rays march to t_max).
    reach: vec4<f32>,
    // The planes' slabs, reach_plane_count of them: xyz the unit normal out of the solid, w the offset
    // below which all is solid; and each one's top, above which its surface never is.
    reach_planes: array<vec4<f32>, MAX_REACH_PLANES>,
    reach_tops: vec4<f32>,
    // The slabs' margin at distance t, x + y t.
    reach_margin: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;

// A right-handed orthonormal frame completing the unit vector n, without branches on
// near-zero components (Duff et al. 2017). CPU twin: `cpu::tangent_frame`.
fn tangent_frame(n: vec3<f32>) -> array<vec3<f32>, 2> {
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    return array<vec3<f32>, 2>(
        vec3<f32>(1.0 + s * n.x * n.x * a, s * b, -s * n.x),
        vec3<f32>(b, s + n.y * n.y * a, -n.y),
    );
}

// The G-buffer and AO targets hold f32 values as their bits in uint textures (raymarch.wgsl).
fn gbuffer_load(t: texture_2d<u32>, pixel: vec2<u32>) -> vec4<f32> {
    return bitcast<vec4<f32>>(textureLoad(t, pixel, 0));
}

// The ray through the centre of pixel (x, y), scaled to reach view depth 1: the point at view
// depth z on it is view_ray(pixel) * z from the camera. CPU twin: `raymarch::view_ray`.
fn view_ray(pixel: vec2<u32>) -> vec3<f32> {
    let tan_half = params.camera_position.w;
    let aspect = params.camera_right.w;
    let sx = (2.0 * (f32(pixel.x) + 0.5) / params.size.x - 1.0) * aspect * tan_half;
    let sy = (1.0 - 2.0 * (f32(pixel.y) + 0.5) / params.size.y) * tan_half;
    return params.camera_forward.xyz + params.camera_right.xyz * sx + params.camera_up.xyz * sy;
}

// The primary ray through the centre of pixel (x, y), a unit vector.
fn camera_ray(pixel: vec2<u32>) -> vec3<f32> {
    return normalize(view_ray(pixel));
}
