// Dual-number twin of sd_plane (dual.wgsl). CPU twin: `sdf::sd_plane` over `dual::Dual`.
fn sd_plane_dual(p: Dual3, n: vec3<f32>, offset: f32) -> vec2<f32> {
    return d3_dot(p, n) - d_const(offset);
}
