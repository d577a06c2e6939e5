// The containment test (Eq. 5). CPU twin: `src/cpu/ao_containment.rs`.
// Needs: map(p), the `samples` buffer (xy: disk point, z: r_i = inverse membership of xi_i).

fn ao_containment(x: vec3<f32>, normal: vec3<f32>, rotation: vec2<f32>) -> f32 {
    let frame = tangent_frame(normal);
    let n = params.counts.y;
    var free = 0u;
    for (var i = 0u; i < n; i++) {
        let s = samples[i];
        let px = rotation.x * s.x - rotation.y * s.y;
        let py = rotation.y * s.x + rotation.x * s.y;
        let pz = sqrt(max(1.0 - px * px - py * py, 0.0));
        let p = x + (frame[0] * px + frame[1] * py + normal * pz) * s.z;
        if map(p) >= 0.0 {
            free += 1u;
        }
    }
    return f32(free) / f32(max(n, 1u));
}
