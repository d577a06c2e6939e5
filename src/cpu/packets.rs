//! The CPU's marches on packets of [`LANES`] points: one evaluation of the scene's compiled
//! program ([`Compiled`]) takes the field at a point of each of `LANES` marches
//! (`crate::lanes`).
//!
//! A march is a state machine ([`raymarch::RayMarch`], [`raymarch::ShadowMarch`], the exact
//! reference's `ChordMarch`) that names the point it needs next and takes the field there. The
//! scalar functions feed one march a point at a time; [`drive`] feeds a packet of them, and a
//! lane whose march ends takes the next march of the queue at once, so that the packets stay
//! full whatever the marches' lengths. Each march sees the same values in the same order either
//! way, so the results are bitwise the scalar ones (tests below, and the CPU goldens).

use glam::Vec3;

use crate::contract::StepPolicy;
use crate::cpu::raymarch::{self, RayLanes, RayMarch, ShadowMarch};
use crate::lanes::{Lanes, LanesVec};
use crate::numeric::{Real, Scalar, Vector};
use crate::sdf::{Compiled, Program};

/// The points of a packet: 8, an AVX2 register of f32 (two SSE ones), as lavapipe's lanes.
pub const LANES: usize = 8;

/// A packet of f32 points, and of their fields.
pub type Points = LanesVec<f32, LANES>;
pub type Values = Lanes<f32, LANES>;

/// A field on packets as [`drive`] feeds it: the packet may remember something of each lane's
/// march between the points it asks for.
pub trait PacketField<V: Vector, const N: usize>
where
    V::S: Scalar,
{
    /// What the packet keeps of its lanes' marches.
    type Memory;
    fn memory(&self) -> Self::Memory;
    /// The field at a new march's first point, in lane `lane` alone, where the field would
    /// rather start the lane's memory so; `None`: the point waits for the next packet.
    fn start(&self, lane: usize, point: V, memory: &mut Self::Memory) -> Option<V::S>;
    /// Whether the field takes the marches' first points ahead ([`PacketField::prime`]).
    const PRIMES: bool = false;
    /// The first points of the next `count` marches (the rest of `points` repeat one of them),
    /// before [`PacketField::start`] takes them in this order: a field may evaluate them as a
    /// packet here.
    fn prime(&self, _points: &[V; N], _count: usize, _memory: &mut Self::Memory) {}
    /// The field at each lane's point; the lanes `live` hold a march, and the others repeat a
    /// live lane's point.
    fn eval(&self, points: &[V; N], live: &[bool; N], memory: &mut Self::Memory) -> [V::S; N];
}

/// Any function of a packet, with nothing to remember.
impl<V: Vector, F: ?Sized, const N: usize> PacketField<V, N> for F
where
    V::S: Scalar,
    F: Fn(LanesVec<V::S, N>) -> Lanes<V::S, N>,
{
    type Memory = ();
    fn memory(&self) {}
    fn start(&self, _: usize, _: V, _: &mut ()) -> Option<V::S> {
        None
    }
    fn eval(&self, points: &[V; N], _: &[bool; N], _: &mut ()) -> [V::S; N] {
        self(LanesVec::gather(points)).0
    }
}

/// The packet field of a scalar field: each lane evaluated alone, for a field that is only a
/// closure (a test's, the probe's).
pub fn lane_by_lane<S: Scalar, V: Vector<S = S>, const N: usize>(
    f: &impl Fn(V) -> S,
) -> impl Fn(LanesVec<S, N>) -> Lanes<S, N> + '_ {
    move |p| Lanes(std::array::from_fn(|i| f(p.lane(i))))
}

