//! Signed distance functions: primitives, operations and the evaluator of a validated scene.
//!
//! Everything is generic over [`Vector`], so one formula serves the `f32` CPU mirror of the GPU
//! (`glam::Vec3`) and the `f64` ground truths (`glam::DVec3`). The formulas are the standard ones
//! of Inigo Quilez's articles and hg_sdf, under the same names (`sd_box`, `op_smooth_union`).
//! Which of them keep an exact distance and which only a bound is listed in `docs/scene-format.md`.

use glam::Vec3;

pub use crate::numeric::{Real, Vector};
use crate::scene::{CsgOp, Object, Repeat, Shape};

#[inline]
fn len2<S: Real>(x: S, y: S) -> S {
    (x * x + y * y).sqrt()
}

/// Sphere of radius `r` at the origin. Exact.
pub fn sd_sphere<V: Vector>(p: V, r: V::S) -> V::S {
    p.length() - r
}

/// Half-space `dot(p, n) <= offset` (solid opposite the unit normal `n`). Exact.
pub fn sd_plane<V: Vector>(p: V, n: V, offset: V::S) -> V::S {
    p.dot(n) - offset
}

/// Axis-aligned box with half extents `b`. Exact.
pub fn sd_box<V: Vector>(p: V, b: V) -> V::S {
    let q = p.abs() - b;
    let zero = V::S::lit(0.0);
    q.max_v(V::splat(zero)).length() + q.max_element().min(zero)
}

/// Box with half extents `b` whose edges are rounded by `r` (`r <= min(b)`). Exact.
pub fn sd_round_box<V: Vector>(p: V, b: V, r: V::S) -> V::S {
    sd_box(p, b - V::splat(r)) - r
}

/// Torus in the xz-plane: ring radius `major`, tube radius `minor`. Exact.
pub fn sd_torus<V: Vector>(p: V, major: V::S, minor: V::S) -> V::S {
    len2(len2(p.x(), p.z()) - major, p.y()) - minor
}

/// Capsule around the segment `a`–`b` (`a != b`), radius `r`. Exact.
pub fn sd_capsule<V: Vector>(p: V, a: V, b: V, r: V::S) -> V::S {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.dot(ba)).clamp(V::S::lit(0.0), V::S::lit(1.0));
    (pa - ba * h).length() - r
}

/// Capped cylinder about the y axis, radius `r`, half height `h`. Exact.
pub fn sd_cylinder<V: Vector>(p: V, r: V::S, h: V::S) -> V::S {
    let zero = V::S::lit(0.0);
    let dx = len2(p.x(), p.z()) - r;
    let dy = p.y().abs() - h;
    dx.max(dy).min(zero) + len2(dx.max(zero), dy.max(zero))
}

/// Capped cone about the y axis, half height `h`, radius `r1` at y = -h and `r2` at y = +h. Exact.
pub fn sd_capped_cone<V: Vector>(p: V, h: V::S, r1: V::S, r2: V::S) -> V::S {
    let zero = V::S::lit(0.0);
    let one = V::S::lit(1.0);
    let qx = len2(p.x(), p.z());
    let qy = p.y();
    let (k1x, k1y) = (r2, h);
    let (k2x, k2y) = (r2 - r1, V::S::lit(2.0) * h);
    let cap_r = if qy < zero { r1 } else { r2 };
    let cax = qx - qx.min(cap_r);
    let cay = qy.abs() - h;
    let t = (((k1x - qx) * k2x + (k1y - qy) * k2y) / (k2x * k2x + k2y * k2y)).clamp(zero, one);
    let cbx = qx - k1x + k2x * t;
    let cby = qy - k1y + k2y * t;
    let sign = if cbx < zero && cay < zero { -one } else { one };
    sign * (cax * cax + cay * cay).min(cbx * cbx + cby * cby).sqrt()
}

/// A height field (terrain y = height · map(u, v) over a `size_x`×`size_z` rectangle, solid
/// down to y = −depth) as a distance bound: the larger of the slab's box distance and the
/// vertical gap scaled by `inv_norm` = 1/sqrt(1 + L²), L the largest slope. Outside the
/// rectangle the heights clamp to its edge, an extension with the same slope bound, so the
/// bound holds everywhere.
pub fn sd_heightfield<V: Vector>(
    p: V,
    size_x: V::S,
    size_z: V::S,
    height: V::S,
    depth: V::S,
    inv_norm: V::S,
    map: &crate::heightmap::HeightMap,
) -> V::S {
    let half = V::S::lit(0.5);
    let u = p.x() / size_x + half;
    let v = p.z() / size_z + half;
    let h = height * map.bilinear(u, v);
    let surface = (p.y() - h) * inv_norm;
    let zero = V::S::lit(0.0);
    let centre = V::new(zero, half * (height - depth), zero);
    let half_extents = V::new(half * size_x, half * (height + depth), half * size_z);
    sd_box(p - centre, half_extents).max(surface)
}

