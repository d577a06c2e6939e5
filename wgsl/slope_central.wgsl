// The difference step at p: at least params.derivative_step_per_distance times the distance from the camera.
fn difference_step(p: vec3<f32>) -> f32 {
    return max(params.derivative_step, params.derivative_step_per_distance * length(p));
}

// f and df/dz of the scene's implicit part (map_implicit, generated) at p along the pipe axis,
// by a central difference. CPU twin: `cpu::ao_volumetric`'s value_and_slope.
fn value_and_slope(p: vec3<f32>, axis: vec3<f32>) -> vec2<f32> {
    let delta = difference_step(p);
    return vec2<f32>(map_implicit(p), (map_implicit(p + axis * delta) - map_implicit(p - axis * delta)) / (2.0 * delta));
}

// f at a node of the certified subdivision, and df/dz where it is a leaf (subdivide.wgsl).
fn node_value(p: vec3<f32>, axis: vec3<f32>, leaf: bool) -> vec2<f32> {
    if leaf {
        return value_and_slope(p, axis);
    }
    return vec2<f32>(map_implicit(p), 0.0);
}
