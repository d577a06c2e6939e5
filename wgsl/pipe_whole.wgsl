// A pipe model that resolves the whole chord at once (pipe_free: pipe_taylor.wgsl,
// pipe_newton.wgsl, pipe_segments.wgsl, pipe_march.wgsl) walks it in one step of the pixel's
// loop over its pipes (pipes_fixed.wgsl, pipes_target.wgsl), as subdivide.wgsl walks a node.
// Such a walk has no state (a WGSL struct needs a member, which nothing reads).
struct Walk {
    unused: u32,
}

fn walk_new(h: f32) -> Walk {
    return Walk(0u);
}

fn walk_node(q: vec3<f32>, a: vec3<f32>, h: f32, w: ptr<function, Walk>, c: ptr<function, Chord>) -> bool {
    pipe_free(q, a, h, c);
    return true;
}
