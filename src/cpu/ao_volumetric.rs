//! Volumetric AO by pipes through the tangent sphere (Eqs. 7–8), in f32: the CPU twin of
//! `wgsl/ao_volumetric.wgsl`.

use glam::Vec3;

use crate::contract::TARGET_BATCH;
use crate::contract::samples::DiskStrata;
use crate::contract::{Derivative, FreeLength, Jitter, Normalization};
use crate::cpu::chord::Chord;
use crate::cpu::decorrelate::{PixelSamples, shifted_disk_point, turn};
use crate::cpu::pipe_models::{ModelChoice, PipeField, PipeWalk, pipe_free};
use crate::cpu::pipes::{free_length_beyond, pipe_at, pipe_error_estimate, pipe_openness};
use crate::dual::{Dual, DualVec};
use crate::lanes::{Lanes, LanesVec};
use crate::numeric::tangent_frame;

/// The free length Δz of one pipe's chord `z ∈ [-h, h]` under the linear model
/// `f(q + z a) ≈ f + z g` of Eq. 7, with `g = ∂f/∂z` at the pipe's centre.
///
/// - `g < 0`: free for `z ≤ z*`, Δz = clamp(z*, -h, h) + h (the paper's cases A, B, C);
/// - `g > 0`: free for `z ≥ z*`, Δz = h - clamp(z*, -h, h);
/// - `|g| < parallel_eps`: the pipe runs along the surface; it is free (2h) or solid (0) by the
///   sign of f, and nothing is divided.
pub fn pipe_free_length(f: f32, g: f32, h: f32, parallel_eps: f32) -> f32 {
    if g.abs() < parallel_eps {
        return if f >= 0.0 { 2.0 * h } else { 0.0 };
    }
    // The Taylor estimate of the crossing, z* = -f / (∂f/∂z).
    free_length_beyond(-f / g, g, h)
}

/// f(p) and ∂f/∂z along an axis from one evaluation of the scene on dual numbers.
pub type ValueAndSlope<'a> = &'a (dyn Fn(Vec3, Vec3) -> (f32, f32) + 'a);

/// The lanes of a packet of a pixel's pipes.
pub const PIPE_LANES: usize = 8;

/// [`ValueAndSlope`] on a packet of points (`cpu::packets`), each a point and the axis as a
/// dual vector, and how to count the evaluations the pipes took.
#[derive(Clone, Copy)]
pub struct PacketSlope<'a> {
    pub eval: &'a (dyn Fn(LanesVec<Dual, PIPE_LANES>) -> Lanes<Dual, PIPE_LANES> + 'a),
    pub count: &'a (dyn Fn(u64) + 'a),
}

/// The free part `(lo, hi)` of the chord `[-h, h]` through q along the axis that the scene's
/// other factors leave (its height fields, see `cpu::ao_heightfield`), given q, the axis, h and
/// the difference step.
pub type OtherFactors<'a> = &'a (dyn Fn(Vec3, Vec3, f32, f32) -> (f32, f32) + 'a);

/// The pipe set of one shaded point: its disk positions as the pixel turns and shifts them, and
/// the estimator's constants.
#[derive(Clone, Copy)]
pub struct PipeSet<'a> {
    /// Points (x_i, y_i) in the unit disk.
    pub disk: &'a [[f32; 2]],
    /// How the pixel turns the disk about the axis, and shifts it where `strata` is given.
    pub jitter: Jitter,
    /// The per-pixel pattern: `disk`'s directions and lattice areas, which the jitter shifts
    /// (`cpu::decorrelate::PixelSamples::disk_point`).
    pub strata: Option<&'a DiskStrata>,
    pub normalization: Normalization,
    pub derivative_step: f32,
    /// The step is at least this times the pipe centre's distance from the origin (the camera,
    /// in the renderer's camera-relative coordinates).
    pub derivative_step_per_distance: f32,
    pub parallel_eps: f32,
    pub derivative: Derivative,
    /// Which part of a chord counts as open.
    pub definition: FreeLength,
    /// The pipe model, its budget and (for Taylor) its Newton steps.
    pub model: ModelChoice,
    /// The scene on dual numbers, for [`Derivative::Analytic`]; without it the analytic
    /// derivative falls back to the central difference.
    pub analytic: Option<ValueAndSlope<'a>>,
    /// The same on packets: where given, the models that run on packets
    /// ([`PipeWalk`]) walk the pixel's pipes `PIPE_LANES` at a time, bitwise as one by one.
    pub analytic_lanes: Option<PacketSlope<'a>>,
    /// The other factors of the product of characteristic functions; `f` is then the distance
    /// to the rest of the scene.
    pub other_factors: Option<OtherFactors<'a>>,
    /// The target-error mode: pipes are taken a batch at a time from `disk` (a progressive
    /// set) until the estimate of V's error ([`pipe_error_estimate`]) is at most this.
    pub target_error: Option<f32>,
    /// The share of the tangent sphere outside the free ball about its centre
    /// ([`unseen_share`](crate::cpu::pipes::unseen_share)): a sphere where it is at most the
    /// target error (or `contract::OPEN_SPHERE_UNSEEN`) takes no pipe, and the target-error
    /// mode charges it to pipes that all came out open; 1, trusting nothing, unless the caller
    /// knows the ball.
    pub unseen: f32,
}

