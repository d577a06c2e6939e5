//! The scene's program compiled for one vector type: a tree of closures, one per function, with
//! every constant converted to the vector's scalar once, when the scene is prepared.
//!
//! The walk of the IR ([`Program::distance`], `sdf/eval.rs`) matches each node's kind and
//! converts each of its f64 constants at every point, and its generic helpers are too large for
//! LLVM to inline into one another, so a packet's lanes go through memory at each call. Here a
//! primitive's formula is inlined into its function's closure with its constants ready, as
//! fidget specialises a tape per shape: one indirect call a function. The operations and their
//! order are the walk's, so every value is the walk's bit for bit (`tests` below, on every
//! shape, in f32, f64, on packets and on dual numbers).

use glam::DVec3;

use super::ir::{Body, Function, Modifier, Program, Step};
use super::*;
use crate::scene::Displace;

/// A function compiled: its distance at its parent's point.
type Node<'a, V> = Box<dyn Fn(V) -> <V as Vector>::S + Send + Sync + 'a>;

/// The program compiled for `V`: the top-level objects' distances, in scene order.
pub struct Compiled<'a, V: Vector> {
    top: Vec<Node<'a, V>>,
}

impl<'a, V: Vector> Compiled<'a, V> {
    pub fn new(program: &Program<'a>) -> Self {
        Self {
            top: program.top.iter().map(|&id| node(program, id)).collect(),
        }
    }

    /// The scene's distance: [`Program::distance`].
    pub fn distance(&self, p: V) -> V::S {
        let mut d = V::S::lit(f64::INFINITY);
        for f in &self.top {
            d = d.min(f(p));
        }
        d
    }

    /// The `k`-th top-level object's distance: [`Program::function_distance`] of
    /// `program.top[k]`.
    #[inline]
    pub fn top(&self, k: usize, p: V) -> V::S {
        (self.top[k])(p)
    }
}

/// A step of the point into the frame, its constants converted ([`Step`]).
enum FrameStep<V: Vector> {
    Translate(V),
    Rotate([V; 3]),
    Scale(V::S),
    Repeat { period: V, count: DVec3 },
}

/// What a function does about its body: [`Function::local`] before, [`Function::finish`]
/// after, with their constants converted.
struct Frame<'a, V: Vector> {
    steps: Vec<FrameStep<V>>,
    modifiers: Vec<(bool, V::S)>,
    displace: Option<(&'a Displace, V::S)>,
    scale: Option<V::S>,
}

impl<'a, V: Vector> Frame<'a, V> {
    fn new(f: &Function<'a>) -> Self {
        Self {
            steps: f
                .steps
                .iter()
                .map(|step| match *step {
                    Step::Translate(t) => FrameStep::Translate(V::lit(t)),
                    Step::Rotate([r0, r1, r2]) => {
                        FrameStep::Rotate([V::lit(r0), V::lit(r1), V::lit(r2)])
                    }
                    Step::Scale(s) => FrameStep::Scale(V::S::lit(s)),
                    Step::Repeat { period, count } => FrameStep::Repeat {
                        period: V::lit(period),
                        count,
                    },
                })
                .collect(),
            modifiers: f
                .modifiers
                .iter()
                .map(|m| match *m {
                    Modifier::Round(r) => (false, V::S::lit(r)),
                    Modifier::Shell(t) => (true, V::S::lit(t)),
                })
                .collect(),
            displace: f.displace.map(|(dp, _)| (dp, V::S::lit(dp.inv_bound()))),
            scale: f.scale.map(V::S::lit),
        }
    }

    #[inline(always)]
    fn local(&self, p: V) -> V {
        let mut q = p;
        for step in &self.steps {
            q = match step {
                FrameStep::Translate(t) => q - *t,
                FrameStep::Rotate([r0, r1, r2]) => V::new(q.dot(*r0), q.dot(*r1), q.dot(*r2)),
                FrameStep::Scale(s) => q * *s,
                FrameStep::Repeat { period, count } => op_repeat(q, *period, *count),
            };
        }
        q
    }

