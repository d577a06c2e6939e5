//! [`AoParams`], the one description of samples and constants that the CPU mirror reads and the
//! GPU renderer uploads, and the constants of the estimators both backends run.
//!
//! The estimators themselves live in `cpu` (and, for the GPU, in `wgsl/`).

use super::samples::{ROTATION_COUNT, SampleSet, pattern_rotation_table, rotation_table};
use crate::scene::options::*;

/// Newton refinement stops where |∂f/∂z| falls below this: a step divides by the slope, so a
/// flatter one would amplify rounding (and the CPU and GPU would part ways), and a surface met
/// at such a grazing angle is where the one-crossing model is least to be trusted anyway.
pub const NEWTON_MIN_SLOPE: f32 = 0.1;

/// The refined pipe model's leaf limit, a piece's length at which its Taylor step decides it:
/// `PIPE_LEAF_PER_FEATURE` times the scene's thinnest feature ([`Object::thinnest`]), within
/// R · [`PIPE_LEAF_FINEST`, `PIPE_LEAF_COARSEST`]. The chords are at most R long, so the leaves
/// lie at depth 3 (R/8) to 4 (R/16) of the longest chord, shallower on shorter ones. Measured
/// on the thin cases (docs/speed-accuracy.md, issue 31): leaves of R/8 miss three stacked 2 cm
/// slats by 0.050 (first hit, R = 1.2) and R/16 leaves hold them within 0.02; leaves finer than
/// R/16 are no better on a 4 mm sheet (−0.007 at R/32 against −0.004), since a leaf holding a
/// whole thin wall already sees both faces by the certified frontier and its Taylor step.
///
/// [`Object::thinnest`]: crate::scene::Object::thinnest
pub const PIPE_LEAF_PER_FEATURE: f64 = 4.0;
/// The refined model's leaves lie at this depth or deeper, as the certified model's default:
/// with leaves of R/8 on the short chords too (depth 2 on a chord under 3R/4), the first hit
/// under the slab below S's centre came out 0.020 above `exact`, against 0.0001 at depth 3.
pub const PIPE_MIN_DEPTH: u32 = 3;
/// The finest leaf of the refined model, as a share of R.
pub const PIPE_LEAF_FINEST: f64 = 1.0 / 16.0;
/// The coarsest leaf of the refined model, as a share of R.
pub const PIPE_LEAF_COARSEST: f64 = 1.0 / 8.0;

/// Half the refined model's leaf limit in a scene whose thinnest feature is `thinnest` (none:
/// the coarsest leaf), at AO radius R.
pub fn pipe_leaf_half(radius: f64, thinnest: Option<f64>) -> f32 {
    let leaf = thinnest.map_or(PIPE_LEAF_COARSEST * radius, |t| {
        (PIPE_LEAF_PER_FEATURE * t).clamp(PIPE_LEAF_FINEST * radius, PIPE_LEAF_COARSEST * radius)
    });
    (0.5 * leaf) as f32
}

