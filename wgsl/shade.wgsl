// Shading: albedo * sky * AO, or albedo * irradiance(N) / pi * AO under an environment map,
// plus the sun with a hard shadow. CPU twin: `src/cpu/shade.rs`; the environment's, in
// `src/environment.rs`. Needs: sun_light (generated), camera_ray (raymarch.wgsl), the G-buffer
// (gbuffer.wgsl).

@group(0) @binding(11) var<storage, read> environment_pixels: array<vec4<f32>>;

const PI: f32 = 3.14159265;

// The 9 real SH basis functions of bands 0 to 2 at unit direction d. CPU twin:
// `environment::sh9`.
fn sh9(d: vec3<f32>) -> array<f32, 9> {
    return array<f32, 9>(
        0.282095,
        0.488603 * d.y,
        0.488603 * d.z,
        0.488603 * d.x,
        1.092548 * d.x * d.y,
        1.092548 * d.y * d.z,
        0.315392 * (3.0 * d.z * d.z - 1.0),
        1.092548 * d.x * d.z,
        0.546274 * (d.x * d.x - d.y * d.y),
    );
}

// The diffuse radiance of a white surface with normal n. CPU twin: `Environment::irradiance`.
fn env_irradiance(n: vec3<f32>) -> vec3<f32> {
    let y = sh9(n);
    var e = vec3<f32>(0.0);
    for (var k = 0u; k < 9u; k++) {
        e += params.environment_sh[k].xyz * y[k];
    }
    return max(e, vec3<f32>(0.0));
}

// The radiance seen along d: the nearest kept pixel. CPU twin: `Environment::radiance`.
fn env_radiance(d: vec3<f32>) -> vec3<f32> {
    let size = vec2<u32>(params.environment.xy);
    let phi = atan2(d.x, -d.z);
    let theta = acos(clamp(d.y, -1.0, 1.0));
    let u = 0.5 + phi / (2.0 * PI);
    let v = theta / PI;
    let i = min(u32(u * f32(size.x)), size.x - 1u);
    let j = min(u32(v * f32(size.y)), size.y - 1u);
    return environment_pixels[j * size.x + i].xyz;
}

fn shade(albedo: vec3<f32>, normal: vec3<f32>, ao: f32, visibility: f32, bent: vec3<f32>) -> vec3<f32> {
    var sky = params.sky.xyz;
    if params.environment.z > 0.0 {
        var n = normal;
        if params.environment.w > 0.0 && dot(bent, bent) > 0.0 {
            n = normalize(bent);
        }
        sky = env_irradiance(n);
    }
    var c = albedo * sky * ao;
    if params.sun_direction.w > 0.0 {
        let cosine = max(dot(normal, params.sun_direction.xyz), 0.0);
        c += albedo * params.sun_color.xyz * (cosine * visibility);
    }
    return c;
}

// The colour where the primary ray along `dir` missed: the sky, or the environment map.
fn background(dir: vec3<f32>) -> vec3<f32> {
    if params.environment.z > 0.0 {
        return env_radiance(dir);
    }
    return params.sky.xyz;
}

// The colour of the surface point x: `shade` with the sun's visibility from x.
fn shade_surface(x: vec3<f32>, n: vec3<f32>, albedo: vec3<f32>, ao_bent: vec4<f32>) -> vec3<f32> {
    var visibility = 1.0;
    if params.sun_direction.w > 0.0 {
        visibility = sun_light(x, n, params.sun_direction.xyz);
    }
    return shade(albedo, n, ao_bent.x, visibility, ao_bent.yzw);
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
    let albedo = gbuffer_load(gbuf_albedo, pixel).xyz;
    let c = shade_surface(pd.xyz, n, albedo, gbuffer_load(ao_final, pixel));
    return bitcast<vec4<u32>>(vec4<f32>(c, 1.0));
}
