// Triplanar displacement (`Projection::Triplanar`): the map projected along x, y and z, blended
// by w_i = p_i^4 + delta over their sum, p = (q - center) * inv_half the point in the object's
// box. CPU twin: `sdf::relief_height`. Needs: mirror_repeat (sdf_mirror.wgsl), height_bilinear
// (heights.wgsl).

fn relief_height_triplanar(
    q: vec3<f32>,
    amplitude: f32,
    tile: f32,
    offset: u32,
    dims: vec2<u32>,
    center: vec3<f32>,
    inv_half: vec3<f32>,
    delta: f32,
) -> f32 {
    let p = (q - center) * inv_half;
    let p2 = p * p;
    let w = p2 * p2 + vec3<f32>(delta);
    let hx = height_bilinear(offset, dims, mirror_repeat(q.z / tile), mirror_repeat(q.y / tile));
    let hy = height_bilinear(offset, dims, mirror_repeat(q.x / tile), mirror_repeat(q.z / tile));
    let hz = height_bilinear(offset, dims, mirror_repeat(q.x / tile), mirror_repeat(q.y / tile));
    return amplitude * (w.x * hx + w.y * hy + w.z * hz) / (w.x + w.y + w.z);
}
