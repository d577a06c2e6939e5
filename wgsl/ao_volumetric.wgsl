// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: map(p), the `samples` buffer (ao_pass.wgsl).

// Free length of one pipe's chord z in [-h, h] under the linear model f + z g (Eq. 7).
fn pipe_free_length(f: f32, g: f32, h: f32) -> f32 {
    if abs(g) < params.ao.z {
        return select(0.0, 2.0 * h, f >= 0.0);
    }
    // The Taylor estimate of the crossing, z* = -f / (df/dz).
    let z_star = clamp(-f / g, -h, h);
    return select(h - z_star, z_star + h, g < 0.0);
}

fn ao_volumetric(x: vec3<f32>, normal: vec3<f32>, axis: vec3<f32>, rotation: vec2<f32>) -> f32 {
    let radius = params.ao.x;
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let frame = tangent_frame(axis);
    var free = 0.0;
    var chords = 0.0;
    let n = params.counts.y;
    for (var i = 0u; i < n; i++) {
        let d = samples[i].xy;
        let px = rotation.x * d.x - rotation.y * d.y;
        let py = rotation.y * d.x + rotation.x * d.y;
        let h = r * sqrt(max(1.0 - px * px - py * py, 0.0));
        let q = tangent_sphere_centre + (frame[0] * px + frame[1] * py) * r;
        let fq = map(q);
        let delta = max(params.ao.y, params.ao_extra.x * length(q));
        let g = (map(q + axis * delta) - map(q - axis * delta)) / (2.0 * delta);
        free += pipe_free_length(fq, g, h);
        chords += 2.0 * h;
    }
    var v = 1.0;
    if params.modes.x == 0u {
        if chords > 0.0 {
            v = free / chords;
        }
    } else {
        v = 3.0 * free / (2.0 * radius * f32(n));
    }
    return clamp(v, 0.0, 1.0);
}
