// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: map(p), the `samples` buffer (ao_pass.wgsl),
// free_length_beyond and pipe_openness (pipes.wgsl).

// Free length of one pipe's chord z in [-h, h] under the linear model f + z g (Eq. 7).
fn pipe_free_length(f: f32, g: f32, h: f32) -> f32 {
    if abs(g) < params.ao.z {
        return select(0.0, 2.0 * h, f >= 0.0);
    }
    // The Taylor estimate of the crossing, z* = -f / (df/dz).
    return free_length_beyond(-f / g, g, h);
}

// df/dz at p (where f is fp): central (knobs.y = 0) or forward (1) difference, with a step of
// at least params.ao_extra.x times the distance from the camera.
fn slope(p: vec3<f32>, fp: f32, axis: vec3<f32>) -> f32 {
    let delta = max(params.ao.y, params.ao_extra.x * length(p));
    if params.knobs.y == 1u {
        return (map(p + axis * delta) - fp) / delta;
    }
    return (map(p + axis * delta) - map(p - axis * delta)) / (2.0 * delta);
}

// The crossing refined by params.knobs.x Newton steps from the Taylor estimate. CPU twin:
// `newton_crossing`.
fn newton_crossing(q: vec3<f32>, fq: f32, g: f32, axis: vec3<f32>) -> f32 {
    var z = -fq / g;
    for (var i = 0u; i < params.knobs.x; i++) {
        let p = q + axis * z;
        let fp = map(p);
        let gp = slope(p, fp, axis);
        let next = z - fp / gp;
        // next == next rejects NaN; the bound rejects infinity (WGSL has no isinf).
        if abs(gp) < params.ao_extra.y || next != next || abs(next) > 3.0e38 {
            break;
        }
        z = next;
    }
    return z;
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
        let g = slope(q, fq, axis);
        // Refinement starts only from a well-conditioned slope (CPU twin: the same test).
        if abs(g) < params.ao_extra.y || params.knobs.x == 0u {
            free += pipe_free_length(fq, g, h);
        } else {
            free += free_length_beyond(newton_crossing(q, fq, g, axis), g, h);
        }
        chords += 2.0 * h;
    }
    return pipe_openness(free, chords, n);
}