/// Union. Exact outside, a bound inside.
pub fn op_union<S: Real>(a: S, b: S) -> S {
    a.min(b)
}

/// Intersection. A bound.
pub fn op_intersection<S: Real>(a: S, b: S) -> S {
    a.max(b)
}

/// Difference `a - b`. A bound.
pub fn op_difference<S: Real>(a: S, b: S) -> S {
    a.max(-b)
}

/// Polynomial smooth minimum (Quilez) with blend width `k > 0`. Inside the blend its result is
/// below `min(a, b)`, so it is no longer an exact distance. Its gradient is a convex combination
/// of the inputs' gradients, so it keeps their Lipschitz bound; hg_sdf's warning about broken
/// bounds applies to other smooth minima (the exponential and power ones).
pub fn op_smooth_union<S: Real>(a: S, b: S, k: S) -> S {
    let zero = S::lit(0.0);
    let h = (k - (a - b).abs()).max(zero) / k;
    a.min(b) - h * h * k * S::lit(0.25)
}

/// Smooth intersection: `-op_smooth_union(-a, -b, k)`.
pub fn op_smooth_intersection<S: Real>(a: S, b: S, k: S) -> S {
    -op_smooth_union(-a, -b, k)
}

/// Smooth difference `a - b`: `op_smooth_intersection(a, -b, k)`.
pub fn op_smooth_difference<S: Real>(a: S, b: S, k: S) -> S {
    op_smooth_intersection(a, -b, k)
}

/// Finite domain repetition: folds `p` into the cell of the nearest of `count` instances per
/// axis, spaced by `period` and centred on the origin.
pub fn op_repeat<V: Vector>(p: V, period: V, count: V) -> V {
    let half = V::S::lit(0.5);
    let one = V::S::lit(1.0);
    let zero = V::S::lit(0.0);
    let fold = |p: V::S, s: V::S, n: V::S| {
        if n <= one {
            return p;
        }
        let shifted = p + s * (n - one) * half;
        // floor(x + 1/2), not round(): WGSL rounds halves to even, Rust away from zero.
        let id = (shifted / s + half).floor().clamp(zero, n - one);
        shifted - s * id
    };
    V::new(
        fold(p.x(), period.x(), count.x()),
        fold(p.y(), period.y(), count.y()),
        fold(p.z(), period.z(), count.z()),
    )
}

/// The scene's signed distance `f(p)`: the union of its top-level objects.
pub fn scene_distance<V: Vector>(objects: &[Object], p: V) -> V::S {
    let mut d = V::S::lit(f64::INFINITY);
    for o in objects {
        d = d.min(object_distance(o, p));
    }
    d
}

/// The distance and the albedo of the object nearest to `p` (used once per hit, not in loops).
pub fn scene_material<V: Vector>(objects: &[Object], p: V) -> (V::S, [f32; 3]) {
    let mut best = (V::S::lit(f64::INFINITY), crate::scene::DEFAULT_ALBEDO);
    for o in objects {
        let (d, albedo) = object_material(o, p, crate::scene::DEFAULT_ALBEDO);
        if d < best.0 {
            best = (d, albedo);
        }
    }
    best
}

fn to_local<V: Vector>(o: &Object, p: V) -> V {
    let t = &o.transform;
    let q = p - V::lit(t.translate);
    let [r0, r1, r2] = t.inverse_rotation_rows;
    let q = V::new(q.dot(V::lit(r0)), q.dot(V::lit(r1)), q.dot(V::lit(r2)));
    let q = q * V::S::lit(1.0 / t.scale.get());
    match &o.repeat {
        Some(Repeat { period, count }) => op_repeat(
            q,
            V::lit(*period),
            V::new(
                V::S::lit(count[0] as f64),
                V::S::lit(count[1] as f64),
                V::S::lit(count[2] as f64),
            ),
        ),
        None => q,
    }
}

/// The mirrored repeat of u: u for u in [0, 1], then back down to 0 at 2, and so on.
/// Continuous, with slope ±1, so a height map tiles without seams or a larger slope.
pub fn mirror_repeat<S: Real>(u: S) -> S {
    let s = u - S::lit(2.0) * (u * S::lit(0.5)).floor();
    if s > S::lit(1.0) { S::lit(2.0) - s } else { s }
}

