// The paper's Taylor step where it is consistent or certified, certified subdivision of both
// halves (subdivide.wgsl) where it is not: the centre free, |df/dz| at least ADAPTIVE_MIN_SLOPE
// (a constant codegen emits from `ao::ADAPTIVE_MIN_SLOPE`) and z* = -f/g inside the chord.
// CPU twin: `pipe_models::pipe_adaptive`.

fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    let fg = value_and_slope(q, a);
    let f = fg.x;
    let g = fg.y;
    if abs(f) >= h {
        chord_piece(c, h, select(h, -h, f >= 0.0), h);
    } else if f >= 0.0 && abs(g) >= ADAPTIVE_MIN_SLOPE && f <= h * abs(g) {
        let part = linear_piece(f, g, 0.0, -h, h);
        chord_piece(c, h, part.x, part.y);
    } else {
        subdivide(q, a, h, 1u, 0u, c);
    }
}
