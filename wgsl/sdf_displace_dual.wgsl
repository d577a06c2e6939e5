// Dual-number twin of the planar displacement (dual.wgsl). CPU twin: `sdf::relief_height` over
// `dual::Dual`. Needs: mirror_repeat_dual (sdf_mirror_dual.wgsl), height_bilinear_dual
// (heights_dual.wgsl).

fn relief_height_dual(q: Dual3, amplitude: f32, tile: f32, offset: u32, dims: vec2<u32>) -> vec2<f32> {
    let u = mirror_repeat_dual(d3_x(q) / tile);
    let v = mirror_repeat_dual(d3_z(q) / tile);
    return height_bilinear_dual(offset, dims, u, v) * amplitude;
}
