// Dual-number twin of sd_sphere (dual.wgsl). CPU twin: `sdf::sd_sphere` over `dual::Dual`.
fn sd_sphere_dual(p: Dual3, r: f32) -> vec2<f32> {
    return d3_length(p) - d_const(r);
}
