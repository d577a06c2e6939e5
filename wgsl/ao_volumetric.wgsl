// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: value_and_slope of the scene's implicit part
// (slope_difference.wgsl or slope_dual.wgsl), height_fields_free (generated: the other factors
// of the product of characteristic functions, see ao_heightfield.wgsl), the `samples` buffer
// (ao_pass.wgsl), pipes.wgsl, and the relief factor (ao_relief.wgsl).

// The crossing refined by params.knobs.x Newton steps from the Taylor estimate. CPU twin:
// `newton_crossing`.
fn newton_crossing(q: vec3<f32>, fq: f32, g: f32, axis: vec3<f32>) -> f32 {
    var z = -fq / g;
    for (var i = 0u; i < params.knobs.x; i++) {
        let p = q + axis * z;
        let fg = value_and_slope(p, axis);
        let fp = fg.x;
        let gp = fg.y;
        let next = z - fp / gp;
        // next == next rejects NaN; the bound rejects infinity (WGSL has no isinf).
        if abs(gp) < params.ao_extra.y || next != next || abs(next) > 3.0e38 {
            break;
        }
        z = next;
    }
    return z;
}

// V(x) and the bent normal: the direction from x to the free volume's centroid, estimated as
// N r plus how far the free parts' centroid lies from the chords' centroid (so an open point
// gets exactly N, whatever the sample set's asymmetry).
fn ao_volumetric(x: vec3<f32>, normal: vec3<f32>, axis: vec3<f32>, rotation: vec2<f32>) -> vec4<f32> {
    let radius = params.ao.x;
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let frame = tangent_frame(axis);
    let relief = relief_at(x, difference_step(x));
    relief_own = relief.id;
    var free = 0.0;
    var chords = 0.0;
    var free_moment = vec3<f32>(0.0);
    var chord_moment = vec3<f32>(0.0);
    let n = params.counts.y;
    for (var i = 0u; i < n; i++) {
        let pipe = pipe_at(i, rotation, tangent_sphere_centre, frame, r);
        let q = pipe.q;
        let h = pipe.h;
        let fg = value_and_slope(q, axis);
        let fq = fg.x;
        let g = fg.y;
        // Refinement starts only from a well-conditioned slope (CPU twin: the same test).
        var part = vec2<f32>(0.0);
        if abs(g) < params.ao_extra.y || params.knobs.x == 0u {
            part = pipe_free_interval(fq, g, h);
        } else {
            part = interval_beyond(newton_crossing(q, fq, g, axis), g, h);
        }
        // The free set is the intersection of every factor's: so is its part of the chord.
        let others = height_fields_free(q, axis, h, difference_step(q));
        let own = relief_free(relief, q, axis, h, difference_step(q));
        let lo = max(max(part.x, others.x), own.x);
        let hi = min(min(part.y, others.y), own.y);
        let free_part = max(hi - lo, 0.0);
        free += free_part;
        chords += 2.0 * h;
        let offset = q - tangent_sphere_centre;
        free_moment += (offset + axis * (0.5 * (lo + hi))) * free_part;
        chord_moment += offset * (2.0 * h);
    }
    var bent = normal * r;
    if free > 0.0 && chords > 0.0 {
        bent += free_moment / free - chord_moment / chords;
    }
    return vec4<f32>(pipe_openness(free, chords, n), normalize(bent));
}
