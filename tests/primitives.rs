//! Every exact primitive of `sdf`, and the height field's bound, against a brute-force
//! distance, in f64: the shape's surface is sampled densely from its own parametric description
//! (faces, edges, caps), and at random points inside and outside, |sd(p)| must equal the
//! distance to the nearest sample to within the sampling's spacing (for the bound: lie between
//! that distance and the share of it the bound promises), with the sign of an independent
//! inside test. Nothing here evaluates the formulas under test.

use glam::DVec3;
use sdf_vao::numeric::SplitMix64;
use sdf_vao::sdf::{
    sd_box, sd_capped_cone, sd_capsule, sd_cylinder, sd_plane, sd_round_box, sd_sphere, sd_torus,
};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Surface samples and the spacing `delta`: no point of the surface is farther than `delta`
/// from a sample, since each grid cell is this small and within its longest edge of a corner.
struct Samples {
    points: Vec<DVec3>,
    delta: f64,
}

impl Samples {
    fn new() -> Self {
        Self {
            points: Vec::new(),
            delta: 0.0,
        }
    }

    /// A patch s(u, v) over [0, 1]², `n`×`n` cells; the spacing grows to its longest cell edge.
    fn patch(&mut self, n: usize, s: impl Fn(f64, f64) -> DVec3) {
        let at = |i: usize, j: usize| s(i as f64 / n as f64, j as f64 / n as f64);
        for i in 0..=n {
            for j in 0..=n {
                let p = at(i, j);
                self.points.push(p);
                if i < n {
                    self.delta = self.delta.max(p.distance(at(i + 1, j)));
                }
                if j < n {
                    self.delta = self.delta.max(p.distance(at(i, j + 1)));
                }
            }
        }
    }

    fn distance(&self, p: DVec3) -> f64 {
        self.points
            .iter()
            .map(|s| s.distance_squared(p))
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }
}

/// A lerp of a over [0, 1].
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + (b - a) * t
}

/// The six faces of the box [-b, b], each a patch.
fn box_faces(s: &mut Samples, b: DVec3, n: usize) {
    flat_faces(s, b, b, n);
}

/// The six faces at ±`offset` along each axis, each spanning [-extent, extent] in the other
/// two: a box's faces, or a round box's flat parts.
fn flat_faces(s: &mut Samples, offset: DVec3, extent: DVec3, n: usize) {
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            s.patch(n, |u, v| {
                let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
                let mut p = DVec3::ZERO;
                p[axis] = sign * offset[axis];
                p[i] = lerp(-extent[i], extent[i], u);
                p[j] = lerp(-extent[j], extent[j], v);
                p
            });
        }
    }
}

/// A round box of outer half extents `b` and edge radius `r`: six flat faces inset by r, twelve
/// quarter cylinders along the edges, eight sphere octants at the corners.
fn round_box_surface(s: &mut Samples, b: DVec3, r: f64, n: usize) {
    let inner = b - DVec3::splat(r);
    flat_faces(s, b, inner, n);
    for axis in 0..3 {
        // Edges along `axis`: at the four (±, ±) corners of the other two axes.
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        for si in [-1.0, 1.0] {
            for sj in [-1.0, 1.0] {
                s.patch(n, |u, v| {
                    let a = v * FRAC_PI_2;
                    let mut p = DVec3::ZERO;
                    p[axis] = lerp(-inner[axis], inner[axis], u);
                    p[i] = si * (inner[i] + r * a.cos());
                    p[j] = sj * (inner[j] + r * a.sin());
                    p
                });
            }
        }
    }
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                s.patch(n, |u, v| {
                    let (theta, phi) = (u * FRAC_PI_2, v * FRAC_PI_2);
                    let d = DVec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin());
                    DVec3::new(
                        sx * (inner.x + r * d.x),
                        sy * (inner.y + r * d.y),
                        sz * (inner.z + r * d.z),
                    )
                });
            }
        }
    }
}

/// The unit sphere's point at (u, v) ∈ [0, 1]²: longitude u, colatitude v.
fn sphere_point(u: f64, v: f64) -> DVec3 {
    let (theta, phi) = (u * TAU, v * PI);
    DVec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin())
}

