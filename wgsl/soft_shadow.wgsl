// Soft shadows from a sun of angular radius θ (`sun.angle`): iq's penumbra from the closest
// approach along the shadow ray. CPU twins: `raymarch::sun_penumbra`, `raymarch::disk_visible`.
// Needs: map (generated), params, SHADOW_CLEAR_STEPS (contract::codes), PI (shade.wgsl).

// The share of a disk that a straight edge at r radii from its centre leaves visible.
fn disk_visible(r: f32) -> f32 {
    let c = clamp(r, -1.0, 1.0);
    return 0.5 + (c * sqrt(1.0 - c * c) + asin(c)) / PI;
}

// The share of the sun's disk visible from x along to_sun, tan_radius = tan θ. The origin
// clears the surface as sun_visibility's does; r = min d / (t tan θ) is the closest approach in
// disk radii, negative inside an occluder, which the ray steps through by |d| and by at least
// a quarter of the penumbra's width, until r reaches -1 or the march ends.
fn sun_penumbra(x: vec3<f32>, n: vec3<f32>, to_sun: vec3<f32>, tan_radius: f32) -> f32 {
    let offset = 4.0 * params.march.y;
    var origin = x + n * offset;
    var t = 0.0;
    var cleared = 0u;
    var r = 1.0;
    for (var i = 0u; i < params.shadow_steps + SHADOW_CLEAR_STEPS; i++) {
        let d = map(origin + to_sun * t);
        if t == 0.0 && d < 0.5 * offset && cleared < SHADOW_CLEAR_STEPS {
            origin += n * offset;
            cleared += 1u;
            continue;
        }
        if t > 0.0 {
            r = min(r, d / (tan_radius * t));
        }
        if r <= -1.0 {
            break;
        }
        t += max(abs(d), max(params.march.y, 0.25 * tan_radius * t));
        if t > params.march.x || i + 1u - cleared >= params.shadow_steps {
            break;
        }
    }
    return disk_visible(r);
}
