//! The ground truth of volumetric AO in f64, for either definition of a pipe's free length: the
//! free (Eq. 6) or first-hit fraction of the tangent sphere by dense chords, each chord's
//! crossings found exactly by bracketing the roots along it.

use glam::DVec3;

use crate::contract::FreeLength;
use crate::cpu::chord::Chord;
use crate::cpu::packets::{PacketField, drive, lane_by_lane};
use crate::numeric::tangent_frame;

/// V(x) = vol(S ∩ {f ≥ 0}) / vol(S) (Eq. 6), or with [`FreeLength::FirstHit`] the part of
/// S before each chord's first hit, S the tangent sphere (centre `x + N R/2`, radius `R/2`).
/// The disk across S is cut into `chords × chords` cells of equal area (rings by √, sectors by
/// angle); each cell's chord parallel to N, walked up from the tangent plane, contributes its
/// free length, found by [`chord_free_length`], so chords that cross the surface several times
/// count exactly. Normalised by the sum of the same chords' lengths, so a fully open point
/// gives exactly 1. The chords march a packet at a time on the scalar field `f`, lane by lane;
/// [`ao_exact_lanes`] takes a field that evaluates the packet at once. No chord is marched
/// through the free ball about the sphere's centre, and none at all where it holds the sphere.
pub fn ao_exact(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    chords: u32,
    definition: FreeLength,
) -> f64 {
    ao_exact_lanes(&lane_by_lane(f), x, normal, radius, chords, definition).0
}

/// The lanes of the f64 packets. The table's `exact` at 160×120 (2026-12-24, release, 2 cores)
/// took 7.6 s a frame on 4 lanes, 6.4 s on 8 and 6.5 s on 16.
pub const LANES: usize = 16;

/// [`ao_exact`] on a field of packets (`cpu::packets::drive`): the same chords, each march
/// bitwise the scalar one, summed in the same order; with the evaluations the chords took.
pub fn ao_exact_lanes(
    field: &impl PacketField<DVec3, LANES>,
    x: DVec3,
    normal: DVec3,
    radius: f64,
    chords: u32,
    definition: FreeLength,
) -> (f64, u64) {
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let (u, v) = tangent_frame(normal);
    let m = chords as usize;
    let min_step = 1e-4 * radius;
    // The free ball about the sphere's centre: f is 1-Lipschitz, so no surface lies within
    // f(c) of c. Where it holds the whole sphere, V is 1 without a chord; else each chord is
    // free where it runs inside the ball, and marches only the rest (ChordMarch's free span).
    // The ball is taken 1e-9 R smaller, far beyond f64's rounding of f at these coordinates,
    // so that f at the span's ends is not rounded below 0.
    let live: [bool; LANES] = std::array::from_fn(|i| i == 0);
    let centre = field.eval(&[tangent_sphere_centre; LANES], &live, &mut field.memory())[0];
    if centre >= r {
        return (1.0, 1);
    }
    let ball = centre - 1e-9 * radius;
    // Each ring's radius and half chord, and each sector's direction, computed once.
    let rings: Vec<(f64, f64)> = (0..m)
        .map(|j| {
            let rho = ((j as f64 + 0.5) / m as f64).sqrt();
            (rho, r * (1.0 - rho * rho).sqrt())
        })
        .collect();
    let sectors: Vec<DVec3> = (0..m)
        .map(|k| {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / m as f64;
            u * phi.cos() + v * phi.sin()
        })
        .collect();
    // Summed chord by chord, in the chords' order, as the free lengths are below.
    let mut total = 0.0;
    for &(_, h) in &rings {
        for _ in 0..m {
            total += 2.0 * h;
        }
    }
    // Made as the packets take them, not held all at once.
    let marches = rings.iter().flat_map(|&(rho, h)| {
        let offset = r * rho;
        let span = if ball > offset {
            (ball * ball - offset * offset).sqrt()
        } else {
            0.0
        };
        sectors.iter().map(move |&dir| {
            let q = tangent_sphere_centre + dir * offset;
            ChordMarch::new(q, normal, h, min_step, definition).free_within(span)
        })
    });
    let mut lengths = vec![0.0; m * m];
    let evaluations = 1 + drive(
        field,
        marches,
        ChordMarch::point,
        ChordMarch::advance,
        |i, free| lengths[i] = free,
    );
    let free: f64 = lengths.iter().sum();
    ((free / total).clamp(0.0, 1.0), evaluations)
}

