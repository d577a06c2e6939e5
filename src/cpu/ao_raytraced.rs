//! Classical AO and obscurances by ray tracing (Eq. 2), in f64: the reference for the
//! containment test with the same membership.

use glam::DVec3;

use crate::contract::Membership;
use crate::cpu::decorrelate::PixelRays;
use crate::cpu::packets::{PacketField, drive, lane_by_lane};
use crate::numeric::tangent_frame;

/// Steps of one sphere-traced ray before it gives up.
const MAX_STEPS: usize = 512;

/// O(x) = (1/π) ∫ μ(d(ω)) cos θ dω (Eq. 2), estimated with `rays` cosine-distributed
/// directions: area-stratified points of a Fibonacci spiral on the disk (turned and shifted as
/// the pixel takes them, `cpu::decorrelate::PixelRays`) lifted to the
/// hemisphere. Each ray is sphere-traced from `x` up to μ's cut-off distance; μ(∞) = 1. The
/// rays march a packet at a time on `f`, lane by lane; [`ao_raytraced_lanes`] takes a field
/// that evaluates the packet at once.
pub fn ao_raytraced(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    membership: Membership,
    rays: &PixelRays,
) -> f64 {
    ao_raytraced_lanes(f, &lane_by_lane(f), x, normal, radius, membership, rays).0
}

/// The lanes of the rays' f64 packets, as the exact reference's (`cpu::ao_exact::LANES`).
pub const LANES: usize = crate::cpu::ao_exact::LANES;

/// [`ao_raytraced`] with the rays on the packet field `field` (`cpu::packets::drive`) and the
/// origin's field from `f`: each ray bitwise the scalar march, summed in the same order; with
/// the evaluations taken.
pub fn ao_raytraced_lanes(
    f: &impl Fn(DVec3) -> f64,
    field: &impl PacketField<DVec3, LANES>,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    membership: Membership,
    rays: &PixelRays,
) -> (f64, u64) {
    let (t, b) = tangent_frame(normal);
    let max_t = membership.max_distance(radius);
    // The ray leaves from just above the surface, so that it does not hit the surface it starts
    // on; hits count once closer than half that offset.
    let offset = origin_offset(radius);
    let origin = x + normal * offset;
    let hit_eps = hit_epsilon(f(origin), offset);
    let marches = (0..rays.count as usize).map(|i| {
        let [dx, dy] = rays.point(i);
        let dz = (1.0 - dx * dx - dy * dy).max(0.0).sqrt();
        let dir = t * dx + b * dy + normal * dz;
        HitMarch::new(origin, dir, max_t, hit_eps)
    });
    let mut hits = vec![0.0; rays.count as usize];
    let evaluations = drive(
        field,
        marches,
        HitMarch::point,
        HitMarch::advance,
        |i, t| hits[i] = t,
    );
    let mut sum = 0.0;
    for t in hits {
        sum += membership.mu(t, radius);
    }
    (sum / rays.count as f64, evaluations + 1)
}

/// The margin of the rays' reach: a ray of [`ao_raytraced`] evaluates within `max_t` and
/// this offset of x (`Fields::within`).
pub fn origin_offset(radius: f64) -> f64 {
    1e-4 * radius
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

/// A ray's sphere trace to its first hit as a state machine (`cpu::packets`): a hit within
/// `eps` gives its distance, a ray past `max_t` infinity, and one out of steps where it is.
#[derive(Clone, Copy, Debug)]
struct HitMarch {
    origin: DVec3,
    dir: DVec3,
    max_t: f64,
    eps: f64,
    t: f64,
    steps: usize,
}

impl HitMarch {
    fn new(origin: DVec3, dir: DVec3, max_t: f64, eps: f64) -> Self {
        Self {
            origin,
            dir,
            max_t,
            eps,
            t: 0.0,
            steps: 0,
        }
    }

    fn point(&self) -> DVec3 {
        self.origin + self.dir * self.t
    }

    fn advance(&mut self, d: f64) -> Option<f64> {
        if d < self.eps {
            return Some(self.t);
        }
        self.t += d;
        if self.t >= self.max_t {
            return Some(f64::INFINITY);
        }
        self.steps += 1;
        (self.steps == MAX_STEPS).then_some(self.t)
    }
}
