// Dual-number twin of height_bilinear (dual.wgsl). CPU twin: `HeightMap::bilinear` over
// `dual::Dual`. Needs: heights (heights.wgsl).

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