/// The displacement height `amplitude · H(u, v)` at the local point q, in local units.
pub fn relief_height<V: Vector>(dp: &crate::scene::Displace, q: V) -> V::S {
    let tile = V::S::lit(dp.tile.get());
    let u = mirror_repeat(q.x() / tile);
    let v = mirror_repeat(q.z() / tile);
    V::S::lit(dp.amplitude.get()) * dp.map.bilinear(u, v)
}

fn finish<V: Vector>(o: &Object, q: V, d: V::S) -> V::S {
    let mut d = finish_base(o, d);
    if let Some(dp) = &o.displace {
        d = (d - relief_height(dp, q)) * V::S::lit(dp.inv_bound());
    }
    d * V::S::lit(o.transform.scale)
}

/// The round and shell modifiers, in local units.
fn finish_base<S: Real>(o: &Object, mut d: S) -> S {
    if let Some(r) = o.round {
        d = d - S::lit(r);
    }
    if let Some(t) = o.shell {
        d = d.abs() - S::lit(t);
    }
    d
}

/// Distance to one object in world space: transforms move the point, modifiers act on the
/// local distance, uniform scale multiplies it back.
/// The object's displacement height at world point p, in world units (0 without one).
pub fn object_relief_height<V: Vector>(o: &Object, p: V) -> V::S {
    match &o.displace {
        Some(dp) => relief_height(dp, to_local(o, p)) * V::S::lit(o.transform.scale.get()),
        None => V::S::lit(0.0),
    }
}

/// The object's distance without its displacement: the base surface the relief stands on.
pub fn object_base_distance<V: Vector>(o: &Object, p: V) -> V::S {
    let q = to_local(o, p);
    finish_base(o, shape_distance(&o.shape, q)) * V::S::lit(o.transform.scale)
}

pub fn object_distance<V: Vector>(o: &Object, p: V) -> V::S {
    let q = to_local(o, p);
    finish(o, q, shape_distance(&o.shape, q))
}

fn object_material<V: Vector>(o: &Object, p: V, inherited: [f32; 3]) -> (V::S, [f32; 3]) {
    let albedo = o.albedo.unwrap_or(inherited);
    match &o.shape {
        Shape::Csg { op, children, .. } => {
            let q = to_local(o, p);
            let d = shape_distance(&o.shape, q);
            // The surface of a union belongs to the nearest child; of an intersection or a
            // difference, to the first child, which the others only cut.
            let albedo = match op {
                CsgOp::Union => {
                    let mut best = (V::S::lit(f64::INFINITY), albedo);
                    for c in children {
                        let (dc, ac) = object_material(c, q, albedo);
                        if dc < best.0 {
                            best = (dc, ac);
                        }
                    }
                    best.1
                }
                CsgOp::Intersection | CsgOp::Difference => {
                    children.first().and_then(|c| c.albedo).unwrap_or(albedo)
                }
            };
            (finish(o, q, d), albedo)
        }
        _ => (object_distance(o, p), albedo),
    }
}

fn shape_distance<V: Vector>(shape: &Shape, p: V) -> V::S {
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
        Shape::Csg { op, children, k } => {
            let mut iter = children.iter();
            let Some(first) = iter.next() else {
                return V::S::lit(f64::INFINITY);
            };
            let mut d = object_distance(first, p);
            for c in iter {
                let dc = object_distance(c, p);
                d = match (op, k) {
                    (CsgOp::Union, None) => op_union(d, dc),
                    (CsgOp::Intersection, None) => op_intersection(d, dc),
                    (CsgOp::Difference, None) => op_difference(d, dc),
                    (CsgOp::Union, Some(k)) => op_smooth_union(d, dc, V::S::lit(*k)),
                    (CsgOp::Intersection, Some(k)) => op_smooth_intersection(d, dc, V::S::lit(*k)),
                    (CsgOp::Difference, Some(k)) => op_smooth_difference(d, dc, V::S::lit(*k)),
                };
            }
            d
        }
    }
}

/// Central-difference gradient of `f` at `p` with step `h`: six evaluations.
pub fn gradient<V: Vector>(f: impl Fn(V) -> V::S, p: V, h: V::S) -> V {
    let z = V::S::lit(0.0);
    let inv = V::S::lit(0.5) / h;
    let dx = V::new(h, z, z);
    let dy = V::new(z, h, z);
    let dz = V::new(z, z, h);
    V::new(
        (f(p + dx) - f(p - dx)) * inv,
        (f(p + dy) - f(p - dy)) * inv,
        (f(p + dz) - f(p - dz)) * inv,
    )
}