/// Length of `{z ∈ [-h, h] : f(q + z a) ≥ 0}` (volume), or of its first run from `z = -h`
/// (first hit). Marches with steps of |f| (no root of a 1-Lipschitz f lies closer than |f|),
/// at least `min_step`, and narrows each sign change to 1e-3 of that ([`ChordMarch`]).
#[cfg(test)]
pub fn chord_free_length(
    f: &impl Fn(DVec3) -> f64,
    q: DVec3,
    a: DVec3,
    h: f64,
    min_step: f64,
    definition: FreeLength,
) -> f64 {
    let mut march = ChordMarch::new(q, a, h, min_step, definition);
    loop {
        if let Some(free) = march.advance(f(march.point())) {
            return free;
        }
    }
}

/// One chord's march and root brackets as a state machine (`cpu::packets`): [`ChordMarch::point`]
/// is where it needs the field next, [`ChordMarch::advance`] takes it there.
#[derive(Clone, Copy, Debug)]
pub struct ChordMarch {
    q: DVec3,
    a: DVec3,
    h: f64,
    min_step: f64,
    /// `[-span, span]` is known free (the ball about the sphere's centre): a step that reaches
    /// it goes on to its far end.
    span: f64,
    chord: Chord<f64>,
    /// The last point marched to, and the field there.
    z: f64,
    fz: f64,
    stage: Stage,
}

#[derive(Clone, Copy, Debug)]
enum Stage {
    /// The field at z = −h, where the walk starts.
    Start,
    /// The field at the next point of the march.
    Step { z1: f64 },
    /// The field inside `[lo, hi]` (f there `flo` and `fhi`), where the march's step `z → z1`
    /// changed sign ([`Bracket`]).
    Refine { bracket: Bracket, z1: f64, f1: f64 },
}

/// A sign change of f in `[lo, hi]`, narrowed to the tolerance by secant steps that each land
/// just across the root from the end that moved last, so that a field straight at this scale
/// (the bracket is at most `min_step` wide: a step of |f| cannot cross a surface of a
/// 1-Lipschitz f) is bracketed within two evaluations, where halving took ten. Where the same
/// end moves twice running, the secant is not converging and the next point halves the bracket,
/// so it halves at least every three evaluations whatever the field.
#[derive(Clone, Copy, Debug)]
struct Bracket {
    lo: f64,
    flo: f64,
    hi: f64,
    fhi: f64,
    /// f(lo) ≥ 0: the chord is open at lo.
    open_at_lo: bool,
    /// Which end the last evaluation moved (−1 lo, +1 hi, 0 none yet), and whether the next
    /// point halves the bracket.
    moved: i8,
    halve: bool,
}

impl Bracket {
    /// Where f is evaluated next, within the bracket by a quarter of the tolerance at least.
    fn point(&self, tol: f64) -> f64 {
        let mid = 0.5 * (self.lo + self.hi);
        if self.halve || self.fhi == self.flo {
            return mid;
        }
        let secant = self.lo - self.flo * (self.hi - self.lo) / (self.fhi - self.flo);
        let across = 0.5 * tol * f64::from(-self.moved);
        let inner = 0.25 * tol;
        let z = secant + across;
        if z.is_finite() {
            z.clamp(self.lo + inner, self.hi - inner)
        } else {
            mid
        }
    }

    /// The bracket with f(z) = d.
    fn narrowed(self, z: f64, d: f64) -> Self {
        let (lo, flo, hi, fhi, moved) = if (d >= 0.0) == self.open_at_lo {
            (z, d, self.hi, self.fhi, -1)
        } else {
            (self.lo, self.flo, z, d, 1)
        };
        Self {
            lo,
            flo,
            hi,
            fhi,
            moved,
            halve: !self.halve && moved == self.moved,
            ..self
        }
    }
}

