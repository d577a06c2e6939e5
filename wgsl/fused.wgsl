// A whole frame in one pass, where no pixel's AO reads another's (no interleaving filter, no
// depth buffer): fs_raymarch, fs_ao and fs_shade of one pixel, with nothing between them in
// memory. Each value is the one the three passes hand on through the G-buffer, so the frame is
// theirs. CPU twin: `cpu::render`, which fuses the passes too.

struct FusedOut {
    @location(0) color: vec4<u32>,
    // x = AO, yzw = the bent normal, as the AO pass writes them.
    @location(1) ao: vec4<u32>,
    // xyz: surface point; w: view depth, or -1 for a miss.
    @location(2) position_depth: vec4<u32>,
}

@fragment
fn fs_fused(@builtin(position) frag: vec4<f32>) -> FusedOut {
    load_scene_values();
    let pixel = vec2<u32>(frag.xy);
    var out: FusedOut;
    out.ao = bitcast<vec4<u32>>(vec4<f32>(1.0, 0.0, 0.0, 0.0));
    out.position_depth = bitcast<vec4<u32>>(vec4<f32>(0.0, 0.0, 0.0, -1.0));
    // Lanes outside the target (llvmpipe shades whole 4x4 blocks) return before any march:
    // see fs_ao_points.
    if f32(pixel.x) >= params.size.x || f32(pixel.y) >= params.size.y {
        out.color = vec4<u32>(0u);
        return out;
    }
    let origin = params.camera_position.xyz;
    let dir = camera_ray(pixel);
    let t = raymarch(origin, dir);
    if t < 0.0 {
        var background = params.sky.xyz;
        if params.environment.z > 0.0 {
            background = env_radiance(dir);
        }
        out.color = bitcast<vec4<u32>>(vec4<f32>(background, 1.0));
        return out;
    }
    let s = surface_point(origin + dir * t, dir);
    let depth = max(dot(s.position - origin, params.camera_forward.xyz), 0.0);
    out.position_depth = bitcast<vec4<u32>>(vec4<f32>(s.position, depth));
    let albedo = material(s.position);
    let view = normalize(s.position - origin);
    let ao_bent = ao_estimate(s.position, s.normal, view, rotation_at(pixel));
    out.ao = bitcast<vec4<u32>>(ao_bent);
    var visibility = 1.0;
    if params.sun_direction.w > 0.0 {
        visibility = sun_visibility(s.position, s.normal, params.sun_direction.xyz);
    }
    let c = shade(albedo, s.normal, ao_bent.x, visibility, ao_bent.yzw);
    out.color = bitcast<vec4<u32>>(vec4<f32>(c, 1.0));
    return out;
}
