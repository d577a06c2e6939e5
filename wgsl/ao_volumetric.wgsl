// Volumetric AO by pipes through the tangent sphere (Eqs. 7-8).
// CPU twin: `src/cpu/ao_volumetric.rs`. Needs: walk_new and walk_node (the pipe model:
// subdivide.wgsl with pipe_certified.wgsl or pipe_refined.wgsl, or pipe_whole.wgsl), its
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

// Starts pipe i: where it is, its chord with nothing free yet, and its model's walk (walk_new
// and walk_node: subdivide.wgsl, or pipe_whole.wgsl). (Whole variables, not the fields of one
// struct: a pointer to a field is no function argument in WGSL, and naga's SPIR-V writer
// panics on one.)
fn start_pipe(f: PipeFrame, i: u32, pipe: ptr<function, Pipe>, chord: ptr<function, Chord>, w: ptr<function, Walk>) {
    let p = pipe_at(i, f.jitter, f.centre, f.frame, f.r);
    *pipe = p;
    *chord = chord_new(chord_clip(p.q, f.walk, p.h), p.h);
    *w = walk_new(p.h);
}

// A walked pipe's free length and chord length, added to the sums.
fn add_pipe(f: PipeFrame, pipe: Pipe, chord: Chord, s: ptr<function, PipeSums>) -> vec2<f32> {
    let w = 2.0 * pipe.h;
    (*s).free += chord.free;
    (*s).chords += w;
    let offset = pipe.q - f.centre;
    (*s).free_moment += offset * chord.free + f.walk * chord.moment;
    (*s).chord_moment += offset * w;
    return vec2<f32>(chord.free, w);
}

// The share of the tangent sphere outside the free ball about its centre: where it is small
// enough, the sphere is open without a pipe (pipes_*.wgsl).
fn sphere_unseen(f: PipeFrame) -> f32 {
    return unseen_share(map(f.centre) / f.r);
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
