// Crytek's screen-space AO (Mittring 2007), a baseline. CPU twin: `src/cpu/ao_crytek.rs`.
// Needs: the `samples` buffer, whose entries n to 2n - 1 hold the unit-ball kernel
// (ao_pass.wgsl), and stored_depth / view_depth (depth_buffer.wgsl).

// The fraction of kernel points in the ball of radius R around x, turned by `rotation` about
// the view axis, that the depth buffer does not hide; hidden by less than R counts as occluded
// (Crytek's range check). An open plane gives about 0.5.
fn ao_crytek(x: vec3<f32>, view: vec3<f32>, rotation: vec2<f32>) -> f32 {
    let radius = params.ao.x;
    let frame = tangent_frame(view);
    let n = params.counts.y;
    var occluded = 0u;
    for (var i = 0u; i < n; i++) {
        let k = samples[n + i].xyz;
        let rx = rotation.x * k.x - rotation.y * k.y;
        let ry = rotation.y * k.x + rotation.x * k.y;
        let p = x + (frame[0] * rx + frame[1] * ry + view * k.z) * radius;
        let behind = view_depth(p) - stored_depth(p);
        if behind > 0.0 && behind < radius {
            occluded += 1u;
        }
    }
    return 1.0 - f32(occluded) / f32(max(n, 1u));
}
