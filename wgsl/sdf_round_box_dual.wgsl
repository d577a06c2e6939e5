// Dual-number twin of sd_round_box (dual.wgsl). CPU twin: `sdf::sd_round_box` over `dual::Dual`.
fn sd_round_box_dual(p: Dual3, b: vec3<f32>, r: f32) -> vec2<f32> {
    return sd_box_dual(p, b - vec3<f32>(r)) - d_const(r);
}
