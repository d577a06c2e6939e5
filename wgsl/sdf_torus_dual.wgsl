// Dual-number twin of sd_torus (dual.wgsl). CPU twin: `sdf::sd_torus` over `dual::Dual`.
fn sd_torus_dual(p: Dual3, major: f32, minor: f32) -> vec2<f32> {
    let ring = d_len2(d3_x(p), d3_z(p)) - d_const(major);
    return d_len2(ring, d3_y(p)) - d_const(minor);
}
