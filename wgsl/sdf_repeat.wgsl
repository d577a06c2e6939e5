// Finite domain repetition: count instances per axis, period apart, centred on the origin.
// CPU twin: `sdf::op_repeat`.
fn op_repeat_axis(p: f32, s: f32, n: f32) -> f32 {
    if n <= 1.0 {
        return p;
    }
    let shifted = p + s * (n - 1.0) * 0.5;
    let id = clamp(floor(shifted / s + 0.5), 0.0, n - 1.0);
    return shifted - s * id;
}

fn op_repeat(p: vec3<f32>, period: vec3<f32>, count: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        op_repeat_axis(p.x, period.x, count.x),
        op_repeat_axis(p.y, period.y, count.y),
        op_repeat_axis(p.z, period.z, count.z),
    );
}
