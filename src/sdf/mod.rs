//! Signed distance functions: primitives and operations, and the scene's distance expression
//! ([`ir::Program`]) with its CPU evaluator.
//!
//! Everything is generic over [`Vector`], so one formula serves the `f32` CPU mirror of the GPU
//! (`glam::Vec3`) and the `f64` ground truths (`glam::DVec3`). The formulas are the standard ones
//! of Inigo Quilez's articles and hg_sdf, under the same names (`sd_box`, `op_smooth_union`).
//! Which of them keep an exact distance and which only a bound is listed in `docs/scene-format.md`.

pub(crate) use crate::numeric::{Real, Scalar, Vector};
use crate::scene::{CsgOp, Shape};
use glam::DVec3;

mod compiled;
mod eval;
pub(crate) mod ir;

pub use compiled::Compiled;
#[cfg(test)]
pub(crate) use compiled::tests::every_shape;
pub use ir::Program;

#[inline]
fn len2<S: Real>(x: S, y: S) -> S {
    (x * x + y * y).sqrt()
}

/// Sphere of radius `r` at the origin. Exact.
#[inline(always)]
pub fn sd_sphere<V: Vector>(p: V, r: V::S) -> V::S {
    p.length() - r
}

/// Half-space `dot(p, n) <= offset` (solid opposite the unit normal `n`). Exact.
#[inline(always)]
pub fn sd_plane<V: Vector>(p: V, n: V, offset: V::S) -> V::S {
    p.dot(n) - offset
}

/// Axis-aligned box with half extents `b`. Exact.
#[inline(always)]
pub fn sd_box<V: Vector>(p: V, b: V) -> V::S {
    let q = p.abs() - b;
    let zero = V::S::lit(0.0);
    q.max_v(V::splat(zero)).length() + q.max_element().min(zero)
}

/// Box with half extents `b` whose edges are rounded by `r` (`r <= min(b)`). Exact.
#[inline(always)]
pub fn sd_round_box<V: Vector>(p: V, b: V, r: V::S) -> V::S {
    sd_box(p, b - V::splat(r)) - r
}

/// Torus in the xz-plane: ring radius `major`, tube radius `minor`. Exact.
#[inline(always)]
pub fn sd_torus<V: Vector>(p: V, major: V::S, minor: V::S) -> V::S {
    len2(len2(p.x(), p.z()) - major, p.y()) - minor
}

/// Capsule around the segment `a`–`b` (`a != b`), radius `r`. Exact.
#[inline(always)]
pub fn sd_capsule<V: Vector>(p: V, a: V, b: V, r: V::S) -> V::S {
    let pa = p - a;
    let ba = b - a;
    let h = (pa.dot(ba) / ba.dot(ba)).clamp(V::S::lit(0.0), V::S::lit(1.0));
    (pa - ba * h).length() - r
}

/// Capped cylinder about the y axis, radius `r`, half height `h`. Exact.
#[inline(always)]
pub fn sd_cylinder<V: Vector>(p: V, r: V::S, h: V::S) -> V::S {
    let zero = V::S::lit(0.0);
    let dx = len2(p.x(), p.z()) - r;
    let dy = p.y().abs() - h;
    dx.max(dy).min(zero) + len2(dx.max(zero), dy.max(zero))
}

/// Capped cone about the y axis, half height `h`, radius `r1` at y = -h and `r2` at y = +h. Exact.
#[inline(always)]
pub fn sd_capped_cone<V: Vector>(p: V, h: V::S, r1: V::S, r2: V::S) -> V::S {
    let zero = V::S::lit(0.0);
    let one = V::S::lit(1.0);
    let qx = len2(p.x(), p.z());
    let qy = p.y();
    let (k1x, k1y) = (r2, h);
    let (k2x, k2y) = (r2 - r1, V::S::lit(2.0) * h);
    let cap_r = V::S::select_lt(qy, zero, r1, r2);
    let cax = qx - qx.min(cap_r);
    let cay = qy.abs() - h;
    let t = (((k1x - qx) * k2x + (k1y - qy) * k2y) / (k2x * k2x + k2y * k2y)).clamp(zero, one);
    let cbx = qx - k1x + k2x * t;
    let cby = qy - k1y + k2y * t;
    let sign = V::S::select_lt(cbx, zero, V::S::select_lt(cay, zero, -one, one), one);
    sign * (cax * cax + cay * cay).min(cbx * cbx + cby * cby).sqrt()
}

