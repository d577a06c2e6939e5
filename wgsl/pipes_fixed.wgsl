// Every one of the n pipes. CPU twin: `ao_volumetric_pipes` without a target error.
fn volumetric_pipes(f: PipeFrame, s: ptr<function, PipeSums>) -> u32 {
    let n = params.samples;
    for (var i = 0u; i < n; i++) {
        _ = add_pipe(f, i, s);
    }
    return n;
}