impl<'a> PipeSet<'a> {
    /// The pipes of `params` (its normalisation, derivative, steps and thresholds) through
    /// `disk`, turned by `rotation`.
    pub fn new(
        params: &crate::contract::AoParams,
        disk: &'a [[f32; 2]],
        rotation: [f32; 2],
    ) -> Self {
        Self {
            disk,
            jitter: Jitter {
                rotation,
                shift: [0.0, 0.0],
            },
            strata: None,
            normalization: params.normalization,
            derivative_step: params.derivative_step,
            derivative_step_per_distance: params.derivative_step_per_distance,
            parallel_eps: params.parallel_eps,
            derivative: params.derivative,
            definition: params.free_length,
            model: ModelChoice {
                model: params.pipe_model,
                steps: params.pipe_steps,
                newton_steps: params.newton_steps,
                leaf_half: params.pipe_leaf_half,
            },
            analytic: None,
            analytic_lanes: None,
            other_factors: None,
            target_error: params.target_error,
            unseen: 1.0,
        }
    }

    /// The pipes of `params` through its sample set as the pixel with `jitter` takes it.
    pub fn for_pixel(params: &'a crate::contract::AoParams, jitter: Jitter) -> Self {
        let samples = PixelSamples::new(params, jitter);
        Self {
            jitter,
            strata: samples.shifted.then_some(&params.samples.strata),
            ..Self::new(params, &params.samples.disk, jitter.rotation)
        }
    }

    /// Disk point i as this pixel takes it. GPU twin: `disk_point` (`wgsl/samples_*.wgsl`).
    pub fn disk_point(&self, i: usize) -> [f32; 2] {
        match self.strata {
            None => turn(self.disk[i], self.jitter.rotation),
            Some(s) => shifted_disk_point(s, i, &self.jitter),
        }
    }
}

/// Volumetric AO V(x) ≈ free fraction of the tangent sphere S, centre `x + N R/2`, radius
/// `R/2` (Eq. 6), estimated with n pipes parallel to `axis` (Eqs. 7–8). Each pipe's free part is
/// found by `pipes.model` (the paper's: one Taylor step z* = -f/(∂f/∂z)) and counted by
/// `pipes.definition`. The result is normalised by [`Normalization`] and clamped to [0, 1].
pub fn ao_volumetric(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    normal: Vec3,
    axis: Vec3,
    radius: f32,
    pipes: &PipeSet,
) -> f32 {
    ao_volumetric_bent(f, x, normal, axis, radius, pipes).0
}

/// [`ao_volumetric`] and the bent normal: the direction from x to the free volume's centroid,
/// estimated as N r plus how far the free parts' centroid lies from the chords' centroid, so
/// that an open point gets exactly N whatever the sample set's asymmetry.
pub fn ao_volumetric_bent(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    normal: Vec3,
    axis: Vec3,
    radius: f32,
    pipes: &PipeSet,
) -> (f32, Vec3) {
    let v = ao_volumetric_pipes(f, x, normal, axis, radius, pipes);
    (v.openness, v.bent)
}

