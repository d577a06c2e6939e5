// Certified subdivision of the whole chord (subdivide.wgsl from the root node).
// CPU twin: `pipe_models::pipe_free`, PipeModel::Certified.
fn pipe_free(q: vec3<f32>, a: vec3<f32>, h: f32, c: ptr<function, Chord>) {
    subdivide(q, a, h, 0u, 0u, c);
}
