// Torus in the xz-plane. Exact. CPU twin: `sdf::sd_torus`.
fn sd_torus(p: vec3<f32>, major: f32, minor: f32) -> f32 {
    let q = vec2<f32>(length(p.xz) - major, p.y);
    return length(q) - minor;
}