/// The first test of a pixel with a fixed number of pipes: a tangent sphere whose free ball
/// about its centre (radius f(c), f being 1-Lipschitz) leaves at most this share of it unseen,
/// 1 − (f(c)/r)³, is open without a pipe, for one plain evaluation. On an open plane or a convex
/// surface f(c) = r, which f32 rounds to an unseen share of about 3e-7; 1e-4 lets that through
/// and errs by at most 1e-4, far below what 32 pipes resolve (the target-error mode's own
/// threshold is its target).
pub const OPEN_SPHERE_UNSEEN: f32 = 1e-4;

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
    /// The 4×4 tile's rotations (`Decorrelation::Tile4`).
    pub rotations: [[f32; 2]; ROTATION_COUNT],
    /// The per-pixel pattern's rotations (`samples::pattern_rotation_table`).
    pub pattern_rotations: Vec<[f32; 2]>,
    pub membership: Membership,
    pub normalization: Normalization,
    pub axis: Axis,
    /// How each pixel's samples are turned and shifted: the setting, or for Crytek's SSAO, whose
    /// definition includes a per-pixel rotation and a blur, at least the 4×4 tile.
    pub decorrelation: Decorrelation,
    /// The filter of the AO term ([`AoSettings::denoise`](crate::scene::AoSettings::denoise),
    /// for Crytek at least `box4`, none for the n-map of `debug_pipes`).
    pub denoise: Denoise,
    /// Frames averaged (1: none), each with the next frame index.
    pub accumulate: u32,
    /// The frame index that advances the per-pixel pattern.
    pub frame_index: u32,
    /// The edge-aware filter's weights.
    pub edge_aware: EdgeAware,
    /// Whether a displaced object's relief is a factor of the volumetric estimator of its own
    /// points (`cpu::ao_relief`, `wgsl/ao_relief.wgsl`), the rest of the scene seeing its base.
    pub relief_occlusion: bool,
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
    pub free_length: FreeLength,
    pub pipe_model: PipeModel,
    /// The model's budget: segments, subdivision depth or evaluations (0 for Taylor).
    pub pipe_steps: u32,
    /// The refined model's leaf limit, halved ([`pipe_leaf_half`]): a piece whose half length
    /// is at most this is decided by its Taylor step.
    pub pipe_leaf_half: f32,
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
    /// The contract for settings `s` without a scene: the refined model's leaves at their
    /// coarsest, as for a scene with no thin feature. [`AoParams::for_scene`] is the one a
    /// renderer takes.
    pub fn new(s: &crate::scene::AoSettings) -> Self {
        Self::of(s, &[])
    }

    /// The contract for settings `s` in a scene of `objects`: what the backends read.
    pub fn of(s: &crate::scene::AoSettings, objects: &[crate::scene::Object]) -> Self {
        let thinnest = objects
            .iter()
            .filter_map(crate::scene::Object::thinnest)
            .reduce(f64::min);
        // The target-error mode adds pipes from the start of the set: only a progressive set's
        // prefixes are well spread.
        let kind = match (s.target_error, s.method) {
            (Some(_), AoMethod::Volumetric) => SampleSetKind::Progressive,
            _ => s.sample_set(),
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
            pattern_rotations: pattern_rotation_table(),
            membership: s.membership,
            normalization: s.normalization,
            axis: s.axis,
            decorrelation: match (s.method, s.decorrelation()) {
                (AoMethod::Crytek, Decorrelation::None) => Decorrelation::Tile4,
                (_, d) => d,
            },
            // The n-map shows each pixel's own pipes: no filter, no other frames.
            denoise: match (s.method, s.denoise()) {
                _ if s.debug_pipes => Denoise::None,
                (AoMethod::Crytek, Denoise::None) => Denoise::Box4,
                (_, d) => d,
            },
            accumulate: if s.debug_pipes { 1 } else { s.accumulate },
            frame_index: s.frame_index,
            edge_aware: EdgeAware::new(s.radius.get(), s.samples.get()),
            relief_occlusion: s.relief_occlusion,
            rays: s.rays,
            chords: s.chords,
            newton_steps: s.newton_steps,
            derivative: s.derivative,
            derivative_step: (s.radius.get() * DERIVATIVE_STEP_PER_RADIUS) as f32,
            derivative_step_per_distance: DERIVATIVE_STEP_PER_DISTANCE,
            parallel_eps: PARALLEL_EPS,
            filter_depth_limit: (s.radius.get() * FILTER_DEPTH_LIMIT_PER_RADIUS) as f32,
            free_length: s.free_length,
            pipe_model: s.pipe_model,
            pipe_steps: s.pipe_steps(),
            pipe_leaf_half: pipe_leaf_half(s.radius.get(), thinnest),
            target_error: s.target_error.map(|e| e as f32),
            debug_pipes: s.debug_pipes,
        }
    }

    /// The contract for `scene`'s `[ao]` settings: what the backends read instead of them.
    pub fn for_scene(scene: &crate::scene::Scene) -> Self {
        Self::of(&scene.ao, &scene.objects)
    }

    /// These parameters at frame index 0: what a preparation of the scene is built for.
    pub fn without_frame_index(&self) -> Self {
        Self {
            frame_index: 0,
            ..self.clone()
        }
    }

    /// Whether the AO pass's estimate is filtered before shading (a pass of its own).
    pub fn denoises(&self) -> bool {
        self.denoise != Denoise::None
    }

    /// Whether frames are averaged into a history.
    pub fn accumulates(&self) -> bool {
        self.accumulate > 1
    }
}

