// Displacement by a height map projected along the object's local y axis. CPU twins:
// `sdf::mirror_repeat`, `sdf::relief_height`. Needs: height_bilinear (heights.wgsl).

// u in [0, 1], then back down to 0 at 2, and so on: the map tiles without seams.
fn mirror_repeat(u: f32) -> f32 {
    let s = u - 2.0 * floor(u * 0.5);
    return select(s, 2.0 - s, s > 1.0);
}

// amplitude * H(u, v) at the local point q, u = x / tile, v = z / tile mirrored.
fn relief_height(q: vec3<f32>, amplitude: f32, tile: f32, offset: u32, dims: vec2<u32>) -> f32 {
    return amplitude * height_bilinear(offset, dims, mirror_repeat(q.x / tile), mirror_repeat(q.z / tile));
}
