//! The CPU evaluator of the distance IR ([`Program`]): generic over [`Vector`], so one walk
//! serves the f32 mirror of the GPU, the f64 references and the dual numbers of the analytic
//! derivative. Its twin is the WGSL that codegen prints from the same program.

use glam::Vec3;

use super::ir::{Albedo, Body, Function, Modifier, Program, Step};
use super::*;
use crate::lanes::{Lanes, LanesVec};

impl Program<'_> {
    /// The scene's signed distance `f(p)`: the union of its top-level objects.
    pub fn distance<V: Vector>(&self, p: V) -> V::S {
        let mut d = V::S::lit(f64::INFINITY);
        for &id in &self.top {
            d = d.min(self.function_distance(id, p));
        }
        d
    }

    /// f(p) and the directional derivative a · ∇f(p), on dual numbers ([`crate::dual`]).
    pub fn value_and_slope(&self, p: Vec3, axis: Vec3) -> (f32, f32) {
        let f = self.distance(crate::dual::DualVec::along(p, axis));
        (f.v, f.d)
    }

    /// The distance and the albedo of the top-level object nearest to `p` (once per hit).
    pub fn material<V: Vector>(&self, p: V) -> (V::S, [f32; 3])
    where
        V::S: Scalar,
    {
        let mut best = (V::S::lit(f64::INFINITY), crate::scene::DEFAULT_ALBEDO);
        for &id in &self.top {
            let m = self.function_material(id, p);
            if m.0 < best.0 {
                best = m;
            }
        }
        best
    }

    /// The albedo of the top-level object nearest to each of `points`: [`Program::material`]
    /// on packets of `N` (the last one filled by repeating a point), lane by lane the same.
    pub fn albedos<S: Scalar, V: Vector<S = S>, const N: usize>(
        &self,
        points: &[V],
    ) -> Vec<[f32; 3]> {
        self.albedos_by(
            |k, p: LanesVec<S, N>| self.function_distance(self.top[k], p),
            points,
        )
    }

    /// [`Program::albedos`], with `top_distance(k, p)` the `k`-th top-level object's distance
    /// (bitwise [`Program::function_distance`]: a compiled program's, `sdf::Compiled::top`)
    /// for the objects of one albedo.
    pub fn albedos_by<S: Scalar, V: Vector<S = S>, const N: usize>(
        &self,
        top_distance: impl Fn(usize, LanesVec<S, N>) -> Lanes<S, N>,
        points: &[V],
    ) -> Vec<[f32; 3]> {
        let mut out = Vec::with_capacity(points.len());
        for chunk in points.chunks(N) {
            let p = LanesVec::gather::<V>(&std::array::from_fn(|i| chunk[i.min(chunk.len() - 1)]));
            let mut best = Nearest::<S, N>::new();
            for (k, &id) in self.top.iter().enumerate() {
                match self.functions[id].albedo {
                    Albedo::Own(albedo) => best.offer(top_distance(k, p), &[albedo; N]),
                    Albedo::NearestChild => {
                        let (d, albedo) = self.function_material_lanes(id, p);
                        best.offer(d, &albedo);
                    }
                }
            }
            out.extend_from_slice(&best.albedo[..chunk.len()]);
        }
        out
    }

    /// [`Self::function_material`] on a packet.
    fn function_material_lanes<S: Scalar, const N: usize>(
        &self,
        id: usize,
        p: LanesVec<S, N>,
    ) -> (Lanes<S, N>, [[f32; 3]; N]) {
        let f = &self.functions[id];
        let Albedo::Own(albedo) = f.albedo else {
            let q = f.local(p);
            let mut best = Nearest::<S, N>::new();
            for &c in f.body.children() {
                let (d, albedo) = self.function_material_lanes(c, q);
                best.offer(d, &albedo);
            }
            return (f.finish(q, self.body(f, q)), best.albedo);
        };
        (self.function_distance(id, p), [albedo; N])
    }

    /// Function `id`'s distance at the world (or parent's) point `p`.
    pub fn function_distance<V: Vector>(&self, id: usize, p: V) -> V::S {
        let f = &self.functions[id];
        let q = f.local(p);
        f.finish(q, self.body(f, q))
    }

    /// Function `id`'s distance without its displacement: the base surface the relief stands
    /// on.
    pub fn base_distance<V: Vector>(&self, id: usize, p: V) -> V::S {
        let f = &self.functions[id];
        f.world(f.modified(self.body(f, f.local(p))))
    }

    /// Function `id`'s displacement height at `p`, in world units (0 without one).
    pub fn relief_height<V: Vector>(&self, id: usize, p: V) -> V::S {
        let f = &self.functions[id];
        match f.displace {
            Some((dp, _)) => f.world(relief_height(dp, f.local(p))),
            None => V::S::lit(0.0),
        }
    }

    fn body<V: Vector>(&self, f: &Function, q: V) -> V::S {
        match &f.body {
            Body::Primitive { shape, .. } => primitive(shape, q),
            Body::Csg { op, k, children } => {
                let Some((first, rest)) = children.split_first() else {
                    return V::S::lit(f64::INFINITY);
                };
                let mut d = self.function_distance(*first, q);
                for &c in rest {
                    let dc = self.function_distance(c, q);
                    d = match (op, k) {
                        (CsgOp::Union, None) => op_union(d, dc),
                        (CsgOp::Intersection, None) => op_intersection(d, dc),
                        (CsgOp::Difference, None) => op_difference(d, dc),
                        (CsgOp::Union, Some(k)) => op_smooth_union(d, dc, V::S::lit(*k)),
                        (CsgOp::Intersection, Some(k)) => {
                            op_smooth_intersection(d, dc, V::S::lit(*k))
                        }
                        (CsgOp::Difference, Some(k)) => op_smooth_difference(d, dc, V::S::lit(*k)),
                    };
                }
                d
            }
        }
    }

    fn function_material<V: Vector>(&self, id: usize, p: V) -> (V::S, [f32; 3])
    where
        V::S: Scalar,
    {
        let f = &self.functions[id];
        let Albedo::Own(albedo) = f.albedo else {
            let q = f.local(p);
            let mut best = (V::S::lit(f64::INFINITY), crate::scene::DEFAULT_ALBEDO);
            for &c in f.body.children() {
                let m = self.function_material(c, q);
                if m.0 < best.0 {
                    best = m;
                }
            }
            return (f.finish(q, self.body(f, q)), best.1);
        };
        (self.function_distance(id, p), albedo)
    }
}