impl ChordMarch {
    pub fn new(q: DVec3, a: DVec3, h: f64, min_step: f64, definition: FreeLength) -> Self {
        Self {
            q,
            a,
            h,
            min_step,
            span: 0.0,
            chord: Chord::new(definition, (-h, h), h),
            z: -h,
            fz: 0.0,
            stage: Stage::Start,
        }
    }

    /// This march with `[-span, span]` known free.
    pub fn free_within(self, span: f64) -> Self {
        Self { span, ..self }
    }

    pub fn point(&self) -> DVec3 {
        let z = match self.stage {
            Stage::Start => -self.h,
            Stage::Step { z1 } => z1,
            Stage::Refine { bracket, .. } => bracket.point(self.tolerance()),
        };
        self.q + self.a * z
    }

    /// Takes the field at [`ChordMarch::point`]: `Some` with the free length once the chord
    /// is walked.
    pub fn advance(&mut self, d: f64) -> Option<f64> {
        match self.stage {
            Stage::Start => {
                self.fz = d;
                self.next_step()
            }
            Stage::Step { z1 } => match (self.fz >= 0.0, d >= 0.0) {
                (true, true) => {
                    self.chord.piece(z1, self.z, z1);
                    self.arrive(z1, d)
                }
                (false, false) => {
                    self.chord.piece(z1, z1, z1);
                    self.arrive(z1, d)
                }
                (open_at_lo, _) => self.refine(
                    Bracket {
                        lo: self.z,
                        flo: self.fz,
                        hi: z1,
                        fhi: d,
                        open_at_lo,
                        moved: 0,
                        halve: false,
                    },
                    z1,
                    d,
                ),
            },
            Stage::Refine { bracket, z1, f1 } => {
                let z = bracket.point(self.tolerance());
                self.refine(bracket.narrowed(z, d), z1, f1)
            }
        }
    }

    /// The width to which a sign change is narrowed: 1e-3 of the least step.
    fn tolerance(&self) -> f64 {
        1e-3 * self.min_step
    }

    /// Narrows the bracket until it is within the tolerance, then counts the step to z1 by the
    /// root in its middle.
    fn refine(&mut self, bracket: Bracket, z1: f64, f1: f64) -> Option<f64> {
        if bracket.hi - bracket.lo > self.tolerance() {
            self.stage = Stage::Refine { bracket, z1, f1 };
            return None;
        }
        let root = 0.5 * (bracket.lo + bracket.hi);
        if bracket.open_at_lo {
            self.chord.piece(z1, self.z, root);
        } else {
            self.chord.piece(z1, root, z1);
        }
        self.arrive(z1, f1)
    }

    /// The march has reached z1, with the field f1 there.
    fn arrive(&mut self, z1: f64, f1: f64) -> Option<f64> {
        self.z = z1;
        self.fz = f1;
        self.next_step()
    }

    /// The next step by |f|, at least `min_step`, or the free length at the chord's end.
    fn next_step(&mut self) -> Option<f64> {
        if self.z >= self.h || self.chord.done() {
            return Some(self.chord.free());
        }
        let mut z1 = self.z + self.fz.abs().max(self.min_step);
        // Free up to the step's end and on the span, so free to the span's far end: the field
        // is taken there next, at least 0 (and its end counted by the sign, as any step's).
        if self.fz >= 0.0 && z1 >= -self.span && self.z < self.span {
            z1 = z1.max(self.span);
        }
        let z1 = z1.min(self.h);
        self.stage = Stage::Step { z1 };
        None
    }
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

