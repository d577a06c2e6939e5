// The 4x4 depth-aware box filter of interleaved sampling (Section 3.3), of the AO term and the
// bent normal alike. CPU twin: `src/cpu/interleave.rs`.

// Textures hold f32 bits in uints, as the G-buffer does (raymarch.wgsl).
@group(0) @binding(2) var gbuf_position: texture_2d<u32>;
@group(0) @binding(5) var ao_raw: texture_2d<u32>;

fn depth_at(q: vec2<i32>) -> f32 {
    return bitcast<f32>(textureLoad(gbuf_position, q, 0).w);
}

@fragment
fn fs_interleave(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    let pixel = vec2<i32>(frag.xy);
    let size = vec2<i32>(params.size.xy);
    let d0 = depth_at(pixel);
    if d0 < 0.0 {
        return textureLoad(ao_raw, pixel, 0);
    }
    var sum = vec4<f32>(0.0);
    var count = 0.0;
    for (var dy = -2; dy < 2; dy++) {
        for (var dx = -2; dx < 2; dx++) {
            let q = pixel + vec2<i32>(dx, dy);
            if q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y {
                continue;
            }
            let d = depth_at(q);
            if d >= 0.0 && abs(d - d0) <= params.filter_depth_limit {
                let a = ao_texel_unpack(textureLoad(ao_raw, q, 0));
                sum += vec4<f32>(a.ao, a.bent);
                count += 1.0;
            }
        }
    }
    let centre = ao_texel_unpack(textureLoad(ao_raw, pixel, 0));
    if count == 0.0 {
        return textureLoad(ao_raw, pixel, 0);
    }
    let mean = sum / count;
    return ao_texel_pack(AoTexel(mean.x, centre.z, centre.normal, mean.yzw));
}