/// The union of the scene's top-level objects `tops` (indices into `Program::top`), skipping
/// for a packet the objects that cannot be nearest at any of its points: what the segment
/// tracing of Galin et al. (2020) does with local Lipschitz bounds, per object.
///
/// Each object's field is 1-Lipschitz (docs/scene-format.md). The packet remembers, for each
/// lane and object, a lower bound of the object's field (its value where it was last
/// evaluated, less how far the lane's points have moved since) and the union's value at the
/// lane's last point. At the next point, p' at distance s from the last, the nearest object is
/// at most that value + s away; an object whose bound exceeds this in every lane is farther
/// than the nearest in each, and the minimum of the others is bitwise the minimum of all (min
/// returns one of its arguments). Each step's distance has a margin of 1e-5 (1 + |p'|), some
/// 100 times f32's rounding of a field at coordinates of that size. A march's first point
/// evaluates every object in its lane alone ([`PacketField::start`]), so that a lane starting a
/// march does not make its packet evaluate every object. The first points of the next marches
/// are evaluated a packet of them at once ([`PacketField::prime`]); a march that starts where
/// the last one did (a primary ray, at the camera) takes the values found there.
pub struct Union<'a, V: Vector, const N: usize>
where
    V::S: Scalar,
{
    /// The program compiled for one point and for a packet.
    pub point: Compiled<'a, V>,
    pub packet: Compiled<'a, LanesVec<V::S, N>>,
    pub tops: std::borrow::Cow<'a, [usize]>,
}

impl<'a, V: Vector, const N: usize> Union<'a, V, N>
where
    V::S: Scalar,
{
    /// Every top-level object: the scene's field.
    pub fn scene(program: &Program<'a>) -> Self {
        Self {
            point: Compiled::new(program),
            packet: Compiled::new(program),
            tops: (0..program.top.len()).collect(),
        }
    }
}

/// What [`Union`] keeps of a packet's lanes, a packet per quantity.
#[derive(Clone, Debug)]
pub struct Nearness<S, const N: usize> {
    last: LanesVec<S, N>,
    nearest: Lanes<S, N>,
    /// A lower bound of each object's field, per lane.
    bounds: Vec<Lanes<S, N>>,
    /// The last march's first point, bitwise, and each object's field there: the primary rays
    /// of an image all start at the camera.
    first: Option<([u64; 3], Vec<S>)>,
    /// The next marches' first points, bitwise, and each object's field there, per lane.
    primed: Primed<S, N>,
}

/// First points evaluated ahead as a packet ([`PacketField::prime`]), taken in order.
#[derive(Clone, Debug)]
struct Primed<S, const N: usize> {
    bits: [[u64; 3]; N],
    values: Vec<Lanes<S, N>>,
    count: usize,
    next: usize,
}

/// A point's coordinates, bitwise.
fn bits_of<V: Vector>(p: V) -> [u64; 3]
where
    V::S: Scalar,
{
    p.to_dvec3().to_array().map(f64::to_bits)
}

/// The margin a distance moved takes for f32's rounding of the fields at p: 1e-5 (1 + |p|), some
/// 100 times that rounding at coordinates of that size ([`Union`]).
fn rounding_margin<S: Scalar, const N: usize>(p: LanesVec<S, N>) -> Lanes<S, N> {
    Lanes::splat(S::lit(1e-5)) * (Lanes::splat(S::lit(1.0)) + p.length())
}

/// Whether an object's lower bound is above the union's upper value in every live lane, so that
/// it cannot be nearest at any of them; a NaN upper value bounds nothing. Every lane is tested,
/// with no branch per lane.
fn beyond<S: Scalar, const N: usize>(
    bound: Lanes<S, N>,
    upper: Lanes<S, N>,
    live: &[bool; N],
) -> bool {
    let mut far = true;
    for ((&live, b), u) in live.iter().zip(bound.0).zip(upper.0) {
        far &= !live | (b > u);
    }
    far
}

/// A field's value as a lower bound: a NaN bounds nothing.
fn as_bound<S: Scalar>(v: S) -> S {
    if v.is_nan() {
        S::lit(f64::NEG_INFINITY)
    } else {
        v
    }
}

