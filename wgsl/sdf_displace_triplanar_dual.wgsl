// Dual-number twin of the triplanar displacement (dual.wgsl). CPU twin: `sdf::relief_height`
// over `dual::Dual`. Needs: mirror_repeat_dual (sdf_mirror_dual.wgsl), height_bilinear_dual
// (heights_dual.wgsl).

// p_i^4 + delta for the box coordinate x * inv_half.
fn triplanar_weight_dual(x: vec2<f32>, inv_half: f32, delta: f32) -> vec2<f32> {
    let s = x * inv_half;
    let s2 = d_mul(s, s);
    return d_mul(s2, s2) + d_const(delta);
}

fn relief_height_triplanar_dual(
    q: Dual3,
    amplitude: f32,
    tile: f32,
    offset: u32,
    dims: vec2<u32>,
    center: vec3<f32>,
    inv_half: vec3<f32>,
    delta: f32,
) -> vec2<f32> {
    let p = d3_sub(q, center);
    let wx = triplanar_weight_dual(d3_x(p), inv_half.x, delta);
    let wy = triplanar_weight_dual(d3_y(p), inv_half.y, delta);
    let wz = triplanar_weight_dual(d3_z(p), inv_half.z, delta);
    let hx = height_bilinear_dual(offset, dims, mirror_repeat_dual(d3_z(q) / tile), mirror_repeat_dual(d3_y(q) / tile));
    let hy = height_bilinear_dual(offset, dims, mirror_repeat_dual(d3_x(q) / tile), mirror_repeat_dual(d3_z(q) / tile));
    let hz = height_bilinear_dual(offset, dims, mirror_repeat_dual(d3_x(q) / tile), mirror_repeat_dual(d3_y(q) / tile));
    let blend = d_mul(wx, hx) + d_mul(wy, hy) + d_mul(wz, hz);
    return d_div(blend * amplitude, wx + wy + wz);
}