/// What the volumetric estimator found at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumetricAo {
    /// V, clamped to [0, 1].
    pub openness: f32,
    pub bent: Vec3,
    /// The pipes it took: all of them, or in the target-error mode those up to the batch where
    /// the standard error fell to the target (`pipes_taken` of the WGSL twin).
    pub pipes_taken: usize,
    /// The estimate of V's error from the pipes ([`pipe_error_estimate`]); 0 outside the
    /// target-error mode, which does not keep the sums it needs.
    pub error_estimate: f32,
}

/// [`ao_volumetric_bent`] with the pipes it took and its error estimate. In the target-error
/// mode a tangent sphere whose `unseen` share is within the target is open without a pipe; else
/// pipes are added `TARGET_BATCH` at a time, at least two batches, until the estimate of V's
/// error is at most the target or the disk's points run out. GPU twin: `ao_volumetric` with
/// `volumetric_pipes` from `wgsl/pipes_fixed.wgsl` or `wgsl/pipes_target.wgsl`.
pub fn ao_volumetric_pipes(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    normal: Vec3,
    axis: Vec3,
    radius: f32,
    pipes: &PipeSet,
) -> VolumetricAo {
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let (u, v) = tangent_frame(axis);
    // The chords are walked from their end on the tangent-plane side (the first hit's start).
    let walk = if axis.dot(normal) >= 0.0 { axis } else { -axis };
    let value_and_slope = |p: Vec3, a: Vec3| value_and_slope(f, p, a, pipes);
    let field = PipeField {
        value: f,
        value_and_slope: &value_and_slope,
        parallel_eps: pipes.parallel_eps,
        slope_with_value: pipes.derivative == Derivative::Analytic && pipes.analytic.is_some(),
    };
    let mut free = 0.0f32;
    let mut chords = 0.0f32;
    let mut free_moment = Vec3::ZERO;
    let mut chord_moment = Vec3::ZERO;
    // Σ Δ², Σ Δ w, Σ w² for the standard error (target-error mode).
    let (mut dd, mut dw, mut ww) = (0.0f32, 0.0f32, 0.0f32);
    let mut taken = 0;
    // A sphere the free ball leaves at most the target error (or, with n pipes,
    // `OPEN_SPHERE_UNSEEN`) unseen is open without a pipe.
    let certified_open = pipes.unseen
        <= pipes
            .target_error
            .unwrap_or(crate::contract::OPEN_SPHERE_UNSEEN);
    let disk: &[[f32; 2]] = if certified_open { &[] } else { pipes.disk };
    // The pipe i's chord and its half length, before the model walks it.
    let chord_at = |i: usize| {
        let (q, h) = pipe_at(pipes.disk_point(i), tangent_sphere_centre, (u, v), r);
        // The free set is the intersection of every factor's: the other factors leave `clip`.
        let clip = match pipes.other_factors {
            Some(others) => others(q, walk, h, difference_step(q, pipes)),
            None => (-h, h),
        };
        (q, h, Chord::new(pipes.definition, clip, h))
    };
    let walked = match pipes.analytic_lanes {
        Some(lanes) if pipes.target_error.is_none() => walk_on_packets(
            lanes,
            disk.len(),
            &chord_at,
            walk,
            pipes,
            field.slope_with_value,
        ),
        _ => None,
    };
    for i in 0..disk.len() {
        let (q, h, chord) = match &walked {
            Some(walked) => walked[i],
            None => {
                let (q, h, mut chord) = chord_at(i);
                pipe_free(pipes.model, &field, q, walk, h, &mut chord);
                (q, h, chord)
            }
        };
        let (delta, w) = (chord.free(), 2.0 * h);
        free += delta;
        chords += w;
        let offset = q - tangent_sphere_centre;
        free_moment += offset * delta + walk * chord.moment();
        chord_moment += offset * w;
        taken += 1;
        if let Some(target) = pipes.target_error {
            dd += delta * delta;
            dw += delta * w;
            ww += w * w;
            if taken % TARGET_BATCH == 0
                && taken >= 2 * TARGET_BATCH
                && pipe_error_estimate(taken, [free, chords, dd, dw, ww], pipes.unseen) <= target
            {
                break;
            }
        }
    }
    let mut bent = normal * r;
    if free > 0.0 && chords > 0.0 {
        bent += free_moment / free - chord_moment / chords;
    }
    VolumetricAo {
        openness: pipe_openness(free, chords, taken, radius, pipes.normalization),
        bent: bent.normalize(),
        pipes_taken: taken,
        error_estimate: match pipes.target_error {
            Some(_) => pipe_error_estimate(taken, [free, chords, dd, dw, ww], pipes.unseen),
            None => 0.0,
        },
    }
}

