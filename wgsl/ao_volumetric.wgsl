// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: pipe_free (the pipe model, pipe_*.wgsl), its
// Chord (chord.wgsl and the definition's chord_*.wgsl), volumetric_pipes (which pipes are
// taken: pipes_fixed.wgsl, or pipes_target.wgsl in the target-error mode), the `samples`
// buffer (ao_pass.wgsl), pipes.wgsl, and from codegen chord_factors_at and chord_clip: the free
// interval the scene's other factors (height fields, reliefs) leave of a chord, or all of it.

// The tangent sphere of the shaded point and the pipes' frame.
struct PipeFrame {
    centre: vec3<f32>,
    r: f32,
    frame: array<vec3<f32>, 2>,
    // The pipes' axis, pointing from their tangent-plane end (the first hit's start).
    walk: vec3<f32>,
    jitter: Jitter,
}

// The running sums over the pipes taken.
struct PipeSums {
    free: f32,
    chords: f32,
    free_moment: vec3<f32>,
    chord_moment: vec3<f32>,
}

// The pipes the last ao_volumetric took (the target-error mode's debug output).
var<private> pipes_taken: u32 = 0u;

// Pipe i's free length and chord length, added to the sums.
fn add_pipe(f: PipeFrame, i: u32, s: ptr<function, PipeSums>) -> vec2<f32> {
    let pipe = pipe_at(i, f.jitter, f.centre, f.frame, f.r);
    var chord = chord_new(chord_clip(pipe.q, f.walk, pipe.h), pipe.h);
    pipe_free(pipe.q, f.walk, pipe.h, &chord);
    let w = 2.0 * pipe.h;
    (*s).free += chord.free;
    (*s).chords += w;
    let offset = pipe.q - f.centre;
    (*s).free_moment += offset * chord.free + f.walk * chord.moment;
    (*s).chord_moment += offset * w;
    return vec2<f32>(chord.free, w);
}

// V(x) and the bent normal: the direction from x to the free volume's centroid, estimated as
// N r plus how far the free parts' centroid lies from the chords' centroid (so an open point
// gets exactly N, whatever the sample set's asymmetry).
fn ao_volumetric(x: vec3<f32>, normal: vec3<f32>, axis: vec3<f32>, jitter: Jitter) -> vec4<f32> {
    let r = 0.5 * params.radius;
    let f = PipeFrame(x + normal * r, r, tangent_frame(axis), select(-axis, axis, dot(axis, normal) >= 0.0), jitter);
    chord_factors_at(x);
    var s = PipeSums(0.0, 0.0, vec3<f32>(0.0), vec3<f32>(0.0));
    let n = volumetric_pipes(f, &s);
    pipes_taken = n;
    var bent = normal * r;
    if s.free > 0.0 && s.chords > 0.0 {
        bent += s.free_moment / s.free - s.chord_moment / s.chords;
    }
    return vec4<f32>(pipe_openness(s.free, s.chords, n), normalize(bent));
}