    #[inline(always)]
    fn finish(&self, q: V, mut d: V::S) -> V::S {
        for &(shell, t) in &self.modifiers {
            d = if shell { d.abs() - t } else { d - t };
        }
        if let Some((dp, inv_bound)) = self.displace {
            d = (d - relief_height(dp, q)) * inv_bound;
        }
        match self.scale {
            Some(s) => d * s,
            None => d,
        }
    }

    /// The function of this frame about `body`, its distance at the local point. A frame that
    /// does nothing is left out, and the frames most objects have (a translation, a rotation,
    /// both) are closures of their own, with no loop over steps and no test of modifiers.
    fn around(self, body: impl Fn(V) -> V::S + Send + Sync + 'a) -> Node<'a, V> {
        let bare_finish =
            self.modifiers.is_empty() && self.displace.is_none() && self.scale.is_none();
        if !bare_finish {
            return Box::new(move |p| {
                let q = self.local(p);
                self.finish(q, body(q))
            });
        }
        let rotate = |q: V, [r0, r1, r2]: [V; 3]| V::new(q.dot(r0), q.dot(r1), q.dot(r2));
        match self.steps[..] {
            [] => Box::new(body),
            [FrameStep::Translate(t)] => Box::new(move |p| body(p - t)),
            [FrameStep::Rotate(r)] => Box::new(move |p| body(rotate(p, r))),
            [FrameStep::Translate(t), FrameStep::Rotate(r)] => {
                Box::new(move |p| body(rotate(p - t, r)))
            }
            _ => Box::new(move |p| body(self.local(p))),
        }
    }
}

/// The combination of `children` by `combine`, left to right: a CSG body.
fn fold<'a, V: Vector>(
    children: Vec<Node<'a, V>>,
    combine: impl Fn(V::S, V::S) -> V::S + Send + Sync + 'a,
) -> impl Fn(V) -> V::S + Send + Sync + 'a {
    move |q| {
        let Some((first, rest)) = children.split_first() else {
            return V::S::lit(f64::INFINITY);
        };
        let mut d = first(q);
        for c in rest {
            d = combine(d, c(q));
        }
        d
    }
}

/// Function `id` compiled, with its children.
fn node<'a, V: Vector>(program: &Program<'a>, id: usize) -> Node<'a, V> {
    let f = &program.functions[id];
    let frame = Frame::new(f);
    match &f.body {
        Body::Primitive { shape, .. } => primitive(shape, frame),
        Body::Csg { op, k, children } => {
            let children: Vec<Node<'a, V>> = children.iter().map(|&c| node(program, c)).collect();
            match (*op, k.map(V::S::lit)) {
                (CsgOp::Union, None) => frame.around(fold(children, op_union)),
                (CsgOp::Intersection, None) => frame.around(fold(children, op_intersection)),
                (CsgOp::Difference, None) => frame.around(fold(children, op_difference)),
                (CsgOp::Union, Some(k)) => {
                    frame.around(fold(children, move |a, b| op_smooth_union(a, b, k)))
                }
                (CsgOp::Intersection, Some(k)) => {
                    frame.around(fold(children, move |a, b| op_smooth_intersection(a, b, k)))
                }
                (CsgOp::Difference, Some(k)) => {
                    frame.around(fold(children, move |a, b| op_smooth_difference(a, b, k)))
                }
            }
        }
    }
}

