//! The CPU's marches on packets of [`LANES`] points: one walk of the scene's IR evaluates the
//! field at a point of each of `LANES` marches (`crate::lanes`).
//!
//! A march is a state machine ([`raymarch::RayMarch`], [`raymarch::ShadowMarch`], the exact
//! reference's `ChordMarch`) that names the point it needs next and takes the field there. The
//! scalar functions feed one march a point at a time; [`drive`] feeds a packet of them, and a
//! lane whose march ends takes the next march of the queue at once, so that the packets stay
//! full whatever the marches' lengths. Each march sees the same values in the same order either
//! way, so the results are bitwise the scalar ones (tests below, and the CPU goldens).

use glam::Vec3;

use crate::contract::StepPolicy;
use crate::cpu::raymarch::{self, RayMarch, ShadowMarch};
use crate::lanes::{Lanes, LanesVec};
use crate::numeric::{Scalar, Vector};
use crate::sdf::Program;

/// The points of a packet: 8, an AVX2 register of f32 (two SSE ones), as lavapipe's lanes.
pub const LANES: usize = 8;

/// A packet of f32 points, and of their fields.
pub type Points = LanesVec<f32, LANES>;
pub type Values = Lanes<f32, LANES>;

/// Runs every march of `marches` to its end on the packet field `f`: `point` names the point a
/// march needs, `advance` gives it the field there and returns `Some` once it has ended, and
/// `done(k, out)` takes march k's result. Lanes without a march (at the queue's end) evaluate a
/// live lane's point again, so that every value `f` sees is one a march asked for.
pub fn drive<S: Scalar, V: Vector<S = S>, M, O, const N: usize>(
    f: &impl Fn(LanesVec<S, N>) -> Lanes<S, N>,
    marches: impl IntoIterator<Item = M>,
    point: impl Fn(&M) -> V,
    mut advance: impl FnMut(&mut M, S) -> Option<O>,
    mut done: impl FnMut(usize, O),
) {
    let mut queue = marches.into_iter().enumerate();
    let mut slots: [Option<(usize, M)>; N] = std::array::from_fn(|_| None);
    loop {
        for slot in slots.iter_mut().filter(|s| s.is_none()) {
            *slot = queue.next();
        }
        let Some(spare) = slots.iter().flatten().map(|(_, m)| point(m)).next() else {
            return;
        };
        let points: [V; N] = std::array::from_fn(|i| match &slots[i] {
            Some((_, m)) => point(m),
            None => spare,
        });
        let values = f(LanesVec::gather(&points));
        for (slot, &d) in slots.iter_mut().zip(&values.0) {
            if let Some((k, m)) = slot
                && let Some(out) = advance(m, d)
            {
                done(*k, out);
                *slot = None;
            }
        }
    }
}

/// The first hit's distance of each ray `(origin, dir)`, as [`raymarch::raymarch`] finds it.
pub fn raymarch(program: &Program, rays: &[(Vec3, Vec3)], policy: &StepPolicy) -> Vec<Option<f32>> {
    let mut hits = vec![None; rays.len()];
    drive(
        &|p: Points| program.distance(p),
        rays.iter().map(|&(o, dir)| RayMarch::new(o, dir, policy)),
        RayMarch::point,
        |m, d| m.advance(d, policy),
        |k, hit| hits[k] = hit,
    );
    hits
}

/// Each hit `(p, dir)`'s surface point and normal, as [`raymarch::surface_point`] finds them:
/// the four taps of the gradient and the field at p on packets, a bound's projection steps one
/// point at a time.
pub fn surface_points(
    program: &Program,
    hits: &[(Vec3, Vec3)],
    policy: &StepPolicy,
) -> Vec<(Vec3, Vec3)> {
    let field = |p: Vec3| program.distance(p);
    let packet = |p: Points| program.distance(p);
    let h = Values::splat(policy.normal_step);
    let mut out = Vec::with_capacity(hits.len());
    for chunk in hits.chunks(LANES) {
        let ps: [Vec3; LANES] = std::array::from_fn(|i| chunk.get(i).unwrap_or(&chunk[0]).0);
        let p = Points::gather(&ps);
        let g = crate::sdf::tetrahedral_gradient(packet, p, h);
        let f0 = packet(p);
        for (i, &(p, dir)) in chunk.iter().enumerate() {
            let g = g.lane::<Vec3>(i);
            out.push(raymarch::project_to_surface(
                &field, p, dir, g, f0.0[i], policy,
            ));
        }
    }
    out
}

