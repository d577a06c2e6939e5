// Dual-number twin of sd_cylinder (dual.wgsl). CPU twin: `sdf::sd_cylinder` over `dual::Dual`.
fn sd_cylinder_dual(p: Dual3, r: f32, h: f32) -> vec2<f32> {
    let zero = d_const(0.0);
    let dx = d_len2(d3_x(p), d3_z(p)) - d_const(r);
    let dy = d_abs(d3_y(p)) - d_const(h);
    return d_min(d_max(dx, dy), zero) + d_len2(d_max(dx, zero), d_max(dy, zero));
}
