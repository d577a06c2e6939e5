// The target-error mode: no pipe where the free ball about the tangent sphere's centre leaves
// at most TARGET_ERROR of the sphere unseen; else pipes from a progressive set, TARGET_BATCH at
// a time and at least two batches, until the estimate of V's error is at most TARGET_ERROR or
// the n pipes run out (the constants codegen emits). CPU twin: `ao_volumetric_pipes` with a
// target error.

// The delta-method standard error of V = sum d / sum w over k pipes, from the sums of d, w,
// d^2, d w and w^2. CPU twin: `pipes::pipe_standard_error`.
fn pipe_standard_error(k: u32, sd: f32, sw: f32, sdd: f32, sdw: f32, sww: f32) -> f32 {
    if k < 2u || sw <= 0.0 {
        return 0.0;
    }
    let v = sd / sw;
    let residual = max(sdd - 2.0 * v * sdw + v * v * sww, 0.0);
    return sqrt(residual * f32(k) / (f32(k) - 1.0)) / sw;
}

// The estimate of V's error after k pipes: their standard error, unless all came out open (the
// unseen share) or all shut (everything). CPU twin: `pipes::pipe_error_estimate`.
fn pipe_error_estimate(k: u32, sd: f32, sw: f32, sdd: f32, sdw: f32, sww: f32, unseen: f32) -> f32 {
    let uniform = UNIFORM_PIPES * sw;
    if sd >= sw - uniform {
        return unseen;
    }
    if sd <= uniform {
        return 1.0;
    }
    return pipe_standard_error(k, sd, sw, sdd, sdw, sww);
}

fn volumetric_pipes(f: PipeFrame, s: ptr<function, PipeSums>) -> u32 {
    let unseen = sphere_unseen(f);
    if unseen <= TARGET_ERROR {
        return 0u;
    }
    let n = params.samples;
    if n == 0u {
        return 0u;
    }
    var dd = 0.0;
    var dw = 0.0;
    var ww = 0.0;
    // Walked in one loop of steps, as pipes_fixed.wgsl walks them.
    var k = 0u;
    var pipe: Pipe;
    var chord: Chord;
    var w: Walk;
    start_pipe(f, k, &pipe, &chord, &w);
    loop {
        if walk_node(pipe.q, f.walk, pipe.h, &w, &chord) {
            let d = add_pipe(f, pipe, chord, s);
            dd += d.x * d.x;
            dw += d.x * d.y;
            ww += d.y * d.y;
            k += 1u;
            if k == n || (k % TARGET_BATCH == 0u && k >= 2u * TARGET_BATCH && pipe_error_estimate(k, (*s).free, (*s).chords, dd, dw, ww, unseen) <= TARGET_ERROR) {
                break;
            }
            start_pipe(f, k, &pipe, &chord, &w);
        }
    }
    return k;
}