impl<V: Vector, const N: usize> PacketField<V, N> for Union<'_, V, N>
where
    V::S: Scalar,
{
    type Memory = Nearness<V::S, N>;
    const PRIMES: bool = true;

    fn memory(&self) -> Self::Memory {
        Nearness {
            last: LanesVec::lit(glam::DVec3::ZERO),
            nearest: Lanes::splat(V::S::lit(f64::INFINITY)),
            bounds: vec![Lanes::splat(V::S::lit(f64::NEG_INFINITY)); self.tops.len()],
            first: None,
            primed: Primed {
                bits: [[0; 3]; N],
                values: Vec::new(),
                count: 0,
                next: 0,
            },
        }
    }

    fn prime(&self, points: &[V; N], count: usize, memory: &mut Self::Memory) {
        let primed = &mut memory.primed;
        primed.bits = points.map(bits_of);
        (primed.count, primed.next) = (0, 0);
        // Marches that all start at one point take the values there from `first`, found once.
        if primed.bits[..count].iter().all(|&b| b == primed.bits[0]) {
            return;
        }
        primed.count = count;
        let p = LanesVec::gather(points);
        primed.values.clear();
        primed
            .values
            .extend(self.tops.iter().map(|&top| self.packet.top(top, p)));
    }

    fn start(&self, lane: usize, p: V, memory: &mut Self::Memory) -> Option<V::S> {
        Some(self.start_lane(lane, p, memory))
    }

    fn eval(&self, points: &[V; N], live: &[bool; N], memory: &mut Self::Memory) -> [V::S; N] {
        self.eval_lanes(LanesVec::gather(points), live, memory).0
    }
}

impl<V: Vector, const N: usize> Union<'_, V, N>
where
    V::S: Scalar,
{
    /// [`PacketField::start`] of lane `lane` at `p`.
    pub fn start_lane(&self, lane: usize, p: V, memory: &mut Nearness<V::S, N>) -> V::S {
        let bits = bits_of(p);
        let mut d = V::S::lit(f64::INFINITY);
        let primed = &mut memory.primed;
        if primed.next < primed.count && primed.bits[primed.next] == bits {
            for (k, v) in primed.values.iter().enumerate() {
                let v = v.0[primed.next];
                d = d.min(v);
                memory.bounds[k].0[lane] = as_bound(v);
            }
            primed.next += 1;
            memory.last.set_lane(lane, p);
            memory.nearest.0[lane] = d;
            return d;
        }
        let values = match &mut memory.first {
            Some((at, values)) if *at == bits => values,
            first => {
                let values = self
                    .tops
                    .iter()
                    .map(|&top| self.point.top(top, p))
                    .collect();
                &first.insert((bits, values)).1
            }
        };
        for (k, &v) in values.iter().enumerate() {
            d = d.min(v);
            memory.bounds[k].0[lane] = as_bound(v);
        }
        memory.last.set_lane(lane, p);
        memory.nearest.0[lane] = d;
        d
    }

    /// [`PacketField::eval`] of the points of a packet.
    pub fn eval_lanes(
        &self,
        p: LanesVec<V::S, N>,
        live: &[bool; N],
        memory: &mut Nearness<V::S, N>,
    ) -> Lanes<V::S, N> {
        let moved = (p - memory.last).length() + rounding_margin(p);
        let upper = memory.nearest + moved;
        memory.last = p;
        let mut d = Lanes::splat(V::S::lit(f64::INFINITY));
        for (&top, bound) in self.tops.iter().zip(&mut memory.bounds) {
            *bound = *bound - moved;
            if beyond(*bound, upper, live) {
                continue;
            }
            let v = self.packet.top(top, p);
            d = d.min(v);
            for (b, v) in bound.0.iter_mut().zip(v.0) {
                *b = as_bound(v);
            }
        }
        memory.nearest = d;
        d
    }
}