/// A height field (terrain y = height · map(u, v) over a `size_x`×`size_z` rectangle, solid
/// down to y = −depth) as a distance bound: the larger of the slab's box distance and the
/// vertical gap scaled by `inv_norm` = 1/sqrt(1 + L²), L the largest slope. Outside the
/// rectangle the heights clamp to its edge, an extension with the same slope bound, so the
/// bound holds everywhere.
#[inline(always)]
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
#[inline]
pub fn op_union<S: Real>(a: S, b: S) -> S {
    a.min(b)
}

/// Intersection. A bound.
#[inline]
pub fn op_intersection<S: Real>(a: S, b: S) -> S {
    a.max(b)
}

/// Difference `a - b`. A bound.
#[inline]
pub fn op_difference<S: Real>(a: S, b: S) -> S {
    a.max(-b)
}

/// Polynomial smooth minimum (Quilez) with blend width `k > 0`. Inside the blend its result is
/// below `min(a, b)`, so it is no longer an exact distance. Its gradient is a convex combination
/// of the inputs' gradients, so it keeps their Lipschitz bound; hg_sdf's warning about broken
/// bounds applies to other smooth minima (the exponential and power ones).
#[inline]
pub fn op_smooth_union<S: Real>(a: S, b: S, k: S) -> S {
    let zero = S::lit(0.0);
    let h = (k - (a - b).abs()).max(zero) / k;
    a.min(b) - h * h * k * S::lit(0.25)
}

/// Smooth intersection: `-op_smooth_union(-a, -b, k)`.
#[inline]
pub fn op_smooth_intersection<S: Real>(a: S, b: S, k: S) -> S {
    -op_smooth_union(-a, -b, k)
}

/// Smooth difference `a - b`: `op_smooth_intersection(a, -b, k)`.
#[inline]
pub fn op_smooth_difference<S: Real>(a: S, b: S, k: S) -> S {
    op_smooth_intersection(a, -b, k)
}

/// Finite domain repetition: folds `p` into the cell of the nearest of `count` instances per
/// axis, spaced by `period` and centred on the origin.
#[inline]
pub fn op_repeat<V: Vector>(p: V, period: V, count: DVec3) -> V {
    let half = V::S::lit(0.5);
    let one = V::S::lit(1.0);
    let zero = V::S::lit(0.0);
    let fold = |p: V::S, s: V::S, count: f64| {
        if count <= 1.0 {
            return p;
        }
        let n = V::S::lit(count);
        let shifted = p + s * (n - one) * half;
        // floor(x + 1/2), not round(): WGSL rounds halves to even, Rust away from zero.
        let id = (shifted / s + half).floor().clamp(zero, n - one);
        shifted - s * id
    };
    V::new(
        fold(p.x(), period.x(), count.x),
        fold(p.y(), period.y(), count.y),
        fold(p.z(), period.z(), count.z),
    )
}

/// The mirrored repeat of u: u for u in [0, 1], then back down to 0 at 2, and so on.
/// Continuous, with slope ±1, so a height map tiles without seams or a larger slope.
#[inline]
pub fn mirror_repeat<S: Real>(u: S) -> S {
    let s = u - S::lit(2.0) * (u * S::lit(0.5)).floor();
    S::select_lt(S::lit(1.0), s, S::lit(2.0) - s, s)
}

/// The displacement height `amplitude · H` at the local point q, in local units, by the
/// displacement's projection (`scene::Projection`).
pub fn relief_height<V: Vector>(dp: &crate::scene::Displace, q: V) -> V::S {
    let tile = V::S::lit(dp.tile.get());
    let h = |u: V::S, v: V::S| {
        dp.map
            .bilinear(mirror_repeat(u / tile), mirror_repeat(v / tile))
    };
    let amplitude = V::S::lit(dp.amplitude.get());
    match dp.projection {
        crate::scene::Projection::Planar => amplitude * h(q.x(), q.z()),
        crate::scene::Projection::Triplanar { center, half } => {
            let [wx, wy, wz] = triplanar_weights(q - V::lit(center), half);
            let blend = wx * h(q.z(), q.y()) + wy * h(q.x(), q.z()) + wz * h(q.x(), q.y());
            amplitude * blend / (wx + wy + wz)
        }
    }
}

