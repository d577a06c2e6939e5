// The surface projection where the field is a bound by construction (a displaced surface, a
// height field): Newton steps f / |grad f| along the normal where the gradient is short, |grad f|
// no smaller than the bound's floor params.size.z, else f; once a step crosses the surface,
// regula falsi between the last points on either side. CPU twin: `raymarch::surface_point`
// with `projection_slope`; BOUND_SLOPE and BOUND_PROJECTION_STEPS are contract::policy's.

fn project_to_surface(p: vec3<f32>, n: vec3<f32>, len: f32) -> vec3<f32> {
    var slope = 1.0;
    if len > 0.0 && len < BOUND_SLOPE {
        slope = max(len, params.size.z);
    }
    let f0 = map(p);
    if slope == 1.0 {
        return p - n * f0;
    }
    var same = vec2<f32>(0.0, f0);
    var other = vec2<f32>(0.0, 0.0);
    var crossed = false;
    var s = f0 / slope;
    for (var i = 0u; i < BOUND_PROJECTION_STEPS; i++) {
        let fs = map(p - n * s);
        if (fs < 0.0) == (same.y < 0.0) {
            same = vec2<f32>(s, fs);
        } else {
            other = vec2<f32>(s, fs);
            crossed = true;
        }
        if crossed {
            s = same.x + (other.x - same.x) * same.y / (same.y - other.y);
        } else {
            s = s + fs / slope;
        }
    }
    return p - n * s;
}