/// Runs every march of `marches` to its end on the packet field `field`: `point` names the
/// point a march needs, `advance` gives it the field there and returns `Some` once it has
/// ended, and `done(k, out)` takes march k's result. Lanes without a march (at the queue's end)
/// evaluate a live lane's point again. Returns the evaluations the marches asked for (those of
/// live lanes).
pub fn drive<V: Vector, F: PacketField<V, N> + ?Sized, M, O, const N: usize>(
    field: &F,
    marches: impl IntoIterator<Item = M>,
    point: impl Fn(&M) -> V,
    mut advance: impl FnMut(&mut M, V::S) -> Option<O>,
    mut done: impl FnMut(usize, O),
) -> u64
where
    V::S: Scalar,
{
    let mut queue = marches.into_iter().enumerate();
    // The next marches, their first points primed together.
    let mut ahead = std::collections::VecDeque::with_capacity(N);
    let mut slots: [Option<(usize, M)>; N] = std::array::from_fn(|_| None);
    let mut memory = field.memory();
    let mut evaluations = 0u64;
    loop {
        for (lane, slot) in slots.iter_mut().enumerate() {
            while slot.is_none() {
                if F::PRIMES && ahead.is_empty() {
                    ahead.extend(queue.by_ref().take(N));
                    let count = ahead.len();
                    if count == 0 {
                        break;
                    }
                    let points: [V; N] = std::array::from_fn(|i| point(&ahead[i.min(count - 1)].1));
                    field.prime(&points, count, &mut memory);
                }
                let next = if F::PRIMES {
                    ahead.pop_front()
                } else {
                    queue.next()
                };
                let Some((k, mut m)) = next else {
                    break;
                };
                if let Some(d) = field.start(lane, point(&m), &mut memory) {
                    evaluations += 1;
                    if let Some(out) = advance(&mut m, d) {
                        done(k, out);
                        continue;
                    }
                }
                *slot = Some((k, m));
            }
        }
        let Some(spare) = slots.iter().flatten().map(|(_, m)| point(m)).next() else {
            return evaluations;
        };
        let live: [bool; N] = std::array::from_fn(|i| slots[i].is_some());
        let points: [V; N] = std::array::from_fn(|i| match &slots[i] {
            Some((_, m)) => point(m),
            None => spare,
        });
        evaluations += live.iter().filter(|&&l| l).count() as u64;
        let values = field.eval(&points, &live, &mut memory);
        for (slot, &d) in slots.iter_mut().zip(&values) {
            if let Some((k, m)) = slot
                && let Some(out) = advance(m, d)
            {
                done(*k, out);
                *slot = None;
            }
        }
    }
}

/// The scene's union on packets of [`LANES`] f32 points, as the G-buffer and shade passes
/// march it: prepared once per pass and shared by its tiles.
pub type SceneField<'a> = Union<'a, Vec3, LANES>;

/// The first hit's distance of each ray `(origin, dir)`, as [`raymarch::raymarch`] finds it.
/// [`drive`] with the marches' state in the lanes ([`RayLanes`]): the packet's points are one
/// vector expression, and no march moves between slots.
pub fn raymarch(
    scene: &SceneField,
    rays: &[(Vec3, Vec3)],
    policy: &StepPolicy,
) -> Vec<Option<f32>> {
    let mut hits = vec![None; rays.len()];
    let mut queue = rays.iter().enumerate();
    let mut memory = scene.memory();
    let mut lanes = RayLanes::<LANES>::default();
    let mut ray = [0; LANES];
    let mut live = [false; LANES];
    loop {
        for lane in 0..LANES {
            while !live[lane] {
                let Some((k, &(o, dir))) = queue.next() else {
                    break;
                };
                let mut m = RayMarch::new(o, dir, policy);
                let d = scene.start_lane(lane, m.point(), &mut memory);
                match m.advance(d, policy) {
                    Some(hit) => hits[k] = hit,
                    None => {
                        lanes.set(lane, &m);
                        (ray[lane], live[lane]) = (k, true);
                    }
                }
            }
        }
        if !live.contains(&true) {
            return hits;
        }
        let d = scene.eval_lanes(lanes.points(), &live, &mut memory);
        for lane in 0..LANES {
            if live[lane]
                && let Some(hit) = lanes.advance(lane, d.0[lane], policy)
            {
                hits[ray[lane]] = hit;
                live[lane] = false;
            }
        }
    }
}

