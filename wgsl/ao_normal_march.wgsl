// Inigo Quilez's normal-march AO (the Shadertoy standard), scaled so that the last tap is at R.
// CPU twin: `src/cpu/ao_normal_march.rs`, where the constants are explained. Needs: map(p).

fn ao_normal_march(x: vec3<f32>, normal: vec3<f32>) -> f32 {
    let unit = params.radius / 0.13;
    var occ = 0.0;
    var weight = 1.0;
    for (var i = 0u; i < 5u; i++) {
        let h = 0.01 + 0.12 * f32(i) / 4.0;
        let d = map(x + normal * (h * unit)) / unit;
        occ += (h - d) * weight;
        weight *= 0.95;
        if occ > 0.35 {
            break;
        }
    }
    return clamp(1.0 - 3.0 * occ, 0.0, 1.0);
}
