// The n pipes, unless the free ball about the tangent sphere's centre leaves at most
// OPEN_SPHERE_UNSEEN of it unseen (a constant codegen emits from `contract`): then it is open
// without a pipe, for one plain evaluation. CPU twin: `ao_volumetric_pipes` without a target
// error.
fn volumetric_pipes(f: PipeFrame, s: ptr<function, PipeSums>) -> u32 {
    if unseen_share(map(f.centre) / f.r) <= OPEN_SPHERE_UNSEEN {
        return 0u;
    }
    let n = params.samples;
    for (var i = 0u; i < n; i++) {
        _ = add_pipe(f, i, s);
    }
    return n;
}
