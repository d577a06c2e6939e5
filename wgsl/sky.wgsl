// The light of a uniform sky (scene `[lighting] sky`), for a scene without an environment map
// (else environment.wgsl). CPU twins: `shade::shade`, `shade::background`.

// The irradiance over pi that lights a surface: the sky's, whatever its normal.
fn sky_irradiance(normal: vec3<f32>, bent: vec3<f32>) -> vec3<f32> {
    return params.sky.xyz;
}

// The colour where the primary ray along `dir` missed.
fn background(dir: vec3<f32>) -> vec3<f32> {
    return params.sky.xyz;
}
