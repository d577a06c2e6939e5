//! Classical AO and obscurances by ray tracing (Eq. 2), in f64: the reference for the
//! containment test with the same membership.

use glam::DVec3;

use crate::contract::Membership;
use crate::cpu::decorrelate::PixelRays;
use crate::numeric::tangent_frame;

/// Steps of one sphere-traced ray before it gives up.
const MAX_STEPS: usize = 512;

/// O(x) = (1/π) ∫ μ(d(ω)) cos θ dω (Eq. 2), estimated with `rays` cosine-distributed
/// directions: area-stratified points of a Fibonacci spiral on the disk (turned and shifted as
/// the pixel takes them, `cpu::decorrelate::PixelRays`) lifted to the
/// hemisphere. Each ray is sphere-traced from `x` up to μ's cut-off distance; μ(∞) = 1.
pub fn ao_raytraced(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    membership: Membership,
    rays: &PixelRays,
) -> f64 {
    let (t, b) = tangent_frame(normal);
    let max_t = membership.max_distance(radius);
    // The ray leaves from just above the surface, so that it does not hit the surface it starts
    // on; hits count once closer than half that offset.
    let offset = 1e-4 * radius;
    let origin = x + normal * offset;
    let hit_eps = hit_epsilon(f(origin), offset);
    let mut sum = 0.0;
    for i in 0..rays.count as usize {
        let [dx, dy] = rays.point(i);
        let dz = (1.0 - dx * dx - dy * dy).max(0.0).sqrt();
        let dir = t * dx + b * dy + normal * dz;
        sum += membership.mu(first_hit(f, origin, dir, max_t, hit_eps), radius);
    }
    sum / rays.count as f64
}

/// Distance to the first hit along the ray, or infinity if there is none before `max_t`.
/// Half the offset; where the field at the ray origin is clearly below the offset (a bound
/// whose gradient is short, such as a displaced surface's), half the field there, so that the
/// start is not taken for a hit. GPU twin: the same rule in `wgsl/ao_raytraced.wgsl`.
pub fn hit_epsilon<S: crate::sdf::Scalar>(f_origin: S, offset: S) -> S {
    let half = S::lit(0.5);
    if f_origin > S::lit(0.0) && f_origin < S::lit(0.9) * offset {
        half * f_origin
    } else {
        half * offset
    }
}

fn first_hit(f: &impl Fn(DVec3) -> f64, o: DVec3, dir: DVec3, max_t: f64, eps: f64) -> f64 {
    let mut t = 0.0;
    for _ in 0..MAX_STEPS {
        let d = f(o + dir * t);
        if d < eps {
            return t;
        }
        t += d;
        if t >= max_t {
            return f64::INFINITY;
        }
    }
    t
}
