// Half-space dot(p, n) <= offset. Exact. CPU twin: `sdf::sd_plane`.
fn sd_plane(p: vec3<f32>, n: vec3<f32>, offset: f32) -> f32 {
    return dot(p, n) - offset;
}
