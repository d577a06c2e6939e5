// Shading: albedo * sky * AO, or albedo * irradiance(N) / pi * AO under an environment map,
// plus the sun. CPU twin: `src/cpu/shade.rs`. Needs: sky_irradiance and background (sky.wgsl,
// or environment.wgsl where the scene has an environment map), sun_light (generated: the sun's
// share with its shadow), material (generated), the G-buffer (gbuffer.wgsl) and the AO texel
// (ao_texel.wgsl).

const PI: f32 = 3.14159265;

fn shade(albedo: vec3<f32>, normal: vec3<f32>, ao: f32, visibility: f32, bent: vec3<f32>) -> vec3<f32> {
    var c = albedo * sky_irradiance(normal, bent) * ao;
    if params.sun_direction.w > 0.0 {
        let cosine = max(dot(normal, params.sun_direction.xyz), 0.0);
        c += albedo * params.sun_color.xyz * (cosine * visibility);
    }
    return c;
}

// The colour of the surface point x: `shade` with the sun's share at x.
fn shade_surface(x: vec3<f32>, n: vec3<f32>, albedo: vec3<f32>, ao_bent: vec4<f32>) -> vec3<f32> {
    return shade(albedo, n, ao_bent.x, sun_light(x, n), ao_bent.yzw);
}

@fragment
fn fs_shade(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<u32> {
    load_scene_values();
    let pixel = vec2<u32>(frag.xy);
    let pd = gbuffer_load(gbuf_position, pixel);
    if pd.w < 0.0 {
        return bitcast<vec4<u32>>(vec4<f32>(background(camera_ray(pixel)), 1.0));
    }
    let n = gbuffer_load(gbuf_normal, pixel).xyz;
    let a = ao_texel_unpack(textureLoad(ao_final, pixel, 0));
    let c = shade_surface(pd.xyz, n, material(pd.xyz), vec4<f32>(a.ao, a.bent));
    return bitcast<vec4<u32>>(vec4<f32>(c, 1.0));
}
