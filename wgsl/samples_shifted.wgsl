// The pixel's samples under the per-pixel pattern: each stratified coordinate (a disk point's
// share of the area, a radius's xi, the kernel's height) moved by the jitter's
// Cranley-Patterson shift, mod 1, and each point turned about the axis. One point a stratum
// still, and over the shifts each covers its stratum's range. CPU twin:
// `cpu::decorrelate::PixelSamples` and `ray_point`.

// A disk point: its direction at the radius of its shifted share of the disk's area.
fn disk_point(i: u32, j: Jitter) -> vec2<f32> {
    let s = samples[i];
    return turn(s.direction, j.rotation) * sqrt(fract(s.area + j.shift.x));
}

// r = mu^-1(xi) in f32 (params.membership_kind names the membership). CPU twin:
// `cpu::decorrelate::membership_inverse`.
fn membership_inverse(xi: f32) -> f32 {
    let radius = params.radius;
    switch params.membership_kind {
        case MEMBERSHIP_STEP: { return radius; }
        case MEMBERSHIP_LINEAR: { return radius * xi; }
        case MEMBERSHIP_SQRT: { return radius * xi * xi; }
        case MEMBERSHIP_EXPONENTIAL: { return -log(1.0 - xi) / params.tau; }
        default: { return radius * pow(xi, 1.0 / 3.0); }
    }
}

fn containment_radius(i: u32, j: Jitter) -> f32 {
    return membership_inverse(fract(samples[i].xi + j.shift.y));
}

// Crytek's kernel point: its azimuth at the shifted height of its band and the cube root of its
// shifted xi.
fn ball_point(i: u32, j: Jitter) -> vec3<f32> {
    let s = samples[i];
    let z = 1.0 - 2.0 * fract(s.ball_height + j.shift.x);
    let ring = sqrt(max(1.0 - z * z, 0.0));
    let r = pow(fract(s.xi + j.shift.y), 1.0 / 3.0);
    return vec3<f32>(turn(s.ball_direction, j.rotation) * ring, z) * r;
}

// Ray i of the Fibonacci disk (ray_dirs: xy the point, zw its direction), at its shifted ring.
fn ray_point(i: u32, j: Jitter) -> vec2<f32> {
    let area = fract((f32(i) + 0.5) / f32(params.rays) + j.shift.x);
    return turn(ray_dirs[i].zw, j.rotation) * sqrt(area);
}