/// A disc of radius `r` at height y, as a polar patch.
fn disc(s: &mut Samples, r: f64, y: f64, n: usize) {
    s.patch(n, |u, v| {
        let a = u * TAU;
        DVec3::new(r * v * a.cos(), y, r * v * a.sin())
    });
}

/// Checks `sd` against the samples at `count` random points of the box [-extent, extent]:
/// brute − δ ≤ |sd| ≤ brute, and sd < 0 exactly where `inside` (away from the surface).
fn check(
    name: &str,
    sd: impl Fn(DVec3) -> f64,
    inside: impl Fn(DVec3) -> bool,
    s: &Samples,
    extent: DVec3,
) {
    assert!(s.delta < 0.03, "{name}: spacing {}", s.delta);
    let mut rng = SplitMix64(0x5eed ^ name.len() as u64);
    let mut seen = [0, 0];
    for _ in 0..300 {
        let p = DVec3::new(
            lerp(-extent.x, extent.x, rng.next_f64()),
            lerp(-extent.y, extent.y, rng.next_f64()),
            lerp(-extent.z, extent.z, rng.next_f64()),
        );
        let (got, brute) = (sd(p), s.distance(p));
        assert!(
            got.abs() <= brute + 1e-9 && got.abs() >= brute - s.delta,
            "{name} at {p}: sd {got}, brute force {brute} (spacing {})",
            s.delta
        );
        if brute > 2.0 * s.delta {
            assert_eq!(got < 0.0, inside(p), "{name} at {p}: sd {got}");
            seen[inside(p) as usize] += 1;
        }
    }
    assert!(
        seen[0] > 10 && seen[1] > 10,
        "{name}: {seen:?} outside/inside"
    );
}

#[test]
fn sphere() {
    let r = 0.8;
    let mut s = Samples::new();
    s.patch(200, |u, v| sphere_point(u, v) * r);
    check(
        "sphere",
        |p| sd_sphere(p, r),
        |p| p.length() < r,
        &s,
        DVec3::splat(1.2),
    );
}

#[test]
fn plane() {
    // Half-space y·n ≤ 0.2 with n tilted; a patch large enough to hold every query's foot.
    let n = DVec3::new(0.3, 1.0, -0.2).normalize();
    let (t1, t2) = (n.any_orthonormal_pair().0, n.any_orthonormal_pair().1);
    let mut s = Samples::new();
    s.patch(400, |u, v| {
        n * 0.2 + t1 * lerp(-4.0, 4.0, u) + t2 * lerp(-4.0, 4.0, v)
    });
    check(
        "plane",
        |p| sd_plane(p, n, 0.2),
        |p| p.dot(n) < 0.2,
        &s,
        DVec3::splat(1.0),
    );
}

#[test]
fn boxes() {
    let b = DVec3::new(0.7, 0.4, 0.5);
    let mut s = Samples::new();
    box_faces(&mut s, b, 80);
    check(
        "box",
        |p| sd_box(p, b),
        |p| p.abs().cmplt(b).all(),
        &s,
        DVec3::splat(1.1),
    );
}

#[test]
fn round_box() {
    let (b, r) = (DVec3::new(0.7, 0.4, 0.5), 0.15);
    let mut s = Samples::new();
    round_box_surface(&mut s, b, r, 60);
    let inner = b - DVec3::splat(r);
    check(
        "round_box",
        |p| sd_round_box(p, b, r),
        |p| p.distance(p.clamp(-inner, inner)) < r,
        &s,
        DVec3::splat(1.1),
    );
}

#[test]
fn torus() {
    let (major, minor) = (0.7, 0.25);
    let mut s = Samples::new();
    s.patch(240, |u, v| {
        let (theta, phi) = (u * TAU, v * TAU);
        let ring = major + minor * phi.cos();
        DVec3::new(ring * theta.cos(), minor * phi.sin(), ring * theta.sin())
    });
    check(
        "torus",
        |p| sd_torus(p, major, minor),
        |p| (p.x.hypot(p.z) - major).powi(2) + p.y * p.y < minor * minor,
        &s,
        DVec3::new(1.1, 0.5, 1.1),
    );
}