/// Each hit `(p, dir)`'s surface point and normal, as [`raymarch::surface_point`] finds them:
/// the four taps of the gradient and the field at p on packets, a bound's projection steps one
/// point at a time.
///
/// The taps lie within h√3 of p, where every object is evaluated: as in [`Union`], an object
/// whose field at p, less that reach, lies above the union's at p, plus that reach, in every
/// lane cannot be nearest at any tap, and the taps leave it out. The gradient is bitwise the
/// one of the whole scene.
pub fn surface_points(
    scene: &SceneField,
    hits: &[(Vec3, Vec3)],
    policy: &StepPolicy,
) -> Vec<(Vec3, Vec3)> {
    let field = |p: Vec3| scene.point.distance(p);
    let h = Values::splat(policy.normal_step);
    let infinity = Values::splat(f32::INFINITY);
    let mut values: Vec<Values> = Vec::with_capacity(scene.tops.len());
    let mut near = Vec::with_capacity(scene.tops.len());
    let mut out = Vec::with_capacity(hits.len());
    for chunk in hits.chunks(LANES) {
        let ps: [Vec3; LANES] = std::array::from_fn(|i| chunk.get(i).unwrap_or(&chunk[0]).0);
        let p = Points::gather(&ps);
        values.clear();
        values.extend(scene.tops.iter().map(|&k| scene.packet.top(k, p)));
        // In scene order, as `Compiled::distance`: the field at p, bitwise.
        let f0 = values.iter().fold(infinity, |d, &v| d.min(v));
        let mut reach = Values::splat(0.0);
        for k in crate::sdf::TETRAHEDRON {
            let k = Points::lit(glam::DVec3::from(k));
            reach = reach.max((p + k * h - p).length());
        }
        let reach = reach + rounding_margin(p);
        let upper = f0 + reach;
        near.clear();
        near.extend(scene.tops.iter().zip(&values).filter_map(|(&k, v)| {
            let bound = Lanes(v.0.map(as_bound)) - reach;
            (!beyond(bound, upper, &[true; LANES])).then_some(k)
        }));
        let taps = |q: Points| {
            near.iter()
                .fold(infinity, |d, &k| d.min(scene.packet.top(k, q)))
        };
        let g = crate::sdf::tetrahedral_gradient(taps, p, h);
        for (i, &(p, dir)) in chunk.iter().enumerate() {
            let g = g.lane::<Vec3>(i);
            out.push(raymarch::project_to_surface(
                &field, p, dir, g, f0.0[i], policy,
            ));
        }
    }
    out
}

/// The albedo of the top-level object nearest to each of `points`, as [`Program::material`]
/// finds it, the objects of one albedo evaluated by the compiled program.
pub fn albedos(program: &Program, scene: &SceneField, points: &[Vec3]) -> Vec<[f32; 3]> {
    program.albedos_by::<f32, Vec3, LANES>(|k, p| scene.packet.top(k, p), points)
}

