// The paper's z-buffer VAO (Section 3.2): pipes along the view ray, z* from the depth buffer.
// CPU twin: `src/cpu/ao_zbuffer.rs`. Needs: the `samples` buffer (ao_pass.wgsl),
// stored_depth / view_depth (depth_buffer.wgsl), free_length_beyond / pipe_openness (pipes.wgsl).

fn ao_zbuffer(x: vec3<f32>, normal: vec3<f32>, view: vec3<f32>, jitter: Jitter) -> f32 {
    let r = 0.5 * params.radius;
    let tangent_sphere_centre = x + normal * r;
    let frame = tangent_frame(view);
    // How fast view depth grows along the pipe; at least the cosine at the image corner.
    let rate = max(dot(view, params.camera_forward.xyz), 1e-3);
    var free = 0.0;
    var chords = 0.0;
    let n = params.samples;
    for (var i = 0u; i < n; i++) {
        let pipe = pipe_at(i, jitter, tangent_sphere_centre, frame, r);
        let q = pipe.q;
        let h = pipe.h;
        let z_star = (stored_depth(q) - view_depth(q)) / rate;
        // Free in front of the stored surface: the case g < 0 of the implicit estimator.
        free += free_length_beyond(z_star, -1.0, h);
        chords += 2.0 * h;
    }
    return pipe_openness(free, chords, n);
}
