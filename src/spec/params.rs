//! [`AoParams`], the one description of samples and constants that the CPU mirror reads and the
//! GPU renderer uploads, and the constants of the estimators both backends run.
//!
//! The estimators themselves live in `cpu` (and, for the GPU, in `wgsl/`).

use super::samples::{ROTATION_COUNT, SampleSet, rotation_index, rotation_table};
use crate::scene::options::*;

/// Newton refinement stops where |∂f/∂z| falls below this: a step divides by the slope, so a
/// flatter one would amplify rounding (and the CPU and GPU would part ways), and a surface met
/// at such a grazing angle is where the one-crossing model is least to be trusted anyway.
pub const NEWTON_MIN_SLOPE: f32 = 0.1;

/// The least |∂f/∂z| at which the adaptive pipe model trusts the centre's Taylor step: below
/// it a crossing predicted inside the chord rests on a surface met at more than 60° from the
/// pipe, where the linear model's extrapolation is the least to be trusted.
pub const ADAPTIVE_MIN_SLOPE: f32 = 0.5;

/// Pipes added at a time in the target-error mode, between its checks of the error estimate.
pub const TARGET_BATCH: usize = 4;

/// How close to all open (or all shut) the pipes taken must come for the target-error mode to
/// call them uniform, where their spread says nothing: a share of the chords' length, 1e-4,
/// far above the f32 rounding of a sum of a few hundred chords (~1e-5) and far below any
/// target error worth asking for.
pub const UNIFORM_PIPES: f32 = 1e-4;

/// Everything an AO estimator needs beyond the scene: the one description of samples and
/// constants that the CPU mirror reads and the GPU renderer uploads.
#[derive(Clone, Debug, PartialEq)]
pub struct AoParams {
    pub method: AoMethod,
    /// R.
    pub radius: f32,
    pub samples: SampleSet,
    /// r_i = μ⁻¹(ξ_i) for the containment test, in scene units.
    pub containment_radii: Vec<f32>,
    pub rotations: [[f32; 2]; ROTATION_COUNT],
    pub membership: Membership,
    pub normalization: Normalization,
    pub axis: Axis,
    pub interleave: bool,
    pub rays: u32,
    pub chords: u32,
    /// Newton steps refining the Taylor z* of each pipe (0: the paper's single Taylor step).
    pub newton_steps: u32,
    pub derivative: Derivative,
    /// Step of the central difference for ∂f/∂z along a pipe, at least
    /// `derivative_step_per_distance` times the pipe's distance from the camera.
    pub derivative_step: f32,
    pub derivative_step_per_distance: f32,
    /// Below this |∂f/∂z| a pipe counts as parallel to the surface (no division).
    pub parallel_eps: f32,
    /// The interleaving filter skips neighbours whose view depth differs by more than this.
    pub filter_depth_limit: f32,
    /// Which part of a chord counts as open, for the volumetric estimator and `exact`.
    pub pipes: PipeDefinition,
    pub pipe_model: PipeModel,
    /// The model's budget: segments, subdivision depth or evaluations (0 for Taylor).
    pub pipe_steps: u32,
    /// The target-error mode's E: pipes are added a batch at a time from a progressive set,
    /// at most `samples`, until the estimate's standard error is at most E.
    pub target_error: Option<f32>,
    /// Write the share of the pipes the target-error mode took, k / n, instead of V.
    pub debug_pipes: bool,
}

/// ∂f/∂z is taken by central differences with a step of this fraction of R: small against the
/// tangent sphere, large against f32 rounding of f (relative 6e-8 of the distance to the origin).
pub const DERIVATIVE_STEP_PER_RADIUS: f64 = 1e-3;
/// The floor of the ∂f/∂z step relative to the pipe's distance from the camera (renderers work
/// in camera-relative coordinates). f32 rounds a position at distance d to about 6e-8 d, so a
/// step of 1e-5 d keeps the difference's rounding error near 1% of a unit slope. Without it, at
/// R = 1e-4 of the framing distance the step was one ulp and an open floor came out 0.991.
pub const DERIVATIVE_STEP_PER_DISTANCE: f32 = 1e-5;
/// |∂f/∂z| below which a pipe is treated as parallel. The central difference's rounding noise
/// in f32 is about 1e-4 for a scene a few units from the origin; a real slope this small moves
/// z* only where |f| < h |g|, a volume fraction below 1e-3.
pub const PARALLEL_EPS: f32 = 1e-3;
/// The depth-aware filter's limit, as a fraction of R: neighbours farther apart in depth than
/// the tangent sphere's radius see a different neighbourhood.
pub const FILTER_DEPTH_LIMIT_PER_RADIUS: f64 = 0.5;

impl AoParams {
    pub fn new(s: &crate::scene::AoSettings) -> Self {
        // The target-error mode adds pipes from the start of the set: only a progressive set's
        // prefixes are well spread.
        let kind = match (s.target_error, s.method) {
            (Some(_), AoMethod::Volumetric) => SampleSetKind::Progressive,
            _ => s.sample_set,
        };
        let samples = SampleSet::of_kind(kind, s.samples.get() as usize, s.seed);
        let containment_radii = samples
            .radius_xi
            .iter()
            .map(|&xi| s.membership.inverse(xi as f64, s.radius.get()) as f32)
            .collect();
        Self {
            method: s.method,
            radius: s.radius.get() as f32,
            samples,
            containment_radii,
            rotations: rotation_table(),
            membership: s.membership,
            normalization: s.normalization,
            axis: s.axis,
            interleave: s.method.interleaves(s.interleave),
            rays: s.rays,
            chords: s.chords,
            newton_steps: s.newton_steps,
            derivative: s.derivative,
            derivative_step: (s.radius.get() * DERIVATIVE_STEP_PER_RADIUS) as f32,
            derivative_step_per_distance: DERIVATIVE_STEP_PER_DISTANCE,
            parallel_eps: PARALLEL_EPS,
            filter_depth_limit: (s.radius.get() * FILTER_DEPTH_LIMIT_PER_RADIUS) as f32,
            pipes: s.pipes,
            pipe_model: s.pipe_model,
            pipe_steps: s.pipe_steps(),
            target_error: s.target_error.map(|e| e as f32),
            debug_pipes: s.debug_pipes,
        }
    }

    /// The rotation `(cos α, sin α)` of the sample set at pixel (x, y): the tile's entry when
    /// interleaving, else the identity.
    pub fn rotation_at(&self, x: u32, y: u32) -> [f32; 2] {
        if self.interleave {
            self.rotations[rotation_index(x, y)]
        } else {
            [1.0, 0.0]
        }
    }
}

/// A point to evaluate AO at, in world coordinates: the probe of the CPU and GPU estimators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoPoint {
    pub position: glam::DVec3,
    /// Unit outward normal.
    pub normal: glam::DVec3,
    /// Unit view direction (the pipes' axis when `Axis::View`).
    pub view: glam::DVec3,
    /// `(cos α, sin α)` of the sample set's rotation.
    pub rotation: [f32; 2],
}
