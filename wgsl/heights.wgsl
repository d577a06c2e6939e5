// Every height map the scene uses (height fields and displacement), one after another in a
// storage buffer, sampled bilinearly. CPU twin: `heightmap::HeightMap::bilinear`.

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

