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
/// [`ao_exact_lanes`] takes a field that evaluates the packet at once.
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

/// The lanes of the f64 packets: 4, 256 bits of f64 as the f32 packets' 8, which keeps a
/// packet's vectors in registers (8 lanes of f64 spilled to memory, and ran 1.3× slower).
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
    let mut marches = Vec::with_capacity(m * m);
    let mut total = 0.0;
    for j in 0..m {
        let rho = ((j as f64 + 0.5) / m as f64).sqrt();
        let h = r * (1.0 - rho * rho).sqrt();
        for k in 0..m {
            let phi = std::f64::consts::TAU * (k as f64 + 0.5) / m as f64;
            let q = tangent_sphere_centre + (u * phi.cos() + v * phi.sin()) * (r * rho);
            marches.push(ChordMarch::new(q, normal, h, min_step, definition));
            total += 2.0 * h;
        }
    }
    let mut lengths = vec![0.0; marches.len()];
    let evaluations = drive(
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
/// at least `min_step`, and bisects each sign change ([`ChordMarch`]).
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

/// One chord's march and bisections as a state machine (`cpu::packets`): [`ChordMarch::point`]
/// is where it needs the field next, [`ChordMarch::advance`] takes it there.
#[derive(Clone, Copy, Debug)]
pub struct ChordMarch {
    q: DVec3,
    a: DVec3,
    h: f64,
    min_step: f64,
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
    /// The field at the middle of `[lo, hi]`, the march's step `z → z1` having changed sign.
    Bisect {
        lo: f64,
        hi: f64,
        open_at_lo: bool,
        z1: f64,
        f1: f64,
    },
}

impl ChordMarch {
    pub fn new(q: DVec3, a: DVec3, h: f64, min_step: f64, definition: FreeLength) -> Self {
        Self {
            q,
            a,
            h,
            min_step,
            chord: Chord::new(definition, (-h, h), h),
            z: -h,
            fz: 0.0,
            stage: Stage::Start,
        }
    }

    pub fn point(&self) -> DVec3 {
        let z = match self.stage {
            Stage::Start => -self.h,
            Stage::Step { z1 } => z1,
            Stage::Bisect { lo, hi, .. } => 0.5 * (lo + hi),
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
                (open_at_lo, _) => self.bisect(self.z, z1, open_at_lo, z1, d),
            },
            Stage::Bisect {
                lo,
                hi,
                open_at_lo,
                z1,
                f1,
            } => {
                let mid = 0.5 * (lo + hi);
                if (d >= 0.0) == open_at_lo {
                    self.bisect(mid, hi, open_at_lo, z1, f1)
                } else {
                    self.bisect(lo, mid, open_at_lo, z1, f1)
                }
            }
        }
    }

    /// Halves `[lo, hi]` until it is within the tolerance, then counts the step to z1 by the
    /// root in its middle.
    fn bisect(&mut self, lo: f64, hi: f64, open_at_lo: bool, z1: f64, f1: f64) -> Option<f64> {
        if hi - lo > 1e-3 * self.min_step {
            self.stage = Stage::Bisect {
                lo,
                hi,
                open_at_lo,
                z1,
                f1,
            };
            return None;
        }
        let root = 0.5 * (lo + hi);
        if open_at_lo {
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
        let z1 = (self.z + self.fz.abs().max(self.min_step)).min(self.h);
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
}
