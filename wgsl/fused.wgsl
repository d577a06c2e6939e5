// A whole frame in one pass, where no pixel's AO reads another's (no interleaving filter, no
// depth buffer): the functions fs_raymarch, fs_ao and fs_shade call (primary_hit, ao_estimate,
// shade_surface, background), for one pixel, with nothing between them in memory.
// CPU twin: `cpu::render`, which fuses the passes too.

struct FusedOut {
    @location(0) color: vec4<u32>,
    // The AO texel, as the AO pass writes it (ao_texel.wgsl).
    @location(1) ao: vec4<u32>,
    // xyz: surface point; w: view depth, or -1 for a miss.
    @location(2) position_depth: vec4<u32>,
}

@fragment
fn fs_fused(@builtin(position) frag: vec4<f32>) -> FusedOut {
    load_scene_values();
    let pixel = vec2<u32>(frag.xy);
    var out: FusedOut;
    out.ao = ao_texel_miss();
    out.position_depth = bitcast<vec4<u32>>(vec4<f32>(0.0, 0.0, 0.0, -1.0));
    // Lanes outside the target (llvmpipe shades whole 4x4 blocks) return before any march:
    // see fs_ao_points.
    if f32(pixel.x) >= params.size.x || f32(pixel.y) >= params.size.y {
        out.color = vec4<u32>(0u);
        return out;
    }
    let hit = primary_hit(pixel);
    if hit.position_depth.w < 0.0 {
        out.color = bitcast<vec4<u32>>(vec4<f32>(background(camera_ray(pixel)), 1.0));
        return out;
    }
    let x = hit.position_depth.xyz;
    out.position_depth = bitcast<vec4<u32>>(hit.position_depth);
    let view = normalize(x - params.camera_position.xyz);
    let ao_bent = ao_estimate(x, hit.normal, view, pixel_jitter(pixel));
    out.ao = ao_texel_pack(AoTexel(ao_bent.x, hit.position_depth.w, hit.normal, ao_bent.yzw));
    let c = shade_surface(x, hit.normal, material(x), ao_bent);
    out.color = bitcast<vec4<u32>>(vec4<f32>(c, 1.0));
    return out;
}
