// Classical AO and obscurances by ray tracing (Eq. 2), in f32. CPU twin (f64):
// `src/cpu/ao_raytraced.rs`. Needs: map(p), ray_point (samples_*.wgsl: the pixel's rays).

const RAY_MAX_STEPS: u32 = 512u;

fn membership_mu(r: f32) -> f32 {
    let radius = params.radius;
    let kind = params.membership_kind;
    if kind == MEMBERSHIP_EXPONENTIAL {
        return 1.0 - exp(-params.tau * r);
    }
    if r >= radius {
        return 1.0;
    }
    switch kind {
        case MEMBERSHIP_STEP: { return 0.0; }
        case MEMBERSHIP_LINEAR: { return r / radius; }
        case MEMBERSHIP_SQRT: { return sqrt(r / radius); }
        default: { let c = r / radius; return c * c * c; }
    }
}

// Distance to the first hit, or -1 when there is none before max_t.
fn first_hit(o: vec3<f32>, dir: vec3<f32>, max_t: f32, eps: f32) -> f32 {
    var t = 0.0;
    for (var i = 0u; i < RAY_MAX_STEPS; i++) {
        let d = map(o + dir * t);
        if d < eps {
            return t;
        }
        t += d;
        if t >= max_t {
            return -1.0;
        }
    }
    return t;
}

fn ao_raytraced(x: vec3<f32>, normal: vec3<f32>, jitter: Jitter) -> f32 {
    let radius = params.radius;
    let frame = tangent_frame(normal);
    let max_t = params.membership_cutoff;
    let offset = 1e-4 * radius;
    let origin = x + normal * offset;
    // Half the field at the origin where a bound's short gradient keeps it below the offset.
    // CPU twin: `ao_raytraced::hit_epsilon`.
    let f0 = map(origin);
    var eps = 0.5 * offset;
    if f0 > 0.0 && f0 < 0.9 * offset {
        eps = 0.5 * f0;
    }
    let rays = params.rays;
    var sum = 0.0;
    for (var i = 0u; i < rays; i++) {
        let d = ray_point(i, jitter);
        let dz = sqrt(max(1.0 - d.x * d.x - d.y * d.y, 0.0));
        let dir = frame[0] * d.x + frame[1] * d.y + normal * dz;
        let t = first_hit(origin, dir, max_t, eps);
        if t < 0.0 {
            sum += 1.0;
        } else {
            sum += membership_mu(t);
        }
    }
    return sum / f32(rays);
}
