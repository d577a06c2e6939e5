//! The ground truth of volumetric AO in f64, for either definition of a pipe's free length: the
//! free (Eq. 6) or first-hit fraction of the tangent sphere by dense chords, each chord's
//! crossings found exactly by bracketing the roots along it.

use glam::DVec3;

use crate::contract::FreeLength;
use crate::cpu::chord::Chord;
use crate::numeric::tangent_frame;

/// V(x) = vol(S ∩ {f ≥ 0}) / vol(S) (Eq. 6), or with [`FreeLength::FirstHit`] the part of
/// S before each chord's first hit, S the tangent sphere (centre `x + N R/2`, radius `R/2`).
/// The disk across S is cut into `chords × chords` cells of equal area (rings by √, sectors by
/// angle); each cell's chord parallel to N, walked up from the tangent plane, contributes its
/// free length, found by [`chord_free_length`], so chords that cross the surface several times
/// count exactly. Normalised by the sum of the same chords' lengths, so a fully open point
/// gives exactly 1.
pub fn ao_exact(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    chords: u32,
    definition: FreeLength,
) -> f64 {
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let (u, v) = tangent_frame(normal);
    let m = chords as usize;
    let mut free = 0.0;
    let mut total = 0.0;
    for j in 0..m {
        let rho = ((j as f64 + 0.5) / m as f64).sqrt();
        let h = r * (1.0 - rho * rho).sqrt();
        for k in 0..m {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / m as f64;
            let q = tangent_sphere_centre + (u * phi.cos() + v * phi.sin()) * (r * rho);
            free += chord_free_length(f, q, normal, h, 1e-4 * radius, definition);
            total += 2.0 * h;
        }
    }
    (free / total).clamp(0.0, 1.0)
}

/// Length of `{z ∈ [-h, h] : f(q + z a) ≥ 0}` (volume), or of its first run from `z = -h`
/// (first hit). Marches with steps of |f| (no root of a 1-Lipschitz f lies closer than |f|),
/// at least `min_step`, and bisects each sign change.
pub fn chord_free_length(
    f: &impl Fn(DVec3) -> f64,
    q: DVec3,
    a: DVec3,
    h: f64,
    min_step: f64,
    definition: FreeLength,
) -> f64 {
    let at = |z: f64| f(q + a * z);
    let mut chord = Chord::new(definition, (-h, h), h);
    let mut z = -h;
    let mut fz = at(z);
    while z < h && !chord.done() {
        let z1 = (z + fz.abs().max(min_step)).min(h);
        let f1 = at(z1);
        match (fz >= 0.0, f1 >= 0.0) {
            (true, true) => chord.piece(z1, z, z1),
            (false, false) => chord.piece(z1, z1, z1),
            (open_before, _) => {
                let root = bisect(&at, z, z1, open_before, 1e-3 * min_step);
                if open_before {
                    chord.piece(z1, z, root);
                } else {
                    chord.piece(z1, root, z1);
                }
            }
        }
        z = z1;
        fz = f1;
    }
    chord.free()
}

/// The sign change of `f` in `[lo, hi]`, where `f(lo) ≥ 0` is `open_at_lo`, to `tolerance`.
fn bisect(
    f: &impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    open_at_lo: bool,
    tolerance: f64,
) -> f64 {
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if (f(mid) >= 0.0) == open_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chord through two slabs: free length is what lies outside both, multiple crossings.
    #[test]
    fn chord_with_several_crossings() {
        // Solid where |z - 0.2| < 0.1 or |z + 0.5| < 0.05, along the z axis.
        let f = |p: DVec3| ((p.z - 0.2).abs() - 0.1).min((p.z + 0.5).abs() - 0.05);
        let free = chord_free_length(&f, DVec3::ZERO, DVec3::Z, 1.0, 1e-6, FreeLength::Volume);
        assert!((free - (2.0 - 0.2 - 0.1)).abs() < 1e-9, "{free}");
        // The first hit: free from -1 up to the lower slab's lower face at -0.55.
        let first = chord_free_length(&f, DVec3::ZERO, DVec3::Z, 1.0, 1e-6, FreeLength::FirstHit);
        assert!((first - 0.45).abs() < 1e-9, "{first}");
    }
}
