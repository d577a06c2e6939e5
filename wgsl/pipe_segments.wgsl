// PIPE_SEGMENTS equal segments (a constant codegen emits), each decided by its own Taylor step
// at its centre. CPU twin: `pipe_models::pipe_segments`.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    let length = 2.0 * h / f32(PIPE_SEGMENTS);
    var lo = -h;
    for (var j = 0u; j < PIPE_SEGMENTS; j++) {
        let hi = select(lo + length, h, j + 1u == PIPE_SEGMENTS);
        let m = 0.5 * (lo + hi);
        let fg = value_and_slope(q + a * m, a);
        let part = linear_piece(fg.x, fg.y, m, lo, hi);
        chord_piece(c, hi, part.x, part.y);
        if (*c).done {
            return;
        }
        lo = hi;
    }
}