/// The weight of frame k (from 0) in the running mean of the frames up to it, 1 / (k + 1): 1 for
/// the first, which is stored as it is.
pub fn accumulate_weight(k: u32) -> f32 {
    (1.0 / (k as f64 + 1.0)) as f32
}

/// How one pixel's sample set is turned and shifted ([`Decorrelation`]): `(cos α, sin α)`
/// about the pipes' axis (the normal, for the containment test and the rays; the view ray,
/// for Crytek), and the Cranley–Patterson shifts (ξ₂, ξ₃) of the stratified coordinates: ξ₂ of
/// the disk points' r² and the kernel's height, ξ₃ of the containment radii's and the kernel's
/// ξ. Only the per-pixel pattern shifts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jitter {
    pub rotation: [f32; 2],
    pub shift: [f32; 2],
}

impl Jitter {
    /// No turn, no shift.
    pub const NONE: Jitter = Jitter {
        rotation: [1.0, 0.0],
        shift: [0.0, 0.0],
    };
}

/// The weights of the edge-aware filter ([`Denoise::EdgeAware`]), relative to R: a tap counts
/// with its B3-spline weight times
/// `exp(-(d / plane)² − (|x_q − x_p| / distance)²) · (n_p · n_q)³²`, with
/// d the tap's distance from the pixel's tangent plane, and not at all past `plane_cutoff`
/// (so that nothing leaks across a depth step) or where the normals part by more than
/// `normal_cutoff` (a crease).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeAware {
    /// The à-trous iterations, at steps of 1, 2, 4, … pixels.
    pub iterations: u32,
    pub plane: f32,
    pub plane_cutoff: f32,
    /// The least n_p · n_q of a tap that counts.
    pub normal_cutoff: f32,
    pub distance: f32,
}

/// The edge-aware filter's iterations of its 3×3 kernel: steps of 1 and 2 pixels, a footprint
/// of 7×7. Chosen by measurement (docs/pictures.md): two beat three on FLIP and structure
/// against `exact`, at two thirds of the cost; one leaves too much noise.
pub const EDGE_AWARE_ITERATIONS: u32 = 2;
/// Its tangent-plane scale, as a fraction of R: a tap 0.05 R off the plane weighs e⁻¹, where
/// the tangent sphere (radius R/2) sees a different neighbourhood.
pub const EDGE_AWARE_PLANE_PER_RADIUS: f64 = 0.05;
/// A tap further than this from the plane, as a fraction of R, does not count at all.
pub const EDGE_AWARE_PLANE_CUTOFF_PER_RADIUS: f64 = 0.2;
/// cos 25°: taps whose normals part by more do not count.
pub const EDGE_AWARE_NORMAL_CUTOFF: f32 = 0.906;
/// Its distance scale, as a fraction of R, for one frame: wider blurs the AO's own gradient
/// along a crease (measured on the Cornell box: structure 0.031 at 0.25 R, 0.017 at 0.1 R);
/// after k accumulated frames it is √k times smaller, as the noise is.
pub const EDGE_AWARE_DISTANCE_PER_RADIUS: f64 = 0.1;

impl EdgeAware {
    /// The filter's weights for R = `radius` and `samples` a pixel: its distance scale shrinks
    /// as the noise does, by √(n₀ / n) from the n₀ = [`SampleCount::DEFAULT`] it was set at.
    ///
    /// [`SampleCount::DEFAULT`]: crate::scene::SampleCount::DEFAULT
    pub fn new(radius: f64, samples: u32) -> Self {
        let n0 = crate::scene::SampleCount::DEFAULT.get() as f64;
        let noise = (n0 / samples.max(1) as f64).sqrt();
        Self {
            iterations: EDGE_AWARE_ITERATIONS,
            plane: (radius * EDGE_AWARE_PLANE_PER_RADIUS) as f32,
            plane_cutoff: (radius * EDGE_AWARE_PLANE_CUTOFF_PER_RADIUS) as f32,
            normal_cutoff: EDGE_AWARE_NORMAL_CUTOFF,
            distance: (radius * EDGE_AWARE_DISTANCE_PER_RADIUS * noise) as f32,
        }
    }

    /// At R = `radius`, for the default sample count.
    pub fn for_radius(radius: f64) -> Self {
        Self::new(radius, crate::scene::SampleCount::DEFAULT.get())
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
    /// How the sample set is turned and shifted there.
    pub jitter: Jitter,
}