    /// One chord's free length with `[-span, span]` known free, and the evaluations it took.
    fn march(f: &impl Fn(DVec3) -> f64, span: f64, definition: FreeLength) -> (f64, u32) {
        let mut march = ChordMarch::new(DVec3::ZERO, DVec3::Z, 1.0, 1e-6, definition);
        march = march.free_within(span);
        let mut evaluations = 0;
        loop {
            evaluations += 1;
            if let Some(free) = march.advance(f(march.point())) {
                return (free, evaluations);
            }
        }
    }

    /// The free ball about the centre changes a chord's answer by no more than the tolerance,
    /// and saves evaluations: a chord from just above a floor up into a slab, and a post beside
    /// its middle that keeps the march's steps short there.
    #[test]
    fn a_known_free_span_is_not_marched() {
        let f = |p: DVec3| {
            let floor = p.z + 1.0 + 1e-4;
            let slab = (p.z - 0.8).abs() - 0.05;
            let post = (p.x - 0.5).hypot(p.z) - 0.2;
            floor.min(slab).min(post)
        };
        let ball = f(DVec3::ZERO) - 1e-9;
        for definition in FreeLength::ALL {
            let (without, slow) = march(&f, 0.0, definition);
            let (with, fast) = march(&f, ball, definition);
            assert!(
                (with - without).abs() < 1e-9,
                "{definition:?}: {with} against {without}"
            );
            assert!(
                fast < slow,
                "{definition:?}: {fast} evaluations against {slow}"
            );
        }
        // An open plane holds the whole sphere in the ball: 1 exactly, for one evaluation.
        let plane = |p: DVec3| p.y;
        let (v, evaluations) = ao_exact_lanes(
            &lane_by_lane(&plane),
            DVec3::ZERO,
            DVec3::Y,
            1.0,
            16,
            FreeLength::Volume,
        );
        assert_eq!((v, evaluations), (1.0, 1));
    }

    /// Narrows `[lo, hi]` (a sign change of f) to `tol`: the root found and the evaluations.
    fn narrow(f: impl Fn(f64) -> f64, lo: f64, hi: f64, tol: f64) -> (f64, u32) {
        let mut b = Bracket {
            lo,
            flo: f(lo),
            hi,
            fhi: f(hi),
            open_at_lo: f(lo) >= 0.0,
            moved: 0,
            halve: false,
        };
        let mut evaluations = 0;
        while b.hi - b.lo > tol {
            let z = b.point(tol);
            assert!(b.lo < z && z < b.hi, "{z} outside {b:?}");
            b = b.narrowed(z, f(z));
            evaluations += 1;
        }
        (0.5 * (b.lo + b.hi), evaluations)
    }

    /// A straight field is bracketed in two evaluations, where halving 1e-4 to 1e-7 takes ten;
    /// a curved one, and one whose secant lands far from the root, still within three
    /// evaluations a halving; each root within the tolerance of the true one.
    #[test]
    fn sign_changes_narrow_by_secants_and_halvings() {
        let tol = 1e-7;
        for root in [1e-9, 0.3e-4, 0.77e-4, 1e-4 - 1e-9] {
            for slope in [1.0, -0.4] {
                let (z, n) = narrow(|z| slope * (z - root), 0.0, 1e-4, tol);
                assert!((z - root).abs() <= tol, "root {root}: {z}");
                assert!(n <= 2, "straight field, root {root}: {n} evaluations");
            }
        }
        let halvings = (1e-4f64 / tol).log2().ceil() as u32;
        let curved: [(&dyn Fn(f64) -> f64, f64); 3] = [
            (&|z| (z - 0.61e-4).powi(3), 0.61e-4),
            (
                &|z| (z - 0.2e-4).abs().sqrt() * (z - 0.2e-4).signum(),
                0.2e-4,
            ),
            // Flat, then steep: the secant from the flat end lands far from the root.
            (&|z| if z < 0.9e-4 { -1e-9 } else { z - 0.9e-4 }, 0.9e-4),
        ];
        for (f, root) in curved {
            let (z, n) = narrow(f, 0.0, 1e-4, tol);
            assert!((z - root).abs() <= tol, "root {root}: {z}");
            assert!(n <= 3 * halvings, "root {root}: {n} evaluations");
        }
    }
}
