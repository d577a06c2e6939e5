// The edge-aware a-trous filter (denoise = "edge_aware"; Dammertz et al. 2010), one iteration
// of its 5x5 B3-spline kernel at a step of DENOISE_STEP pixels, of the AO term and the bent
// normal alike. A tap counts by its distance from the pixel's tangent plane, its normal's
// agreement and its distance, relative to R, and not at all past the cut-offs (a depth step, a
// crease). The weights' scales are in params.denoise (spec::EdgeAware: x the tangent plane's,
// y its cut-off, z the distance's, w the least cosine of the normals), the power of the
// normals' cosine and the step constants from codegen.
// CPU twin: `src/cpu/denoise.rs`.

@group(0) @binding(2) var gbuf_position: texture_2d<u32>;
@group(0) @binding(3) var gbuf_normal: texture_2d<u32>;
@group(0) @binding(5) var ao_raw: texture_2d<u32>;

const B3 = array<f32, 5>(1.0 / 16.0, 1.0 / 4.0, 3.0 / 8.0, 1.0 / 4.0, 1.0 / 16.0);

// The weight of a tap at q with normal nq seen from p with normal np, before its B3 weight.
// CPU twin: `denoise::edge_weight`.
fn edge_weight(p: vec3<f32>, np: vec3<f32>, q: vec3<f32>, nq: vec3<f32>) -> f32 {
    let d = dot(np, q - p);
    let c = dot(np, nq);
    if abs(d) > params.denoise.y || c < params.denoise.w {
        return 0.0;
    }
    let plane = d / params.denoise.x;
    let far = length(q - p) / params.denoise.z;
    return exp(-(plane * plane) - far * far) * pow(c, DENOISE_NORMAL_POWER);
}

@fragment
fn fs_denoise(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    let pixel = vec2<i32>(frag.xy);
    let size = vec2<i32>(params.size.xy);
    let centre = textureLoad(ao_raw, pixel, 0);
    let pd = bitcast<vec4<f32>>(textureLoad(gbuf_position, pixel, 0));
    if pd.w < 0.0 || pixel.x >= size.x || pixel.y >= size.y {
        return centre;
    }
    let np = bitcast<vec4<f32>>(textureLoad(gbuf_normal, pixel, 0)).xyz;
    var sum = vec4<f32>(0.0);
    var total = 0.0;
    for (var ky = 0; ky < 5; ky++) {
        for (var kx = 0; kx < 5; kx++) {
            let q = pixel + DENOISE_STEP * vec2<i32>(kx - 2, ky - 2);
            if q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y {
                continue;
            }
            let qd = bitcast<vec4<f32>>(textureLoad(gbuf_position, q, 0));
            if qd.w < 0.0 {
                continue;
            }
            let nq = bitcast<vec4<f32>>(textureLoad(gbuf_normal, q, 0)).xyz;
            let w = B3[kx] * B3[ky] * edge_weight(pd.xyz, np, qd.xyz, nq);
            if w > 0.0 {
                sum += w * bitcast<vec4<f32>>(textureLoad(ao_raw, q, 0));
                total += w;
            }
        }
    }
    if total > 0.0 {
        return bitcast<vec4<u32>>(sum / total);
    }
    return centre;
}
