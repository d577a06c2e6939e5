// Shading: albedo * sky * AO plus the sun with a hard shadow. CPU twin: `src/cpu/shade.rs`.
// Needs: sun_visibility (raymarch.wgsl).

@group(0) @binding(2) var gbuf_position: texture_2d<u32>;
@group(0) @binding(3) var gbuf_normal: texture_2d<u32>;
@group(0) @binding(6) var gbuf_albedo: texture_2d<u32>;
@group(0) @binding(7) var ao_final: texture_2d<u32>;

fn shade(albedo: vec3<f32>, normal: vec3<f32>, ao: f32, visibility: f32) -> vec3<f32> {
    var c = albedo * params.sky.xyz * ao;
    if params.sun_direction.w > 0.0 {
        let cosine = max(dot(normal, params.sun_direction.xyz), 0.0);
        c += albedo * params.sun_color.xyz * (cosine * visibility);
    }
    return c;
}

@fragment
fn fs_shade(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    let pixel = vec2<u32>(frag.xy);
    let pd = gbuffer_load(gbuf_position, pixel);
    if pd.w < 0.0 {
        return bitcast<vec4<u32>>(vec4<f32>(params.sky.xyz, 1.0));
    }
    let n = gbuffer_load(gbuf_normal, pixel).xyz;
    let albedo = gbuffer_load(gbuf_albedo, pixel).xyz;
    let ao = bitcast<f32>(textureLoad(ao_final, pixel, 0).x);
    var visibility = 1.0;
    if params.sun_direction.w > 0.0 {
        visibility = sun_visibility(pd.xyz, n, params.sun_direction.xyz);
    }
    return bitcast<vec4<u32>>(vec4<f32>(shade(albedo, n, ao, visibility), 1.0));
}
