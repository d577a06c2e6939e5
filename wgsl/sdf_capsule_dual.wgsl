// Dual-number twin of sd_capsule (dual.wgsl). CPU twin: `sdf::sd_capsule` over `dual::Dual`.
fn sd_capsule_dual(p: Dual3, a: vec3<f32>, b: vec3<f32>, r: f32) -> vec2<f32> {
    let pa = d3_sub(p, a);
    let ba = b - a;
    let h = d_clamp(d3_dot(pa, ba) / dot(ba, ba), 0.0, 1.0);
    return d3_length(Dual3(pa.v - ba * h.x, pa.d - ba * h.y)) - d_const(r);
}
