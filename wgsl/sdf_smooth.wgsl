// Polynomial smooth minimum (Quilez) and its intersection and difference forms.
// CPU twins: `sdf::op_smooth_union`, `op_smooth_intersection`, `op_smooth_difference`.
fn op_smooth_union(a: f32, b: f32, k: f32) -> f32 {
    let h = max(k - abs(a - b), 0.0) / k;
    return min(a, b) - h * h * k * 0.25;
}

fn op_smooth_intersection(a: f32, b: f32, k: f32) -> f32 {
    return -op_smooth_union(-a, -b, k);
}

fn op_smooth_difference(a: f32, b: f32, k: f32) -> f32 {
    return op_smooth_intersection(a, -b, k);
}
