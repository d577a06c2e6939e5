// Displacement by a height map projected along the object's local y axis (`Projection::Planar`).
// CPU twin: `sdf::relief_height`. Needs: mirror_repeat (sdf_mirror.wgsl), height_bilinear
// (heights.wgsl).

// amplitude * H(u, v) at the local point q, u = x / tile, v = z / tile mirrored.
fn relief_height(q: vec3<f32>, amplitude: f32, tile: f32, offset: u32, dims: vec2<u32>) -> f32 {
    return amplitude * height_bilinear(offset, dims, mirror_repeat(q.x / tile), mirror_repeat(q.z / tile));
}
