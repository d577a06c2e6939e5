// Height fields. CPU twin: `sdf::sd_heightfield`. Needs: height_bilinear (heights.wgsl), sd_box.

// Terrain y = height * map(u, v) over the size.x × size.y rectangle, solid down to -depth:
// the slab's box distance or the vertical gap times inv_norm = 1 / sqrt(1 + L^2), the larger.
fn sd_heightfield(p: vec3<f32>, size: vec2<f32>, height: f32, depth: f32, inv_norm: f32, offset: u32, dims: vec2<u32>) -> f32 {
    let u = p.x / size.x + 0.5;
    let v = p.z / size.y + 0.5;
    let h = height * height_bilinear(offset, dims, u, v);
    let surface = (p.y - h) * inv_norm;
    let centre = vec3<f32>(0.0, 0.5 * (height - depth), 0.0);
    let half_extents = vec3<f32>(0.5 * size.x, 0.5 * (height + depth), 0.5 * size.y);
    return max(sd_box(p - centre, half_extents), surface);
}
