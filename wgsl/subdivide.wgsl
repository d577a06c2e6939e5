// Certified subdivision in walk order from the root: node (depth d, index i) is the segment
// [-h + 2h i / 2^d, -h + 2h (i + 1) / 2^d]. A node whose centre is at least half its length from
// every surface (|f| >= L/2, f 1-Lipschitz) is wholly free or wholly solid; any other node is
// halved until it is a leaf (node_is_leaf), where a Taylor step at its centre decides. The model's
// file (pipe_certified.wgsl, pipe_refined.wgsl) gives node_is_leaf, PIPE_NODES (the most nodes
// a walk takes) and the walk_* hooks by which it shares a budget out; node_value (slope_*.wgsl)
// gives f, and df/dz where needed. (A plain first evaluation at the root, which certifies most
// chords, cost more on lavapipe than it saved: the loop then holds two evaluations of the
// scene. The pixel's first test is the open sphere, pipes_fixed.wgsl.) The walk ends when it
// climbs back to depth 0. One node is one step of the pixel's loop over its pipes (walk_node,
// pipes_fixed.wgsl). CPU twin: `pipe_models::subdivide`.

// Where a walk is: the node (d, i) it evaluates next, how many it has evaluated, and how far
// from -h it is certified free: the union of the free balls [m - f, m + f] met so far that reach
// back to it.
struct Walk {
    d: u32,
    i: u32,
    node: u32,
    free_to: f32,
}

fn walk_new(h: f32) -> Walk {
    walk_start();
    return Walk(0u, 0u, 0u, -h);
}

// Evaluates the walk's next node of the chord [-h, h] from q along a and hands what it resolves
// to the chord; whether the walk is over (back at the root, the chord done, or PIPE_NODES
// evaluated).
fn walk_node(q: vec3<f32>, a: vec3<f32>, h: f32, w: ptr<function, Walk>, c: ptr<function, Chord>) -> bool {
    let d = (*w).d;
    let i = (*w).i;
    let scale = 1.0 / f32(1u << d);
    let lo = -h + 2.0 * h * (f32(i) * scale);
    let hi = -h + 2.0 * h * (f32(i + 1u) * scale);
    let m = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let leaf = node_is_leaf(d, half, (*w).node);
    let fg = node_value(q + a * m, a, leaf);
    (*w).node += 1u;
    if fg.x > 0.0 && m - fg.x <= (*w).free_to {
        (*w).free_to = max((*w).free_to, m + fg.x);
    }
    let certified = abs(fg.x) >= half;
    if !certified && !leaf {
        (*w).d = d + 1u;
        (*w).i = 2u * i;
        walk_descend(d + 1u, (*w).node);
        return (*w).node >= PIPE_NODES;
    }
    // A certified node is wholly free or wholly solid; a leaf is free where its linear model, or
    // the free balls met so far, leave it open. One call site for the node's last piece keeps the
    // loop's body short where lanes diverge.
    var piece = vec2<f32>(select(hi, lo, fg.x >= 0.0), hi);
    if !certified {
        piece = leaf_piece(c, lo, hi, linear_piece(fg.x, fg.y, m, lo, hi), min((*w).free_to, hi));
    }
    chord_piece(c, hi, piece.x, piece.y);
    // The next node in walk order: the right sibling, or the nearest ancestor's (climbing while
    // the index is even, as far as the root).
    let next = i + 1u;
    let climb = min(countTrailingZeros(next), d);
    let nd = d - climb;
    (*w).d = nd;
    (*w).i = next >> climb;
    if nd == 0u || (*c).done || (*w).node >= PIPE_NODES {
        return true;
    }
    walk_sibling(nd);
    return false;
}

// A leaf [lo, hi] whose linear model leaves `free` open, where the walk is certified free up to
// `reach` (a ball met earlier, such as the one beside a thin occluder's near face, which the
// leaf's centre beyond its far face cannot see): open on the union of the two. Hands the chord
// any piece before the leaf's last, and returns the last's free part, which ends at hi.
// CPU twin: `pipe_models::leaf_piece`.
fn leaf_piece(c: ptr<function, Chord>, lo: f32, hi: f32, free: vec2<f32>, reach: f32) -> vec2<f32> {
    if reach <= lo {
        return free;
    }
    if free.y <= free.x || free.x <= reach {
        return vec2<f32>(lo, select(max(free.y, reach), reach, free.y <= free.x));
    }
    chord_piece(c, free.x, lo, reach);
    return free;
}
