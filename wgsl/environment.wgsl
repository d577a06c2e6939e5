// The light of an environment map (scene `[lighting] environment`): its SH irradiance on the
// surfaces, by the bent normal where asked for, and its radiance behind the misses. Codegen
// includes this file only for a scene with one (else sky.wgsl). CPU twins: `shade::shade`,
// `shade::background` and `src/environment.rs`. Needs: PI (shade.wgsl).

@group(0) @binding(11) var<storage, read> environment_pixels: array<vec4<f32>>;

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

// The irradiance over pi that lights a surface with this normal and bent normal.
fn sky_irradiance(normal: vec3<f32>, bent: vec3<f32>) -> vec3<f32> {
    var n = normal;
    if params.environment.w > 0.0 && dot(bent, bent) > 0.0 {
        n = normalize(bent);
    }
    return env_irradiance(n);
}

// The colour where the primary ray along `dir` missed.
fn background(dir: vec3<f32>) -> vec3<f32> {
    return env_radiance(dir);
}