/// The unnormalised triplanar weights `(p_i / half_i)⁴ + δ` at `p`, relative to the box's
/// centre (`scene::Projection::Triplanar`).
pub fn triplanar_weights<V: Vector>(p: V, half: glam::DVec3) -> [V::S; 3] {
    let delta = V::S::lit(crate::scene::TRIPLANAR_DELTA);
    let weight = |x: V::S, half: f64| {
        let x = x * V::S::lit(1.0 / half);
        let x2 = x * x;
        x2 * x2 + delta
    };
    [
        weight(p.x(), half.x),
        weight(p.y(), half.y),
        weight(p.z(), half.z),
    ]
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

/// The corners k of the tetrahedron whose taps [`tetrahedral_gradient`] takes; their sum is
/// 0 and the sum of k kᵀ is 4 I.
pub const TETRAHEDRON: [[f64; 3]; 4] = [
    [1.0, -1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [-1.0, 1.0, -1.0],
    [1.0, 1.0, 1.0],
];

/// The gradient of `f` at `p` from four taps at the corners h k of a tetrahedron (Quilez's
/// normal): Σ k f(p + h k) / 4h, since Σ k kᵀ = 4 I. Exact for a linear f; otherwise off by
/// h (∂²f/∂y∂z, ∂²f/∂x∂z, ∂²f/∂x∂y) + O(h²), where central differences are off by O(h²) but
/// take six evaluations. Summed in corner order, as the GPU's `gradient` (raymarch.wgsl).
pub fn tetrahedral_gradient<V: Vector>(f: impl Fn(V) -> V::S, p: V, h: V::S) -> V {
    let mut sum = V::lit(glam::DVec3::ZERO);
    for k in TETRAHEDRON {
        let k = V::lit(glam::DVec3::from(k));
        sum = sum + k * f(p + k * h);
    }
    sum * (V::S::lit(0.25) / h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// The corners' sum is 0 and their k kᵀ sum to 4 I, which makes the four taps a gradient.
    #[test]
    fn the_tetrahedron_sums_to_four_times_the_identity() {
        let mut sum = DVec3::ZERO;
        let mut second = [[0.0f64; 3]; 3];
        for k in TETRAHEDRON {
            sum += DVec3::from(k);
            for (a, row) in second.iter_mut().enumerate() {
                for (b, cell) in row.iter_mut().enumerate() {
                    *cell += k[a] * k[b];
                }
            }
        }
        assert_eq!(sum, DVec3::ZERO);
        for (a, row) in second.iter().enumerate() {
            for (b, cell) in row.iter().enumerate() {
                assert_eq!(*cell, if a == b { 4.0 } else { 0.0 }, "({a}, {b})");
            }
        }
    }

    /// Exact on a linear field; on a quadratic one off by exactly h times the mixed second
    /// derivatives (the Taylor expansion of the four taps stops at h², and the corners' third
    /// moments vanish but for k_x k_y k_z, which sums to 4): for f = y z at p, ∇f = (0, z, y)
    /// and the taps give (h, z, y).
    #[test]
    fn the_tetrahedral_gradient_is_exact_on_planes_and_first_order_on_saddles() {
        let a = DVec3::new(0.3, -0.8, 0.52);
        let p = DVec3::new(0.7, -1.2, 2.5);
        let h = 1e-3;
        let plane = tetrahedral_gradient(|q: DVec3| a.dot(q) - 0.4, p, h);
        assert!((plane - a).length() < 1e-12, "{plane:?}");
        let saddle = tetrahedral_gradient(|q: DVec3| q.y * q.z, p, h);
        let want = DVec3::new(h, p.z, p.y);
        assert!(
            (saddle - want).length() < 1e-12,
            "{saddle:?} against {want:?}"
        );
    }

    /// The blend's share of the triplanar Lipschitz constant (docs/scene-format.md): for maps
    /// of values h_i in [0, 1], |∇ Σ w_i h_i / Σ w_i| ≤ √3 / (δ^¼ · min half). Checked by
    /// central differences at random points and corner values. The largest gradient found is
    /// 0.40 of the bound (measured), so the bound costs the march at most a factor 2.5 on the
    /// blend's share; below a third of it the derivation would have lost a factor.
    #[test]
    fn triplanar_blend_gradient_is_bounded() {
        let half = DVec3::new(0.4, 0.25, 0.3);
        let bound = 3f64.sqrt() / (crate::scene::TRIPLANAR_DELTA.powf(0.25) * half.min_element());
        let mut rng = crate::numeric::SplitMix64(17);
        let mut worst = 0.0f64;
        for _ in 0..200_000 {
            let mut r = || rng.next_f64();
            let p = DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 2.0 * half;
            let h = [r().round(), r().round(), r().round()];
            let blend = |q: DVec3| {
                let w = triplanar_weights(q, half);
                (w[0] * h[0] + w[1] * h[1] + w[2] * h[2]) / (w[0] + w[1] + w[2])
            };
            let g = gradient(blend, p, 1e-6).length();
            assert!(g <= bound * (1.0 + 1e-6), "{g} > {bound} at {p}");
            worst = worst.max(g);
        }
        assert!(
            worst >= bound / 3.0,
            "largest gradient {worst}, bound {bound}"
        );
    }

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
