//! The height-field factor of the volumetric estimator: the CPU twin of
//! `wgsl/ao_heightfield.wgsl`.
//!
//! The scene's free space is the intersection of its objects' free spaces, so its
//! characteristic function is the product of theirs (the paper combines the z-buffer's and a
//! height field's this way). The volumetric estimator takes each top-level height field as its
//! own factor: per pipe, the free part of the chord is the intersection of the part the rest of
//! the scene leaves (by the Taylor step) with the part each height field leaves, read straight
//! from its heights where the pipe runs along its up axis.

use glam::Vec3;

use crate::cpu::pipes::pipe_free_interval;
use crate::scene::{Heightfield, Object, Shape};
use crate::sdf::sd_heightfield;

/// |a · up| at or above this counts as a pipe along the height field's up axis, read directly.
/// Below it the pipe leans by more than 0.8°, and over a chord of length R its foot moves by
/// more than 1.4% of R, so it is stepped by Taylor like any other surface.
pub const UP_PARALLEL: f32 = 0.9999;

/// The free part of the chord `z ∈ [-h, h]` through the local point `p` along the local unit
/// axis `a` that the height field leaves, in local units. Along the up axis the crossing is
/// read from the heights, `z* = (height · map(u, v) − p_y) / a_y`, free above it; a pipe outside
/// the rectangle meets no terrain. Otherwise a Taylor step on the height field's distance bound,
/// with a central difference of step `delta`.
pub fn heightfield_free(p: Vec3, a: Vec3, h: f32, hf: &Heightfield, delta: f32) -> (f32, f32) {
    let (sx, sz) = (hf.size[0].get() as f32, hf.size[1].get() as f32);
    let height = hf.height.get() as f32;
    if a.y.abs() >= UP_PARALLEL {
        let u = p.x / sx + 0.5;
        let v = p.z / sz + 0.5;
        if !((0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)) {
            return (-h, h);
        }
        let z = ((height * hf.map.bilinear(u, v) - p.y) / a.y).clamp(-h, h);
        return if a.y > 0.0 { (z, h) } else { (-h, z) };
    }
    let inv_norm = (1.0 / (1.0 + hf.lipschitz * hf.lipschitz).sqrt()) as f32;
    let depth = hf.depth.get() as f32;
    let d = |q: Vec3| sd_heightfield(q, sx, sz, height, depth, inv_norm, &hf.map);
    let f = d(p);
    let g = (d(p + a * delta) - d(p - a * delta)) / (2.0 * delta);
    pipe_free_interval(f, g, h, crate::contract::PARALLEL_EPS)
}

/// The free part of the world chord `[-h, h]` through `q` along `axis` that every height-field
/// factor in `factors` leaves: the intersection of each one's, found in its local frame.
/// `delta` is the difference step in world units. Also returns the number of distance
/// evaluations it made.
pub fn height_fields_free(
    factors: &[Object],
    q: Vec3,
    axis: Vec3,
    h: f32,
    delta: f32,
) -> ((f32, f32), u64) {
    let (mut lo, mut hi) = (-h, h);
    let mut evals = 0;
    for o in factors {
        let Shape::Heightfield(hf) = &o.shape else {
            continue;
        };
        let t = &o.transform;
        let [r0, r1, r2] = t.inverse_rotation_rows.map(|r| r.as_vec3());
        let rotate = |v: Vec3| Vec3::new(r0.dot(v), r1.dot(v), r2.dot(v));
        let p = rotate(q - t.translate.as_vec3());
        let a = rotate(axis);
        let (l, u) = if t.scale.get() == 1.0 {
            heightfield_free(p, a, h, hf, delta)
        } else {
            let inv = (1.0 / t.scale.get()) as f32;
            let s = t.scale.get() as f32;
            let (l, u) = heightfield_free(p * inv, a, h * inv, hf, delta * inv);
            (l * s, u * s)
        };
        evals += if a.y.abs() >= UP_PARALLEL { 1 } else { 3 };
        lo = lo.max(l);
        hi = hi.min(u);
    }
    ((lo, hi), evals)
}
