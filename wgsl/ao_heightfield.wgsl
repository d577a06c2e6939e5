// The height-field factor of the volumetric estimator (the product of characteristic
// functions). CPU twin: `src/cpu/ao_heightfield.rs`. Needs: height_bilinear and
// sd_heightfield (sdf_heightfield.wgsl), pipe_free_interval and UP_PARALLEL (pipes.wgsl).

// The free part of the chord z in [-h, h] through the local point p along the local unit axis
// a that the height field leaves, in local units: read from the heights along the up axis,
// z* = (height * map(u, v) - p.y) / a.y, free above it, nothing outside the rectangle;
// otherwise a Taylor step on its distance bound with a central difference of step delta.
fn heightfield_free(p: vec3<f32>, a: vec3<f32>, h: f32, delta: f32, size: vec2<f32>, height: f32, depth: f32, inv_norm: f32, offset: u32, dims: vec2<u32>) -> vec2<f32> {
    if abs(a.y) >= UP_PARALLEL {
        let u = p.x / size.x + 0.5;
        let v = p.z / size.y + 0.5;
        if !(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0) {
            return vec2<f32>(-h, h);
        }
        let z = clamp((height * height_bilinear(offset, dims, u, v) - p.y) / a.y, -h, h);
        return select(vec2<f32>(-h, z), vec2<f32>(z, h), a.y > 0.0);
    }
    let f = sd_heightfield(p, size, height, depth, inv_norm, offset, dims);
    let ahead = sd_heightfield(p + a * delta, size, height, depth, inv_norm, offset, dims);
    let behind = sd_heightfield(p - a * delta, size, height, depth, inv_norm, offset, dims);
    return pipe_free_interval(f, (ahead - behind) / (2.0 * delta), h);
}
