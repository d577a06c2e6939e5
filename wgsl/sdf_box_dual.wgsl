// Dual-number twin of sd_box (dual.wgsl). CPU twin: `sdf::sd_box` over `dual::Dual`.
fn sd_box_dual(p: Dual3, b: vec3<f32>) -> vec2<f32> {
    let q = d3_sub(d3_abs(p), b);
    let inside = d_min(d_max(d_max(d3_x(q), d3_y(q)), d3_z(q)), d_const(0.0));
    return d3_length(d3_max0(q)) + inside;
}
