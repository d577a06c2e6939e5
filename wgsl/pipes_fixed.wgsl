// The n pipes, unless the free ball about the tangent sphere's centre leaves at most
// OPEN_SPHERE_UNSEEN of it unseen (a constant codegen emits from `contract`): then it is open
// without a pipe, for one plain evaluation. The pipes are walked in one loop of steps, in order:
// a lane whose pipe is over starts its next one at the next step, where a loop over pipes waits
// on every pipe for the slowest lane of its SIMD group (the per-pixel pattern gives neighbouring
// lanes different pipes, so their walks differ in length). CPU twin: `ao_volumetric_pipes`
// without a target error.
fn volumetric_pipes(f: PipeFrame, s: ptr<function, PipeSums>) -> u32 {
    let n = params.samples;
    if n == 0u || sphere_unseen(f) <= OPEN_SPHERE_UNSEEN {
        return 0u;
    }
    var k = 0u;
    var pipe: Pipe;
    var chord: Chord;
    var w: Walk;
    start_pipe(f, k, &pipe, &chord, &w);
    loop {
        if walk_node(pipe.q, f.walk, pipe.h, &w, &chord) {
            _ = add_pipe(f, pipe, chord, s);
            k += 1u;
            if k == n {
                break;
            }
            start_pipe(f, k, &pipe, &chord, &w);
        }
    }
    return n;
}
