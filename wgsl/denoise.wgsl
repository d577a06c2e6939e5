// The edge-aware a-trous filter (denoise = "edge_aware"; Dammertz et al. 2010), one iteration
// of its 3x3 kernel (1, 2, 1)/4 at a step of DENOISE_STEP pixels, of the AO and the bent normal
// alike. A tap counts by its distance from the pixel's tangent plane, its normal's agreement and
// its distance, relative to R, and not at all past the cut-offs (a depth step, a crease). Each
// tap is one load: its AO texel holds the point's view depth and its normal (ao_texel.wgsl).
// The weights' scales are params.denoise_* (contract::EdgeAware); the step is a constant from
// codegen. CPU twin: `src/cpu/denoise.rs`.

@group(0) @binding(5) var ao_raw: texture_2d<u32>;

const KERNEL = array<f32, 3>(0.25, 0.5, 0.25);

// The weight of a tap at q with normal nq seen from p with normal np, before its kernel weight.
// CPU twin: `denoise::edge_weight`.
fn edge_weight(p: vec3<f32>, np: vec3<f32>, q: vec3<f32>, nq: vec3<f32>) -> f32 {
    let d = dot(np, q - p);
    let c = dot(np, nq);
    if abs(d) > params.denoise_plane_cutoff || c < params.denoise_normal_cutoff {
        return 0.0;
    }
    let plane = d / params.denoise_plane;
    // The distance's scale shrinks with the noise as frames accumulate: times sqrt(1 / frames),
    // 1 / frames being the last frame's weight (accumulate.wgsl).
    let far = q - p;
    let far2 = dot(far, far) / (params.denoise_distance * params.denoise_distance * params.frame_weight);
    // c^32, by five squarings.
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let c16 = c8 * c8;
    return exp(-(plane * plane) - far2) * (c16 * c16);
}

@fragment
fn fs_denoise(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    let pixel = vec2<i32>(frag.xy);
    let size = vec2<i32>(params.size.xy);
    let raw = textureLoad(ao_raw, pixel, 0);
    let centre = ao_texel_unpack(raw);
    if centre.z < 0.0 || pixel.x >= size.x || pixel.y >= size.y {
        return raw;
    }
    // The camera is at the origin of the camera-relative scene.
    let p = view_ray(vec2<u32>(pixel)) * centre.z;
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var ky = 0; ky < 3; ky++) {
        for (var kx = 0; kx < 3; kx++) {
            let q = pixel + DENOISE_STEP * vec2<i32>(kx - 1, ky - 1);
            if q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y {
                continue;
            }
            let tap = ao_texel_unpack(textureLoad(ao_raw, q, 0));
            if tap.z < 0.0 {
                continue;
            }
            let xq = view_ray(vec2<u32>(q)) * tap.z;
            let w = KERNEL[kx] * KERNEL[ky] * edge_weight(p, centre.normal, xq, tap.normal);
            if w > 0.0 {
                sum += w * vec4<f32>(tap.ao, tap.bent);
                total += w;
            }
        }
    }
    if total > 0.0 {
        let mean = sum / total;
        return ao_texel_pack(AoTexel(mean.x, centre.z, centre.normal, mean.yzw));
    }
    return raw;
}
