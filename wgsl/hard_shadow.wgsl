// The hard shadow of a sun without an angle; codegen includes it only for such a sun.
// Needs: map (generated), params, ray_reach (raymarch.wgsl), SHADOW_CLEAR_STEPS (contract::codes).

// 1 if the sun is visible from x along to_sun, else 0. The origin moves out along n, 4 eps at
// a time (at most SHADOW_CLEAR_STEPS), until the field reads 2 eps: on a bound it reads less
// than the offset, and a ray started there would stop on the surface it leaves. The march
// takes at most params.shadow_steps steps (StepPolicy::shadow_steps). CPU twin:
// `raymarch::sun_visibility`.
fn sun_visibility(x: vec3<f32>, n: vec3<f32>, to_sun: vec3<f32>) -> f32 {
    let offset = 4.0 * params.march.y;
    var origin = x + n * offset;
    var t = 0.0;
    var cleared = 0u;
    // The reach from x, longer by the clearing's most (CPU twin: sun_visibility).
    let t_far = ray_reach(x, to_sun) + f32(SHADOW_CLEAR_STEPS) * offset;
    // One loop, one call of map: inlined twice more, it slowed every pipeline's compilation.
    for (var i = 0u; i < params.shadow_steps + SHADOW_CLEAR_STEPS; i++) {
        let d = map(origin + to_sun * t);
        if t == 0.0 && d < 0.5 * offset && cleared < SHADOW_CLEAR_STEPS {
            origin += n * offset;
            cleared += 1u;
            continue;
        }
        if d < params.march.y {
            return 0.0;
        }
        t += d;
        // At most shadow_steps steps of the march itself.
        if t > t_far || i + 1u - cleared >= params.shadow_steps {
            break;
        }
    }
    return 1.0;
}
