// Dual-number twin of sd_heightfield (dual.wgsl). CPU twin: `sdf::sd_heightfield` over
// `dual::Dual`. Needs: heights and the cell choice of sdf_heightfield.wgsl, sd_box_dual.

fn height_bilinear_dual(offset: u32, dims: vec2<u32>, u: vec2<f32>, v: vec2<f32>) -> vec2<f32> {
    let tx = d_clamp(u, 0.0, 1.0) * f32(dims.x - 1u);
    let ty = d_clamp(v, 0.0, 1.0) * f32(dims.y - 1u);
    let i = min(u32(floor(tx.x)), dims.x - 2u);
    let j = min(u32(floor(ty.x)), dims.y - 2u);
    let fx = tx - d_const(f32(i));
    let fy = ty - d_const(f32(j));
    let k = offset + j * dims.x + i;
    let top = d_const(heights[k]) + fx * (heights[k + 1u] - heights[k]);
    let bottom = d_const(heights[k + dims.x]) + fx * (heights[k + dims.x + 1u] - heights[k + dims.x]);
    return top + d_mul(bottom - top, fy);
}

fn sd_heightfield_dual(p: Dual3, size: vec2<f32>, height: f32, depth: f32, inv_norm: f32, offset: u32, dims: vec2<u32>) -> vec2<f32> {
    let u = d3_x(p) / size.x + d_const(0.5);
    let v = d3_z(p) / size.y + d_const(0.5);
    let h = height_bilinear_dual(offset, dims, u, v) * height;
    let surface = (d3_y(p) - h) * inv_norm;
    let centre = vec3<f32>(0.0, 0.5 * (height - depth), 0.0);
    let half_extents = vec3<f32>(0.5 * size.x, 0.5 * (height + depth), 0.5 * size.y);
    return d_max(sd_box_dual(d3_sub(p, centre), half_extents), surface);
}
