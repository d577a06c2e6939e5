// Height fields: every height map the scene uses, one after another in a storage buffer,
// sampled bilinearly. CPU twins: `heightmap::HeightMap::bilinear`, `sdf::sd_heightfield`.
// Needs: sd_box.

@group(0) @binding(10) var<storage, read> heights: array<f32>;

// The bilinear height in [0, 1] at (u, v), each clamped to [0, 1], of the dims.x × dims.y map
// stored from `offset`: the last cell serves the far edge.
fn height_bilinear(offset: u32, dims: vec2<u32>, u: f32, v: f32) -> f32 {
    let tx = clamp(u, 0.0, 1.0) * f32(dims.x - 1u);
    let ty = clamp(v, 0.0, 1.0) * f32(dims.y - 1u);
    let i = min(u32(floor(tx)), dims.x - 2u);
    let j = min(u32(floor(ty)), dims.y - 2u);
    let fx = tx - f32(i);
    let fy = ty - f32(j);
    let k = offset + j * dims.x + i;
    let top = heights[k] + (heights[k + 1u] - heights[k]) * fx;
    let bottom = heights[k + dims.x] + (heights[k + dims.x + 1u] - heights[k + dims.x]) * fx;
    return top + (bottom - top) * fy;
}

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
