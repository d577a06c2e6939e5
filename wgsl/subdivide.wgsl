// Certified subdivision in walk order from the root: node (depth d, index i) is the segment
// [-h + 2h i / 2^d, -h + 2h (i + 1) / 2^d]. A node whose centre is at least half its length from
// every surface (|f| >= L/2, f 1-Lipschitz) is wholly free or wholly solid; any other node is
// halved until it is a leaf (node_is_leaf), where a Taylor step at its centre decides. The model's
// file (pipe_certified.wgsl, pipe_refined.wgsl) gives node_is_leaf, PIPE_NODES (the most nodes
// a walk takes) and the walk_* hooks by which it shares a budget out; node_value (slope_*.wgsl)
// gives f, and df/dz where needed. (A plain first evaluation at the root, which certifies most
// chords, cost more on lavapipe than it saved: the loop then holds two evaluations of the
// scene. The pixel's first test is the open sphere, pipes_fixed.wgsl.) The walk ends when it climbs back to depth 0.
// CPU twin: `pipe_models::subdivide`.
fn subdivide(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    var d = 0u;
    var i = 0u;
    walk_start();
    // The walk is certified free from -h up to free_to: the union of the free balls
    // [m - f, m + f] met so far that reach back to it.
    var free_to = -h;
    // One evaluation a node: `node` counts those taken.
    for (var node = 0u; node < PIPE_NODES; node++) {
        let scale = 1.0 / f32(1u << d);
        let lo = -h + 2.0 * h * (f32(i) * scale);
        let hi = -h + 2.0 * h * (f32(i + 1u) * scale);
        let m = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo);
        let p = q + a * m;
        let leaf = node_is_leaf(d, half, node);
        let fg = node_value(p, a, leaf);
        if fg.x > 0.0 && m - fg.x <= free_to {
            free_to = max(free_to, m + fg.x);
        }
        if abs(fg.x) >= half {
            chord_piece(c, hi, select(hi, lo, fg.x >= 0.0), hi);
        } else if leaf {
            leaf_piece(c, lo, hi, linear_piece(fg.x, fg.y, m, lo, hi), min(free_to, hi));
        } else {
            d += 1u;
            i *= 2u;
            walk_descend(d, node + 1u);
            continue;
        }
        // The next node in walk order: the right sibling, or the nearest ancestor's.
        i += 1u;
        while d > 0u && (i & 1u) == 0u {
            d -= 1u;
            i >>= 1u;
        }
        if d == 0u || (*c).done {
            return;
        }
        walk_sibling(d);
    }
}

// A leaf [lo, hi] whose linear model leaves `free` open, where the walk is certified free up to
// `reach` (a ball met earlier, such as the one beside a thin occluder's near face, which the
// leaf's centre beyond its far face cannot see): open on the union of the two.
// CPU twin: `pipe_models::leaf_piece`.
fn leaf_piece(c: ptr<function, Chord>, lo: f32, hi: f32, free: vec2<f32>, reach: f32) {
    if reach <= lo {
        chord_piece(c, hi, free.x, free.y);
    } else if free.y <= free.x || free.x <= reach {
        chord_piece(c, hi, lo, select(max(free.y, reach), reach, free.y <= free.x));
    } else {
        chord_piece(c, free.x, lo, reach);
        chord_piece(c, hi, free.x, free.y);
    }
}
