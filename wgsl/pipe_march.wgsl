// Sphere tracing from the chord's tangent-plane end with at most PIPE_MARCH evaluations (a
// constant codegen emits): each step is |f|, but at least 2h / (PIPE_MARCH - 1), so that the
// budget reaches the far end. Between samples of opposite sign the crossing is the secant's
// root; samples of one sign are taken to enclose no surface. CPU twin: `pipe_models::pipe_march`.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    let min_step = 2.0 * h / f32(PIPE_MARCH - 1u);
    var t = -h;
    var ft = map_implicit(q + a * t);
    for (var k = 1u; k < PIPE_MARCH; k++) {
        if t >= h {
            return;
        }
        let t1 = min(t + max(abs(ft), min_step), h);
        let f1 = map_implicit(q + a * t1);
        let open_before = ft >= 0.0;
        if open_before == (f1 >= 0.0) {
            chord_piece(c, t1, select(t1, t, open_before), t1);
        } else {
            let root = t + (t1 - t) * (ft / (ft - f1));
            if open_before {
                chord_piece(c, t1, t, root);
            } else {
                chord_piece(c, t1, root, t1);
            }
        }
        if (*c).done {
            return;
        }
        t = t1;
        ft = f1;
    }
}