/// f(p) and the directional derivative a · ∇f(p) of the scene's distance function.
/// Evaluated on dual numbers ([`crate::dual`]).
pub fn value_and_slope(objects: &[Object], p: Vec3, axis: Vec3) -> (f32, f32) {
    let f = scene_distance(objects, crate::dual::DualVec::along(p, axis));
    (f.v, f.d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// Distances checked against points whose nearest feature is known by construction.
    #[test]
    fn primitives_at_known_points() {
        let p = DVec3::new(3.0, 0.0, 0.0);
        assert!((sd_sphere(p, 1.0) - 2.0).abs() < 1e-12);
        assert!((sd_box(DVec3::new(2.0, 2.0, 0.0), DVec3::ONE) - 2f64.sqrt()).abs() < 1e-12);
        assert!((sd_box(DVec3::ZERO, DVec3::ONE) + 1.0).abs() < 1e-12);
        assert!((sd_torus(DVec3::new(2.0, 0.0, 0.0), 2.0, 0.5) + 0.5).abs() < 1e-12);
        let cap = sd_capsule(p, DVec3::ZERO, DVec3::Y, 0.5);
        assert!((cap - 2.5).abs() < 1e-12);
        assert!((sd_cylinder(DVec3::new(0.0, 3.0, 0.0), 1.0, 1.0) - 2.0).abs() < 1e-12);
        // A cone with equal radii is a cylinder.
        for q in [
            DVec3::new(2.0, 0.3, 0.1),
            DVec3::new(0.2, 2.0, 0.0),
            DVec3::ZERO,
        ] {
            let cone = sd_capped_cone(q, 1.0, 1.0, 1.0);
            assert!((cone - sd_cylinder(q, 1.0, 1.0)).abs() < 1e-12, "{q}");
        }
        // Apex region of a true cone: distance to the tip point (0, 1, 0).
        let tip = sd_capped_cone(DVec3::new(0.0, 3.0, 0.0), 1.0, 1.0, 0.0);
        assert!((tip - 2.0).abs() < 1e-12);
    }

    #[test]
    fn repetition_folds_to_nearest_instance_and_clamps() {
        let period = DVec3::new(2.0, 1.0, 1.0);
        let count = DVec3::new(3.0, 1.0, 1.0);
        // Instances at x = -2, 0, 2.
        let q = op_repeat(DVec3::new(2.3, 0.5, 0.0), period, count);
        assert!((q.x - 0.3).abs() < 1e-12 && q.y == 0.5);
        let q = op_repeat(DVec3::new(7.0, 0.0, 0.0), period, count);
        assert!(
            (q.x - 5.0).abs() < 1e-12,
            "beyond the last instance it clamps"
        );
    }

    #[test]
    fn smooth_union_equals_union_outside_blend() {
        assert_eq!(op_smooth_union(1.0, 3.0, 0.5), 1.0);
        assert!(op_smooth_union(1.0, 1.0, 0.5) < 1.0);
    }

    /// Dual derivatives against central differences in f64, away from kinks.
    #[test]
    fn dual_derivatives_match_differences() {
        let a = Vec3::new(0.3, -0.5, 0.81).normalize();
        let p = Vec3::new(1.3, 0.7, -0.4);
        type OnDuals = fn(crate::dual::DualVec) -> crate::dual::Dual;
        type OnF64 = fn(DVec3) -> f64;
        let cases: [(OnDuals, OnF64); 3] = [
            (
                |q| sd_sphere(q, crate::dual::Dual::lit(0.5)),
                |q| sd_sphere(q, 0.5),
            ),
            (
                |q| sd_box(q, crate::dual::DualVec::lit(DVec3::new(0.5, 0.2, 0.3))),
                |q| sd_box(q, DVec3::new(0.5, 0.2, 0.3)),
            ),
            (
                |q| sd_torus(q, crate::dual::Dual::lit(1.0), crate::dual::Dual::lit(0.25)),
                |q| sd_torus(q, 1.0, 0.25),
            ),
        ];
        for (dual, plain) in cases {
            let d = dual(crate::dual::DualVec::along(p, a));
            let (pd, ad) = (p.as_dvec3(), a.as_dvec3());
            let h = 1e-6;
            let numeric = (plain(pd + ad * h) - plain(pd - ad * h)) / (2.0 * h);
            assert!((d.v as f64 - plain(pd)).abs() < 1e-6);
            assert!((d.d as f64 - numeric).abs() < 1e-5, "{} vs {numeric}", d.d);
        }
    }
}
