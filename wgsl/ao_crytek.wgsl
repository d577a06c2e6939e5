// Crytek's screen-space AO (Mittring 2007), a baseline. CPU twin: `src/cpu/ao_crytek.rs`.
// Needs: ball_point (samples_*.wgsl), the unit-ball kernel, and stored_depth / view_depth
// (depth_buffer.wgsl).

// The fraction of the pixel's kernel points in the ball of radius R around x (turned about the
// view axis and shifted by its jitter) that the depth buffer does not hide; hidden by less than
// R counts as occluded (Crytek's range check). An open plane gives about 0.5.
fn ao_crytek(x: vec3<f32>, view: vec3<f32>, jitter: Jitter) -> f32 {
    let radius = params.radius;
    let frame = tangent_frame(view);
    let n = params.samples;
    var occluded = 0u;
    for (var i = 0u; i < n; i++) {
        let k = ball_point(i, jitter);
        let p = x + (frame[0] * k.x + frame[1] * k.y + view * k.z) * radius;
        let behind = view_depth(p) - stored_depth(p);
        if behind > 0.0 && behind < radius {
            occluded += 1u;
        }
    }
    return 1.0 - f32(occluded) / f32(max(n, 1u));
}