/// The nearest of the distances offered so far, per lane, and its albedo: the first of equals.
struct Nearest<S, const N: usize> {
    distance: [S; N],
    albedo: [[f32; 3]; N],
}

impl<S: Scalar, const N: usize> Nearest<S, N> {
    fn new() -> Self {
        Self {
            distance: [S::lit(f64::INFINITY); N],
            albedo: [crate::scene::DEFAULT_ALBEDO; N],
        }
    }

    fn offer(&mut self, d: Lanes<S, N>, albedo: &[[f32; 3]; N]) {
        for (i, (&d, albedo)) in d.0.iter().zip(albedo).enumerate() {
            if d < self.distance[i] {
                self.distance[i] = d;
                self.albedo[i] = *albedo;
            }
        }
    }
}

impl Function<'_> {
    /// The point in the object's frame.
    fn local<V: Vector>(&self, p: V) -> V {
        let mut q = p;
        for step in &self.steps {
            q = match *step {
                Step::Translate(t) => q - V::lit(t),
                Step::Rotate([r0, r1, r2]) => {
                    V::new(q.dot(V::lit(r0)), q.dot(V::lit(r1)), q.dot(V::lit(r2)))
                }
                Step::Scale(s) => q * V::S::lit(s),
                Step::Repeat { period, count } => op_repeat(q, V::lit(period), count),
            };
        }
        q
    }

    /// The round and shell modifiers, in local units.
    fn modified<S: Real>(&self, mut d: S) -> S {
        for m in &self.modifiers {
            d = match *m {
                Modifier::Round(r) => d - S::lit(r),
                Modifier::Shell(t) => d.abs() - S::lit(t),
            };
        }
        d
    }

    /// A local distance in world units.
    fn world<S: Real>(&self, d: S) -> S {
        match self.scale {
            Some(s) => d * S::lit(s),
            None => d,
        }
    }

    /// The modifiers, the displacement (its height divided out by the bound's Lipschitz
    /// factor) and the scale, on the body's distance `d` at the local point `q`.
    fn finish<V: Vector>(&self, q: V, d: V::S) -> V::S {
        let mut d = self.modified(d);
        if let Some((dp, _)) = self.displace {
            d = (d - relief_height(dp, q)) * V::S::lit(dp.inv_bound());
        }
        self.world(d)
    }
}

/// The CPU's shape dispatch: a primitive's distance at its local point.
fn primitive<V: Vector>(shape: &Shape, p: V) -> V::S {
    match shape {
        Shape::Plane { normal, offset } => sd_plane(p, V::lit(*normal), V::S::lit(*offset)),
        Shape::Sphere { center, radius } => sd_sphere(p - V::lit(*center), V::S::lit(*radius)),
        Shape::Box {
            center,
            half_extents,
        } => sd_box(p - V::lit(*center), V::lit(*half_extents)),
        Shape::RoundBox {
            center,
            half_extents,
            radius,
        } => sd_round_box(
            p - V::lit(*center),
            V::lit(*half_extents),
            V::S::lit(*radius),
        ),
        Shape::Torus {
            center,
            major_radius,
            minor_radius,
        } => sd_torus(
            p - V::lit(*center),
            V::S::lit(*major_radius),
            V::S::lit(*minor_radius),
        ),
        Shape::Capsule { a, b, radius } => {
            sd_capsule(p, V::lit(*a), V::lit(*b), V::S::lit(*radius))
        }
        Shape::Cylinder {
            center,
            radius,
            height,
        } => sd_cylinder(
            p - V::lit(*center),
            V::S::lit(*radius),
            V::S::lit(0.5 * height.get()),
        ),
        Shape::Cone {
            center,
            height,
            radius_bottom,
            radius_top,
        } => sd_capped_cone(
            p - V::lit(*center),
            V::S::lit(0.5 * height.get()),
            V::S::lit(*radius_bottom),
            V::S::lit(*radius_top),
        ),
        Shape::Heightfield(hf) => sd_heightfield(
            p,
            V::S::lit(hf.size[0].get()),
            V::S::lit(hf.size[1].get()),
            V::S::lit(hf.height.get()),
            V::S::lit(hf.depth.get()),
            V::S::lit(1.0 / (1.0 + hf.lipschitz * hf.lipschitz).sqrt()),
            &hf.map,
        ),
        // Lowering turns every CSG node into a Body::Csg.
        Shape::Csg { .. } => V::S::lit(f64::INFINITY),
    }
}
