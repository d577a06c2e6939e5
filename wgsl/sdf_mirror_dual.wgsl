// Dual-number twin of the mirrored repeat (dual.wgsl). CPU twin: `sdf::mirror_repeat` over
// `dual::Dual`.

fn mirror_repeat_dual(u: vec2<f32>) -> vec2<f32> {
    let s = u - 2.0 * floor(u.x * 0.5) * vec2<f32>(1.0, 0.0);
    return select(s, d_const(2.0) - s, s.x > 1.0);
}