/// A primitive's function: `sdf/eval.rs`'s `primitive`, each formula with its constants.
fn primitive<'a, V: Vector>(shape: &'a Shape, frame: Frame<'a, V>) -> Node<'a, V> {
    match shape {
        Shape::Plane { normal, offset } => {
            let (n, o) = (V::lit(*normal), V::S::lit(*offset));
            frame.around(move |p| sd_plane(p, n, o))
        }
        Shape::Sphere { center, radius } => {
            let (c, r) = (V::lit(*center), V::S::lit(*radius));
            frame.around(move |p| sd_sphere(p - c, r))
        }
        Shape::Box {
            center,
            half_extents,
        } => {
            let (c, b) = (V::lit(*center), V::lit(*half_extents));
            frame.around(move |p| sd_box(p - c, b))
        }
        Shape::RoundBox {
            center,
            half_extents,
            radius,
        } => {
            let (c, b, r) = (V::lit(*center), V::lit(*half_extents), V::S::lit(*radius));
            frame.around(move |p| sd_round_box(p - c, b, r))
        }
        Shape::Torus {
            center,
            major_radius,
            minor_radius,
        } => {
            let (c, major, minor) = (
                V::lit(*center),
                V::S::lit(*major_radius),
                V::S::lit(*minor_radius),
            );
            frame.around(move |p| sd_torus(p - c, major, minor))
        }
        Shape::Capsule { a, b, radius } => {
            let (a, b, r) = (V::lit(*a), V::lit(*b), V::S::lit(*radius));
            frame.around(move |p| sd_capsule(p, a, b, r))
        }
        Shape::Cylinder {
            center,
            radius,
            height,
        } => {
            let (c, r, h) = (
                V::lit(*center),
                V::S::lit(*radius),
                V::S::lit(0.5 * height.get()),
            );
            frame.around(move |p| sd_cylinder(p - c, r, h))
        }
        Shape::Cone {
            center,
            height,
            radius_bottom,
            radius_top,
        } => {
            let (c, h) = (V::lit(*center), V::S::lit(0.5 * height.get()));
            let (r1, r2) = (V::S::lit(*radius_bottom), V::S::lit(*radius_top));
            frame.around(move |p| sd_capped_cone(p - c, h, r1, r2))
        }
        Shape::Heightfield(hf) => {
            let (sx, sz) = (V::S::lit(hf.size[0].get()), V::S::lit(hf.size[1].get()));
            let (height, depth) = (V::S::lit(hf.height.get()), V::S::lit(hf.depth.get()));
            let inv_norm = V::S::lit(1.0 / (1.0 + hf.lipschitz * hf.lipschitz).sqrt());
            let map = &hf.map;
            frame.around(move |p| sd_heightfield(p, sx, sz, height, depth, inv_norm, map))
        }
        // Lowering turns every CSG node into a Body::Csg.
        Shape::Csg { .. } => frame.around(|_| V::S::lit(f64::INFINITY)),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use glam::Vec3;

    use super::*;
    use crate::dual::{Dual, DualVec};
    use crate::lanes::LanesVec;
    use crate::numeric::SplitMix64;

    /// Every primitive; every CSG operation, with and without blending; every step (translate,
    /// rotate, scale, repeat), both modifiers, a displacement, a height field and a soft
    /// shadow: for the tests that hold a shortcut of the CPU's to the plain computation.
    const EVERY_SHAPE: &str = r#"
[camera]
position = [0.3, 1.4, 4.0]
look_at = [0.0, 0.4, 0.0]

[lighting]
sun = { direction = [0.5, 0.7, 0.3], angle = 3.0 }

[[object]]
type = "plane"
normal = [0.0, 1.0, 0.0]
offset = -0.9

[[object]]
type = "heightfield"
size = [4.0, 4.0]
height = 0.3
translate = [0.0, -0.8, 0.0]
noise = { octaves = 2, frequency = 2.0, seed = 1, resolution = 9 }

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
k = 0.03
children = [
  { type = "cone", center = [0.0, 0.5, -0.6], height = 0.8, radius_bottom = 0.3, radius_top = 0.1, shell = 0.02 },
  { type = "box", center = [0.0, 0.4, -0.6], half_extents = [0.5, 0.3, 0.5] },
]

[[object]]
type = "union"
children = [
  { type = "difference", children = [
      { type = "box", half_extents = [0.3, 0.3, 0.3] },
      { type = "sphere", radius = 0.35 },
  ] },
  { type = "intersection", children = [
      { type = "sphere", radius = 0.2, center = [0.5, 0.0, 0.0] },
      { type = "box", half_extents = [0.6, 0.1, 0.6] },
  ] },
]
translate = [0.0, 0.3, 1.2]

[[object]]
type = "sphere"
radius = 0.1
scale = 1.5
round = 0.02
center = [0.0, 0.2, 0.8]
repeat = { period = [0.4, 1.0, 0.5], count = [4, 1, 3] }

[[object]]
type = "sphere"
radius = 0.3
center = [0.0, 1.2, 0.0]
displace = { noise = { octaves = 2, frequency = 2.0, seed = 2, resolution = 17 }, amplitude = 0.05, tile = 1.0 }
"#;

    pub(crate) fn every_shape() -> crate::scene::Scene {
        crate::scene::parse("every_shape.toml", EVERY_SHAPE).expect("the test scene parses")
    }

    fn points(seed: u64) -> Vec<DVec3> {
        let mut rng = SplitMix64(seed);
        (0..800)
            .map(|_| {
                let mut r = || rng.next_f64() * 4.0 - 2.0;
                DVec3::new(r(), r(), r())
            })
            .collect()
    }

    /// The compiled program's distances are the walk's, bit for bit, at 800 random points in
    /// f32, f64 and on dual numbers, one at a time and on packets, for the scene and for each
    /// top-level object.
    #[test]
    fn compiled_distances_are_the_walks() {
        let scene = every_shape();
        let program = Program::new(&scene.objects);
        let f32s = Compiled::<Vec3>::new(&program);
        let f64s = Compiled::<DVec3>::new(&program);
        let duals = Compiled::<DualVec>::new(&program);
        let packets = Compiled::<LanesVec<f32, 8>>::new(&program);
        let wide = Compiled::<LanesVec<f64, 16>>::new(&program);
        let dual_packets = Compiled::<LanesVec<Dual, 8>>::new(&program);
        let bits = |d: Dual| (d.v.to_bits(), d.d.to_bits());
        let ps = points(5);
        let mut inside = 0;
        for p in &ps {
            let (q, a) = (p.as_vec3(), Vec3::new(0.48, -0.6, 0.64));
            assert_eq!(
                f32s.distance(q).to_bits(),
                program.distance(q).to_bits(),
                "{q}"
            );
            assert_eq!(
                f64s.distance(*p).to_bits(),
                program.distance(*p).to_bits(),
                "{p}"
            );
            let along = DualVec::along(q, a);
            assert_eq!(
                bits(duals.distance(along)),
                bits(program.distance(along)),
                "{q}"
            );
            for (k, &id) in program.top.iter().enumerate() {
                let want = program.function_distance(id, q);
                assert_eq!(
                    f32s.top(k, q).to_bits(),
                    want.to_bits(),
                    "object {k} at {q}"
                );
                inside += usize::from(want < 0.0);
            }
        }
        for chunk in ps.chunks_exact(16) {
            let p: [DVec3; 16] = std::array::from_fn(|i| chunk[i]);
            let got = wide.distance(LanesVec::gather(&p));
            let q: [Vec3; 8] = std::array::from_fn(|i| p[i].as_vec3());
            let narrow = packets.distance(LanesVec::gather(&q));
            let along: [DualVec; 8] = std::array::from_fn(|i| DualVec::along(q[i], Vec3::Y));
            let duals = dual_packets.distance(LanesVec::gather(&along));
            for (got, p) in got.0.iter().zip(p) {
                assert_eq!(got.to_bits(), program.distance(p).to_bits());
            }
            for i in 0..8 {
                assert_eq!(narrow.0[i].to_bits(), program.distance(q[i]).to_bits());
                assert_eq!(bits(duals.0[i]), bits(program.distance(along[i])));
            }
        }
        // The points are not all outside: the formulas' inner branches are taken too.
        assert!(inside > 50, "{inside} points inside an object");
    }
}
