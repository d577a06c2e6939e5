// Dual-number twins of the polynomial smooth minimum and its forms (dual.wgsl).
// CPU twins: `sdf::op_smooth_union` and the others over `dual::Dual`.
fn op_smooth_union_dual(a: vec2<f32>, b: vec2<f32>, k: f32) -> vec2<f32> {
    let h = d_max(d_const(k) - d_abs(a - b), d_const(0.0)) / k;
    return d_min(a, b) - d_mul(h, h) * (k * 0.25);
}

fn op_smooth_intersection_dual(a: vec2<f32>, b: vec2<f32>, k: f32) -> vec2<f32> {
    return -op_smooth_union_dual(-a, -b, k);
}

fn op_smooth_difference_dual(a: vec2<f32>, b: vec2<f32>, k: f32) -> vec2<f32> {
    return op_smooth_intersection_dual(a, -b, k);
}
