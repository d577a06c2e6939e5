// Dual-number twins of the displacement (dual.wgsl). CPU twins: `sdf::mirror_repeat` and
// `sdf::relief_height` over `dual::Dual`. Needs: height_bilinear_dual (sdf_heightfield_dual.wgsl's
// twin in heights_dual.wgsl).

fn mirror_repeat_dual(u: vec2<f32>) -> vec2<f32> {
    let s = u - 2.0 * floor(u.x * 0.5) * vec2<f32>(1.0, 0.0);
    return select(s, d_const(2.0) - s, s.x > 1.0);
}

fn relief_height_dual(q: Dual3, amplitude: f32, tile: f32, offset: u32, dims: vec2<u32>) -> vec2<f32> {
    let u = mirror_repeat_dual(d3_x(q) / tile);
    let v = mirror_repeat_dual(d3_z(q) / tile);
    return height_bilinear_dual(offset, dims, u, v) * amplitude;
}
