// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: pipe_free (the pipe model, pipe_*.wgsl), its
// Chord (chord.wgsl and the definition's chord_*.wgsl), the `samples` buffer (ao_pass.wgsl),
// pipes.wgsl, and from codegen chord_factors_at and chord_clip: the free interval the scene's
// other factors (height fields, reliefs) leave of a chord, or all of it.

// V(x) and the bent normal: the direction from x to the free volume's centroid, estimated as
// N r plus how far the free parts' centroid lies from the chords' centroid (so an open point
// gets exactly N, whatever the sample set's asymmetry).
fn ao_volumetric(x: vec3<f32>, normal: vec3<f32>, axis: vec3<f32>, rotation: vec2<f32>) -> vec4<f32> {
    let radius = params.ao.x;
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let frame = tangent_frame(axis);
    // The chords are walked from their end on the tangent-plane side (the first hit's start).
    let walk = select(-axis, axis, dot(axis, normal) >= 0.0);
    chord_factors_at(x);
    var free = 0.0;
    var chords = 0.0;
    var free_moment = vec3<f32>(0.0);
    var chord_moment = vec3<f32>(0.0);
    let n = params.counts.y;
    for (var i = 0u; i < n; i++) {
        let pipe = pipe_at(i, rotation, tangent_sphere_centre, frame, r);
        var chord = chord_new(chord_clip(pipe.q, walk, pipe.h), pipe.h);
        pipe_free(pipe.q, walk, pipe.h, &chord);
        free += chord.free;
        chords += 2.0 * pipe.h;
        let offset = pipe.q - tangent_sphere_centre;
        free_moment += offset * chord.free + walk * chord.moment;
        chord_moment += offset * (2.0 * pipe.h);
    }
    var bent = normal * r;
    if free > 0.0 && chords > 0.0 {
        bent += free_moment / free - chord_moment / chords;
    }
    return vec4<f32>(pipe_openness(free, chords, n), normalize(bent));
}