#[test]
fn capsule() {
    let (a, b, r) = (DVec3::new(-0.4, -0.3, 0.1), DVec3::new(0.5, 0.4, -0.2), 0.3);
    let axis = (b - a).normalize();
    let (e1, e2) = axis.any_orthonormal_pair();
    let mut s = Samples::new();
    // The tube, and the two hemispheres facing away from the segment.
    s.patch(200, |u, v| {
        let t = u * TAU;
        a.lerp(b, v) + (e1 * t.cos() + e2 * t.sin()) * r
    });
    for (end, out) in [(a, -axis), (b, axis)] {
        s.patch(120, |u, v| {
            let (t, phi) = (u * TAU, v * FRAC_PI_2);
            end + (out * phi.cos() + (e1 * t.cos() + e2 * t.sin()) * phi.sin()) * r
        });
    }
    let segment_distance = |p: DVec3| {
        // The nearest point of the segment by ternary search on the convex |p − s(t)|.
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..200 {
            let (m1, m2) = (lerp(lo, hi, 1.0 / 3.0), lerp(lo, hi, 2.0 / 3.0));
            if p.distance(a.lerp(b, m1)) < p.distance(a.lerp(b, m2)) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        p.distance(a.lerp(b, 0.5 * (lo + hi)))
    };
    check(
        "capsule",
        |p| sd_capsule(p, a, b, r),
        |p| segment_distance(p) < r,
        &s,
        DVec3::splat(1.0),
    );
}

/// A solid of revolution about the y axis from radius `r1` at y = −h to `r2` at y = +h: its
/// side and its two caps.
fn frustum_surface(s: &mut Samples, h: f64, r1: f64, r2: f64) {
    s.patch(200, |u, v| {
        let a = u * TAU;
        let radius = lerp(r1, r2, v);
        DVec3::new(radius * a.cos(), lerp(-h, h, v), radius * a.sin())
    });
    disc(s, r1, -h, 200);
    disc(s, r2, h, 200);
}

#[test]
fn cylinder() {
    let (r, h) = (0.5, 0.6);
    let mut s = Samples::new();
    frustum_surface(&mut s, h, r, r);
    check(
        "cylinder",
        |p| sd_cylinder(p, r, h),
        |p| p.x.hypot(p.z) < r && p.y.abs() < h,
        &s,
        DVec3::new(0.9, 1.0, 0.9),
    );
}

#[test]
fn capped_cone() {
    let (h, r1, r2) = (0.5, 0.6, 0.2);
    let mut s = Samples::new();
    frustum_surface(&mut s, h, r1, r2);
    check(
        "capped_cone",
        |p| sd_capped_cone(p, h, r1, r2),
        |p| p.y.abs() < h && p.x.hypot(p.z) < lerp(r1, r2, (p.y + h) / (2.0 * h)),
        &s,
        DVec3::new(1.0, 0.9, 1.0),
    );
}

/// The height field's solid, {|x| ≤ sx/2, |z| ≤ sz/2, −depth ≤ y ≤ height · h(u, v)}, is not an
/// exact distance but a bound: with k = √(1 + L²), L the largest slope of its surface,
/// (d − δ)/k ≤ |f| ≤ d over its footprint and (d − δ)/(1 + k) ≤ |f| beside it, for the
/// brute-force distance d to a sampling of its boundary (top surface, four walls, bottom) of
/// spacing δ, with the sign of the inside test. The heights
/// here are bilinear between the map's samples, written out independently of `HeightMap`.
#[test]
fn heightfield_is_a_bound() {
    use sdf_vao::heightmap::HeightMap;
    let (w, h) = (9u32, 7u32);
    let samples: Vec<f32> = (0..h)
        .flat_map(|j| {
            (0..w)
                .map(move |i| (0.5 + 0.4 * (1.3 * i as f64).sin() * (0.9 * j as f64).cos()) as f32)
        })
        .collect();
    let map = HeightMap {
        width: w,
        height: h,
        samples: samples.clone().into(),
    };
    let (sx, sz, height, depth) = (1.6, 1.2, 0.5, 0.3);
    // The bilinear height at (u, v) ∈ [0, 1]², sample (i, j) at (i / (w − 1), j / (h − 1)).
    let bilinear = |u: f64, v: f64| {
        let (tx, ty) = (
            u.clamp(0.0, 1.0) * (w - 1) as f64,
            v.clamp(0.0, 1.0) * (h - 1) as f64,
        );
        let (i, j) = ((tx as u32).min(w - 2), (ty as u32).min(h - 2));
        let (fx, fy) = (tx - i as f64, ty - j as f64);
        let at = |a: u32, b: u32| samples[(b * w + a) as usize] as f64;
        let top = at(i, j) * (1.0 - fx) + at(i + 1, j) * fx;
        let bottom = at(i, j + 1) * (1.0 - fx) + at(i + 1, j + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    };
    let surface = |u: f64, v: f64| height * bilinear(u, v);
    let mut s = Samples::new();
    s.patch(120, |u, v| {
        DVec3::new(
            lerp(-sx / 2.0, sx / 2.0, u),
            surface(u, v),
            lerp(-sz / 2.0, sz / 2.0, v),
        )
    });
    s.patch(100, |u, v| {
        DVec3::new(
            lerp(-sx / 2.0, sx / 2.0, u),
            -depth,
            lerp(-sz / 2.0, sz / 2.0, v),
        )
    });
    for edge in [0.0, 1.0] {
        s.patch(160, |u, t| {
            DVec3::new(
                lerp(-sx / 2.0, sx / 2.0, u),
                lerp(-depth, surface(u, edge), t),
                lerp(-sz / 2.0, sz / 2.0, edge),
            )
        });
        s.patch(160, |v, t| {
            DVec3::new(
                lerp(-sx / 2.0, sx / 2.0, edge),
                lerp(-depth, surface(edge, v), t),
                lerp(-sz / 2.0, sz / 2.0, v),
            )
        });
    }
    assert!(s.delta < 0.03, "spacing {}", s.delta);
    let field = sdf_vao::scene::Heightfield::new(
        [
            sdf_vao::scene::Length::new(sx).unwrap(),
            sdf_vao::scene::Length::new(sz).unwrap(),
        ],
        sdf_vao::scene::Length::new(height).unwrap(),
        sdf_vao::scene::Length::new(depth).unwrap(),
        map.clone(),
    );
    let k = (1.0 + field.lipschitz * field.lipschitz).sqrt();
    let inside = |p: DVec3| {
        p.x.abs() <= sx / 2.0
            && p.z.abs() <= sz / 2.0
            && p.y >= -depth
            && p.y <= surface(p.x / sx + 0.5, p.z / sz + 0.5)
    };
    let mut rng = SplitMix64(0x4e1f);
    let mut seen = [0, 0];
    for _ in 0..300 {
        let p = DVec3::new(
            lerp(-1.1, 1.1, rng.next_f64()),
            lerp(-0.6, 0.8, rng.next_f64()),
            lerp(-0.9, 0.9, rng.next_f64()),
        );
        let got = sdf_vao::sdf::sd_heightfield(p, sx, sz, height, depth, 1.0 / k, &map);
        let brute = s.distance(p);
        // Over the footprint the vertical drop to the surface, at most k |f|, bounds d; beside
        // it, the way to the footprint's edge (at most |f|) and then down or up to its surface
        // (at most k |f|): (1 + k) |f|.
        let over = p.x.abs() <= sx / 2.0 && p.z.abs() <= sz / 2.0;
        let slack = if over { k } else { 1.0 + k };
        assert!(
            got.abs() <= brute + 1e-9 && got.abs() >= (brute - s.delta) / slack,
            "at {p}: f {got}, brute force {brute} (spacing {}, k {k})",
            s.delta
        );
        if brute > 2.0 * s.delta {
            assert_eq!(got < 0.0, inside(p), "at {p}: f {got}");
            seen[inside(p) as usize] += 1;
        }
    }
    assert!(seen[0] > 10 && seen[1] > 10, "{seen:?} outside/inside");
}
