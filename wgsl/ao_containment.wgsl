// The containment test (Eq. 5). CPU twin: `src/cpu/ao_containment.rs`.
// Needs: map(p), disk_point and containment_radius (samples_*.wgsl).

fn ao_containment(x: vec3<f32>, normal: vec3<f32>, jitter: Jitter) -> f32 {
    let frame = tangent_frame(normal);
    let n = params.samples;
    var free = 0u;
    for (var i = 0u; i < n; i++) {
        let d = disk_point(i, jitter);
        let pz = sqrt(max(1.0 - d.x * d.x - d.y * d.y, 0.0));
        let p = x + (frame[0] * d.x + frame[1] * d.y + normal * pz) * containment_radius(i, jitter);
        if map(p) >= 0.0 {
            free += 1u;
        }
    }
    return f32(free) / f32(max(n, 1u));
}