/// The sun's light at each surface point `(x, n)`, as [`raymarch::sun_light`] finds it.
pub fn sun_light(
    program: &Program,
    points: &[(Vec3, Vec3)],
    sun: &crate::scene::Sun,
    policy: &StepPolicy,
) -> Vec<f32> {
    let mut light = vec![0.0; points.len()];
    let marches: Vec<(usize, ShadowMarch)> = points
        .iter()
        .enumerate()
        .filter_map(|(k, &(x, n))| Some((k, ShadowMarch::toward(x, n, sun, policy)?)))
        .collect();
    drive(
        &|p: Points| program.distance(p),
        marches.iter().copied(),
        |(_, m)| m.point(),
        |(_, m), d| m.advance(d, policy),
        |k, share| light[marches[k].0] = share,
    );
    light
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene of every primitive, CSG with and without blending, repetition, round and shell
    /// modifiers, scale, rotation and a height field: the packet's field is bitwise the scalar
    /// one at every point, in f32 and f64.
    pub(crate) const EVERY_SHAPE: &str = r#"
[camera]
position = [0.3, 1.4, 4.0]
look_at = [0.0, 0.4, 0.0]

[lighting]
sun = { direction = [0.5, 0.7, 0.3], angle = 3.0 }

[[object]]
type = "heightfield"
size = [6.0, 6.0]
height = 0.2
translate = [0.0, -0.3, 0.0]
noise = { octaves = 2, frequency = 2.0, seed = 1, resolution = 17 }

[[object]]
type = "difference"
k = 0.05
translate = [-0.8, 0.5, 0.0]
rotate = [10.0, 30.0, 0.0]
children = [
  { type = "round_box", half_extents = [0.4, 0.4, 0.4], radius = 0.05 },
  { type = "cylinder", radius = 0.2, height = 1.0, rotate = [90.0, 0.0, 0.0] },
]

[[object]]
type = "union"
k = 0.1
children = [
  { type = "torus", center = [0.8, 0.4, 0.0], major_radius = 0.3, minor_radius = 0.08 },
  { type = "capsule", a = [0.8, 0.0, 0.0], b = [0.8, 0.7, 0.3], radius = 0.06 },
]

[[object]]
type = "intersection"
children = [
  { type = "cone", center = [0.0, 0.5, -0.6], height = 0.8, radius_bottom = 0.3, radius_top = 0.1, shell = 0.02 },
  { type = "box", center = [0.0, 0.4, -0.6], half_extents = [0.5, 0.3, 0.5] },
]

[[object]]
type = "sphere"
radius = 0.1
scale = 1.5
center = [0.0, 0.2, 0.8]
repeat = { period = [0.4, 1.0, 1.0], count = [4, 1, 1] }
"#;

    pub(crate) fn every_shape() -> crate::scene::Scene {
        crate::scene::parse("every_shape.toml", EVERY_SHAPE).expect("the test scene parses")
    }

    #[test]
    fn packets_evaluate_bitwise_as_single_points() {
        let scene = every_shape();
        let program = Program::new(&scene.objects);
        let mut rng = crate::numeric::SplitMix64(11);
        for _ in 0..500 {
            let mut r = || rng.next_f64() * 4.0 - 2.0;
            let ps: [glam::DVec3; LANES] = std::array::from_fn(|_| glam::DVec3::new(r(), r(), r()));
            let wide = program.distance(LanesVec::gather(&ps));
            let narrow = program.distance(LanesVec::gather(&ps.map(|p| p.as_vec3())));
            for (i, p) in ps.iter().enumerate() {
                assert_eq!(wide.0[i].to_bits(), program.distance(*p).to_bits(), "{p}");
                let p = p.as_vec3();
                assert_eq!(narrow.0[i].to_bits(), program.distance(p).to_bits(), "{p}");
            }
        }
    }

    /// The packet passes find bitwise the scalar functions' hits, surface points, normals and
    /// light, over a 40×30 image of the scene (hits on every object, misses, soft shadows).
    #[test]
    fn packet_passes_are_the_scalar_passes() {
        let scene = every_shape();
        let policy = StepPolicy::for_scene(&scene);
        let program = Program::new(&scene.objects);
        let field = |p: Vec3| program.distance(p);
        let rays: Vec<(Vec3, Vec3)> = (0..40 * 30)
            .map(|i| raymarch::camera_ray(&scene.camera, 40, 30, i % 40, i / 40))
            .collect();
        let hits = raymarch(&program, &rays, &policy);
        let mut at = Vec::new();
        for (&(o, dir), hit) in rays.iter().zip(&hits) {
            let want = raymarch::raymarch(&field, o, dir, &policy);
            assert_eq!(hit.map(f32::to_bits), want.map(f32::to_bits), "{dir}");
            if let Some(t) = hit {
                at.push((o + dir * t, dir));
            }
        }
        assert!(at.len() > 600 && at.len() < 1200, "{} hits", at.len());
        let surface = surface_points(&program, &at, &policy);
        for (&(p, dir), &got) in at.iter().zip(&surface) {
            assert_eq!(got, raymarch::surface_point(&field, p, dir, &policy));
        }
        let sun = scene.lighting.sun.as_ref().expect("a sun");
        let light = sun_light(&program, &surface, sun, &policy);
        let mut shaded = 0;
        for (&(x, n), &got) in surface.iter().zip(&light) {
            let want = raymarch::sun_light(&field, x, n, sun, &policy);
            assert_eq!(got.to_bits(), want.to_bits(), "{x} {n}");
            shaded += usize::from(want < 1.0);
        }
        assert!(shaded > 50, "{shaded} points in some shadow");
    }
}
