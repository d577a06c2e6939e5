// The paper's pipe model (Eq. 7): one Taylor step at the chord's centre decides the whole chord.
// CPU twin: `pipe_models::pipe_taylor`.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    let fg = value_and_slope(q, a);
    let part = pipe_free_interval(fg.x, fg.y, h);
    chord_piece(c, h, part.x, part.y);
}
