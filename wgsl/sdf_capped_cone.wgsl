// Capped cone about the y axis, half height h, radius r1 at y = -h and r2 at y = +h. Exact.
// CPU twin: `sdf::sd_capped_cone`.
fn sd_capped_cone(p: vec3<f32>, h: f32, r1: f32, r2: f32) -> f32 {
    let qx = length(p.xz);
    let qy = p.y;
    let k1 = vec2<f32>(r2, h);
    let k2 = vec2<f32>(r2 - r1, 2.0 * h);
    let cap_r = select(r2, r1, qy < 0.0);
    let ca = vec2<f32>(qx - min(qx, cap_r), abs(qy) - h);
    let t = clamp(((k1.x - qx) * k2.x + (k1.y - qy) * k2.y) / dot(k2, k2), 0.0, 1.0);
    let cb = vec2<f32>(qx - k1.x + k2.x * t, qy - k1.y + k2.y * t);
    let s = select(1.0, -1.0, cb.x < 0.0 && ca.y < 0.0);
    return s * sqrt(min(dot(ca, ca), dot(cb, cb)));
}
