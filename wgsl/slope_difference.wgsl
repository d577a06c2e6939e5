// f and ∂f/∂z at p along the pipe axis by a central (knobs.y = 0) or forward (1) difference,
// with a step of at least params.ao_extra.x times the distance from the camera.
// CPU twin: `cpu::ao_volumetric`'s difference slope.
fn value_and_slope(p: vec3<f32>, axis: vec3<f32>) -> vec2<f32> {
    let fp = map(p);
    let delta = max(params.ao.y, params.ao_extra.x * length(p));
    if params.knobs.y == 1u {
        return vec2<f32>(fp, (map(p + axis * delta) - fp) / delta);
    }
    return vec2<f32>(fp, (map(p + axis * delta) - map(p - axis * delta)) / (2.0 * delta));
}
