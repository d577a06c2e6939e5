// Capped cylinder about the y axis, radius r, half height h. Exact. CPU twin: `sdf::sd_cylinder`.
fn sd_cylinder(p: vec3<f32>, r: f32, h: f32) -> f32 {
    let dx = length(p.xz) - r;
    let dy = abs(p.y) - h;
    return min(max(dx, dy), 0.0) + length(vec2<f32>(max(dx, 0.0), max(dy, 0.0)));
}