/// Every pipe's walk on packets of `PIPE_LANES` ([`PipeWalk`], `cpu::packets::drive`), where
/// the model runs on packets: each pipe's (q, h) and its walked chord, in disk order.
fn walk_on_packets(
    lanes: PacketSlope,
    n: usize,
    chord_at: &dyn Fn(usize) -> (Vec3, f32, Chord<f32>),
    axis: Vec3,
    pipes: &PipeSet,
    slope_with_value: bool,
) -> Option<Vec<(Vec3, f32, Chord<f32>)>> {
    if !PipeWalk::runs_on_packets(pipes.model, slope_with_value) {
        return None;
    }
    let mut walked: Vec<(Vec3, f32, Chord<f32>)> = (0..n).map(chord_at).collect();
    let walks: Vec<PipeWalk> = walked
        .iter()
        .map(|&(q, h, chord)| PipeWalk::new(pipes.model, (q, axis, h), chord, pipes.parallel_eps))
        .collect();
    let evaluations = crate::cpu::packets::drive::<DualVec, _, _, _, PIPE_LANES>(
        lanes.eval,
        walks,
        |w| DualVec::along(w.point(), axis),
        |w, d| w.advance(d.v, d.d),
        |i, chord| walked[i].2 = chord,
    );
    (lanes.count)(evaluations);
    Some(walked)
}

/// The difference step at p: at least `derivative_step_per_distance` times its distance from the
/// origin (the camera).
fn difference_step(p: Vec3, pipes: &PipeSet) -> f32 {
    pipes
        .derivative_step
        .max(pipes.derivative_step_per_distance * p.length())
}

/// f(p) and ∂f/∂z there by the chosen derivative: a difference with a step of at least
/// `derivative_step_per_distance` times the distance from the origin (the camera), or the
/// dual-number evaluation.
fn value_and_slope(f: &impl Fn(Vec3) -> f32, p: Vec3, axis: Vec3, pipes: &PipeSet) -> (f32, f32) {
    if let (Derivative::Analytic, Some(dual)) = (pipes.derivative, pipes.analytic) {
        return dual(p, axis);
    }
    let fp = f(p);
    let delta = difference_step(p, pipes);
    let g = match pipes.derivative {
        Derivative::Forward => (f(p + axis * delta) - fp) / delta,
        _ => (f(p + axis * delta) - f(p - axis * delta)) / (2.0 * delta),
    };
    (fp, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The three cases of the paper for g < 0 and their mirror for g > 0, on a chord of h = 1.
    #[test]
    fn free_length_cases() {
        // Surface beyond the chord's far end: all free (case A).
        assert_eq!(pipe_free_length(5.0, -1.0, 1.0, 1e-3), 2.0);
        // Crossing inside the chord at z* = 0.5 (case B).
        assert_eq!(pipe_free_length(0.5, -1.0, 1.0, 1e-3), 1.5);
        // Crossing before the chord starts: all solid (case C).
        assert_eq!(pipe_free_length(-3.0, -1.0, 1.0, 1e-3), 0.0);
        // g > 0: free above z* = -0.5.
        assert_eq!(pipe_free_length(0.5, 1.0, 1.0, 1e-3), 1.5);
        // Parallel: decided by the sign of f, 0/0 included.
        assert_eq!(pipe_free_length(0.0, 0.0, 1.0, 1e-3), 2.0);
        assert_eq!(pipe_free_length(-1e-9, 1e-9, 1.0, 1e-3), 0.0);
    }
}
