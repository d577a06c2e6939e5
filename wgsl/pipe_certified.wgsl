// Certified subdivision down to depth PIPE_DEPTH (a constant codegen emits), in walk order: node
// (depth d, index i) is the segment [-h + 2h i / 2^d, -h + 2h (i + 1) / 2^d]. A node whose centre
// is at least half its length from every surface (|f| >= L/2, f 1-Lipschitz) is wholly free or
// wholly solid; any other node is halved, and at depth PIPE_DEPTH a Taylor step at its centre
// decides. CPU twin: `pipe_models::pipe_certified`.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    var d = 0u;
    var i = 0u;
    // 2^(PIPE_DEPTH + 1) - 1 nodes at most.
    for (var node = 0u; node < (2u << PIPE_DEPTH); node++) {
        let scale = 1.0 / f32(1u << d);
        let lo = -h + 2.0 * h * (f32(i) * scale);
        let hi = -h + 2.0 * h * (f32(i + 1u) * scale);
        let m = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo);
        let p = q + a * m;
        let leaf = d == PIPE_DEPTH;
        var fg = vec2<f32>(0.0);
        if leaf {
            fg = value_and_slope(p, a);
        } else {
            fg = vec2<f32>(map_implicit(p), 0.0);
        }
        if abs(fg.x) >= half {
            chord_piece(c, hi, select(hi, lo, fg.x >= 0.0), hi);
        } else if leaf {
            let part = linear_piece(fg.x, fg.y, m, lo, hi);
            chord_piece(c, hi, part.x, part.y);
        } else {
            d += 1u;
            i *= 2u;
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
    }
}
