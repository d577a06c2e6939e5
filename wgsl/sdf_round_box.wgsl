// Box with half extents b, edges rounded by r. Exact. Needs sd_box. CPU twin: `sdf::sd_round_box`.
fn sd_round_box(p: vec3<f32>, b: vec3<f32>, r: f32) -> f32 {
    return sd_box(p, b - vec3<f32>(r)) - r;
}
