// The Taylor crossing refined by NEWTON_STEPS Newton steps (a constant codegen emits), each
// moving to z - f(q + z a) / (df/dz there). Refinement starts only from a slope of at least
// params.newton_min_slope; a step meeting a flatter one, or leaving the finite numbers, stops at the
// last good z. CPU twin: `pipe_models::pipe_newton`.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    let fg = value_and_slope(q, a);
    let g = fg.y;
    var part = vec2<f32>(0.0);
    if abs(g) < params.newton_min_slope {
        part = pipe_free_interval(fg.x, g, h);
    } else {
        var z = -fg.x / g;
        for (var i = 0u; i < NEWTON_STEPS; i++) {
            let step = value_and_slope(q + a * z, a);
            let next = z - step.x / step.y;
            // next == next rejects NaN; the bound rejects infinity (WGSL has no isinf).
            if abs(step.y) < params.newton_min_slope || next != next || abs(next) > 3.0e38 {
                break;
            }
            z = next;
        }
        part = interval_beyond(z, g, h);
    }
    chord_piece(c, h, part.x, part.y);
}
