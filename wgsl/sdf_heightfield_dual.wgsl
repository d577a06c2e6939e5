// Dual-number twin of sd_heightfield (dual.wgsl). CPU twin: `sdf::sd_heightfield` over
// `dual::Dual`. Needs: height_bilinear_dual (heights_dual.wgsl), sd_box_dual.

fn sd_heightfield_dual(p: Dual3, size: vec2<f32>, height: f32, depth: f32, inv_norm: f32, offset: u32, dims: vec2<u32>) -> vec2<f32> {
    let u = d3_x(p) / size.x + d_const(0.5);
    let v = d3_z(p) / size.y + d_const(0.5);
    let h = height_bilinear_dual(offset, dims, u, v) * height;
    let surface = (d3_y(p) - h) * inv_norm;
    let centre = vec3<f32>(0.0, 0.5 * (height - depth), 0.0);
    let half_extents = vec3<f32>(0.5 * size.x, 0.5 * (height + depth), 0.5 * size.y);
    return d_max(sd_box_dual(d3_sub(p, centre), half_extents), surface);
}
