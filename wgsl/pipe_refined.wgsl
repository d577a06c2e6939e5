// Certified subdivision whose effort follows the geometry (subdivide.wgsl): a node is halved
// until it is certified or no longer than 2 PIPE_LEAF_HALF (the scene's leaf limit,
// `AoParams::pipe_leaf_half`), within PIPE_BUDGET evaluations a pipe (constants codegen emits).
// CPU twin: `pipe_models::pipe_free`, PipeModel::Refined.

const PIPE_NODES: u32 = PIPE_BUDGET;

// Below the root (halved wherever it is not certified), a node is a leaf when halving it would
// leave fewer evaluations of the budget than its two halves and the right siblings still to come
// need, one each, or when it is at depth PIPE_MIN_DEPTH or below and short.
// CPU twin: `Subdivision::at_leaf`.
fn node_is_leaf(d: u32, i: u32, half: f32, used: u32) -> bool {
    if d == 0u {
        return false;
    }
    let pending = d - countOneBits(i);
    if used + 3u + pending > PIPE_BUDGET {
        return true;
    }
    return d >= PIPE_MIN_DEPTH && half <= PIPE_LEAF_HALF;
}

// f (and df/dz where needed) at a node: node_value (slope_*.wgsl). A plain first evaluation at
// the root, which certifies most chords, cost more on lavapipe than it saved (the loop then
// holds two evaluations of the scene): the pixel's first test is the open sphere
// (pipes_fixed.wgsl).
fn pipe_node(p: vec3<f32>, a: vec3<f32>, d: u32, leaf: bool) -> vec2<f32> {
    return node_value(p, a, leaf);
}

fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    subdivide(q, a, h, c);
}