/// The sun's light at each surface point `(x, n)`, as [`raymarch::sun_light`] finds it.
pub fn sun_light(
    scene: &SceneField,
    points: &[(Vec3, Vec3)],
    sun: &crate::scene::Sun,
    policy: &StepPolicy,
) -> Vec<f32> {
    let mut light = vec![0.0; points.len()];
    let (to_sun, shadow) = ShadowMarch::sun(sun);
    let marches: Vec<(usize, ShadowMarch)> = points
        .iter()
        .enumerate()
        .filter_map(|(k, &(x, n))| Some((k, ShadowMarch::facing(x, n, to_sun, shadow, policy)?)))
        .collect();
    drive::<Vec3, _, _, _, LANES>(
        scene,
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

    use crate::sdf::every_shape;

    /// On the scene of every shape ([`every_shape`]), the packet's field is bitwise the scalar
    /// one at 500 random points, in f32 and f64.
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

    /// The packet passes, the objects pruned by [`Union`], find bitwise the scalar functions'
    /// hits, surface points, normals, albedos and light, over a 40×30 image of the scene of
    /// every shape (hits on every object, misses, soft shadows) and a 32×24 one of each shipped
    /// scene, from its own camera and from one placed low and close, whose rays graze the
    /// objects.
    #[test]
    fn packet_passes_are_the_scalar_passes() {
        let mut scenes = vec![("every_shape".to_string(), every_shape())];
        scenes.extend(crate::cpu::shipped_scenes(32, 24));
        let (mut hits, mut shaded) = (0, 0);
        for (name, scene) in &scenes {
            let mut low = scene.clone();
            low.camera.position = glam::DVec3::new(
                0.6 * scene.camera.position.x,
                0.15,
                0.6 * scene.camera.position.z,
            );
            for scene in [scene.camera_relative(), low.camera_relative()] {
                let (h, s) = passes_agree(name, &scene, 40, 30);
                hits += h;
                shaded += s;
            }
        }
        assert!(hits > 10_000, "{hits} hits");
        assert!(shaded > 1_000, "{shaded} points in some shadow");
    }

    /// The packet and scalar passes' agreement on one scene: its hits, and those in shadow.
    fn passes_agree(name: &str, scene: &crate::scene::Scene, w: u32, h: u32) -> (usize, usize) {
        let policy = StepPolicy::for_scene(scene);
        let program = Program::new(&scene.objects);
        let field = |p: Vec3| program.distance(p);
        let rays: Vec<(Vec3, Vec3)> = (0..w * h)
            .map(|i| raymarch::camera_ray(&scene.camera, w, h, i % w, i / w))
            .collect();
        let union = SceneField::scene(&program);
        let hits = raymarch(&union, &rays, &policy);
        let mut at = Vec::new();
        for (&(o, dir), hit) in rays.iter().zip(&hits) {
            let want = raymarch::raymarch(&field, o, dir, &policy);
            assert_eq!(
                hit.map(f32::to_bits),
                want.map(f32::to_bits),
                "{name}: {dir}"
            );
            if let Some(t) = hit {
                at.push((o + dir * t, dir));
            }
        }
        let surface = surface_points(&union, &at, &policy);
        for (&(p, dir), &got) in at.iter().zip(&surface) {
            assert_eq!(
                got,
                raymarch::surface_point(&field, p, dir, &policy),
                "{name}"
            );
        }
        let points: Vec<Vec3> = surface.iter().map(|s| s.0).collect();
        let albedos = program.albedos::<f32, Vec3, LANES>(&points);
        let compiled = super::albedos(&program, &union, &points);
        for ((&p, got), compiled) in points.iter().zip(&albedos).zip(&compiled) {
            assert_eq!(*got, program.material(p).1, "{name}: {p}");
            assert_eq!(compiled, got, "{name}: {p}");
        }
        let Some(sun) = scene.lighting.sun.as_ref() else {
            return (at.len(), 0);
        };
        let light = sun_light(&union, &surface, sun, &policy);
        let mut shaded = 0;
        for (&(x, n), &got) in surface.iter().zip(&light) {
            let want = raymarch::sun_light(&field, x, n, sun, &policy);
            assert_eq!(got.to_bits(), want.to_bits(), "{name}: {x} {n}");
            shaded += usize::from(want < 1.0);
        }
        (at.len(), shaded)
    }
}
