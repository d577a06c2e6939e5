// Dual-number twin of sd_capped_cone (dual.wgsl). CPU twin: `sdf::sd_capped_cone` over
// `dual::Dual`.
fn sd_capped_cone_dual(p: Dual3, h: f32, r1: f32, r2: f32) -> vec2<f32> {
    let qx = d_len2(d3_x(p), d3_z(p));
    let qy = d3_y(p);
    let k1 = vec2<f32>(r2, h);
    let k2 = vec2<f32>(r2 - r1, 2.0 * h);
    let cap_r = select(r2, r1, qy.x < 0.0);
    let cax = qx - d_min(qx, d_const(cap_r));
    let cay = d_abs(qy) - d_const(h);
    let t = d_clamp(((d_const(k1.x) - qx) * k2.x + (d_const(k1.y) - qy) * k2.y) / dot(k2, k2), 0.0, 1.0);
    let cbx = qx - d_const(k1.x) + t * k2.x;
    let cby = qy - d_const(k1.y) + t * k2.y;
    let s = select(1.0, -1.0, cbx.x < 0.0 && cay.x < 0.0);
    let a = d_mul(cax, cax) + d_mul(cay, cay);
    let b = d_mul(cbx, cbx) + d_mul(cby, cby);
    return s * d_sqrt(d_min(a, b));
}
