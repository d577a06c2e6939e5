//! The options of the scene model's `[ao]` table, in the paper's terms: the AO methods, the
//! membership functions μ of Eq. 2 and the choices of the volumetric estimator, each with its
//! name (`Display`, `FromStr`) for the scene files, the command line and the viewer alike.

/// Which AO the renderer computes. Every method returns openness: 1 is fully unoccluded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AoMethod {
    /// Volumetric AO by pipes through the tangent sphere (Eqs. 7–8).
    Volumetric,
    /// The containment test (Eq. 5).
    Containment,
    /// Classical AO / obscurances by ray tracing (Eq. 2): the reference for `Containment`.
    Raytraced,
    /// The exact free fraction of the tangent sphere (Eq. 6): the reference for `Volumetric`.
    Exact,
    /// Inigo Quilez's 5-tap normal march, the Shadertoy standard: a baseline.
    NormalMarch,
    /// Crytek's screen-space AO (Mittring 2007): points in the ball of radius R around x tested
    /// against the depth buffer, rotated per pixel in a 4×4 tile, then a depth-aware blur.
    Crytek,
    /// The paper's z-buffer VAO: pipes along the view ray, z* read from the depth buffer.
    ZBuffer,
    /// No occlusion: AO = 1.
    None,
}

impl AoMethod {
    pub const ALL: [AoMethod; 8] = [
        AoMethod::Volumetric,
        AoMethod::Containment,
        AoMethod::Raytraced,
        AoMethod::Exact,
        AoMethod::NormalMarch,
        AoMethod::Crytek,
        AoMethod::ZBuffer,
        AoMethod::None,
    ];

    /// The methods that read only the scene's distance function, so have a value at any point
    /// (the probe's and the point tests' methods). The others read a frame's depth buffer.
    pub const POINTWISE: [AoMethod; 6] = [
        AoMethod::Volumetric,
        AoMethod::Containment,
        AoMethod::Raytraced,
        AoMethod::Exact,
        AoMethod::NormalMarch,
        AoMethod::None,
    ];

    /// Whether the method reads the depth buffer instead of the distance function.
    pub fn is_screen_space(self) -> bool {
        matches!(self, AoMethod::Crytek | AoMethod::ZBuffer)
    }

    /// Whether the method averages over a set of samples (pipes, points, rays or a kernel),
    /// which a pixel's [`Decorrelation`] turns and shifts and whose noise a [`Denoise`] filter
    /// and accumulation remove. `exact`, the normal march and `none` are deterministic.
    pub fn is_sampled(self) -> bool {
        matches!(
            self,
            AoMethod::Volumetric
                | AoMethod::Containment
                | AoMethod::Raytraced
                | AoMethod::Crytek
                | AoMethod::ZBuffer
        )
    }

    pub const NAMES: [&'static str; 8] = [
        "volumetric",
        "containment",
        "raytraced",
        "exact",
        "normal_march",
        "crytek",
        "zbuffer",
        "none",
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// How each pixel's sample set differs from its neighbours'. With one set for every pixel, a
/// small or thin occluder near a surface leaves n copies of its shadow on it (discs round a
/// table leg, stripes along a board); turned and shifted per pixel, that error becomes noise
/// that a [`Denoise`] filter and accumulation remove (docs/pictures.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Decorrelation {
    /// One sample set for every pixel.
    None,
    /// The paper's interleaved sampling (Section 3.3): 16 rotations of the set over a repeating
    /// 4×4 tile, which the `box4` filter averages.
    Tile4,
    /// Every pixel its own rotation of the set about the axis and Cranley–Patterson shift of its
    /// stratified radii, from a 3-D R-sequence indexed along a Hilbert curve over 64×64 tiles
    /// (as XeGTAO indexes R2), advanced by the frame index (`contract::samples::pixel_jitter`).
    PerPixel,
}

impl Decorrelation {
    pub const ALL: [Decorrelation; 3] = [
        Decorrelation::None,
        Decorrelation::Tile4,
        Decorrelation::PerPixel,
    ];
    pub const NAMES: [&'static str; 3] = ["none", "tile4", "per_pixel"];
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// The filter between the AO pass and shading.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Denoise {
    None,
    /// The paper's 4×4 box filter of interleaved sampling (Section 3.3), which skips neighbours
    /// whose view depth differs by more than R/2.
    Box4,
    /// An edge-aware à-trous wavelet filter (Dammertz et al. 2010): a 5×5 B3-spline kernel at
    /// steps of 1, 2 and 4 pixels, each tap weighted by its distance from the pixel's tangent
    /// plane, its normal's agreement and its distance, relative to R (`contract::params::EdgeAware`).
    EdgeAware,
}

impl Denoise {
    pub const ALL: [Denoise; 3] = [Denoise::None, Denoise::Box4, Denoise::EdgeAware];
    pub const NAMES: [&'static str; 3] = ["none", "box4", "edge_aware"];
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// The most frames `accumulate` averages.
pub const MAX_ACCUMULATE: u32 = 1024;

/// The membership function μ(r) of Eq. 2: how much an occluder at distance r counts as open.
/// μ(0) = 0 and μ(R) = 1, with μ = 1 beyond R (except the exponential, which has no cut-off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Membership {
    /// Classical AO: any hit within R occludes fully.
    Step,
    Linear,
    Sqrt,
    /// The membership volumetric AO implies.
    Cubic,
    /// Obscurances, `1 - exp(-τ r)`; not local.
    Exponential {
        tau: f64,
    },
}

impl Membership {
    pub const NAMES: [&'static str; 5] = ["step", "linear", "sqrt", "cubic", "exponential"];

    pub fn name(self) -> &'static str {
        match self {
            Membership::Step => "step",
            Membership::Linear => "linear",
            Membership::Sqrt => "sqrt",
            Membership::Cubic => "cubic",
            Membership::Exponential { .. } => "exponential",
        }
    }

    /// μ(r) for a first hit at distance `r` (`f64::INFINITY` when there is none).
    pub fn mu(self, r: f64, radius: f64) -> f64 {
        match self {
            Membership::Exponential { tau } => 1.0 - (-tau * r).exp(),
            _ if r >= radius => 1.0,
            Membership::Step => 0.0,
            Membership::Linear => r / radius,
            Membership::Sqrt => (r / radius).sqrt(),
            Membership::Cubic => (r / radius).powi(3),
        }
    }

    /// r = μ⁻¹(ξ) for ξ in (0, 1): where the containment test places its i-th sample (Eq. 5).
    pub fn inverse(self, xi: f64, radius: f64) -> f64 {
        match self {
            Membership::Step => radius,
            Membership::Linear => radius * xi,
            Membership::Sqrt => radius * xi * xi,
            Membership::Cubic => radius * xi.cbrt(),
            Membership::Exponential { tau } => -(1.0 - xi).ln() / tau,
        }
    }

    /// The distance beyond which a ray may stop: R, or for the exponential the distance where
    /// 1 - μ falls below 1e-6 (so an unoccluded point gives 1 within 1e-6).
    pub fn max_distance(self, radius: f64) -> f64 {
        match self {
            Membership::Exponential { tau } => 1e6f64.ln() / tau,
            _ => radius,
        }
    }
}

/// Normalisation of the pipe estimator's sum of free lengths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Normalization {
    /// Weighted importance sampling, `Σ Δz / Σ 2h` (the paper's F).
    Wis,
    /// Eq. 8, `3 / (2 R n) Σ Δz`: unbiased, noisier at small n.
    Analytic,
}

impl Normalization {
    pub const ALL: [Normalization; 2] = [Normalization::Wis, Normalization::Analytic];
    pub const NAMES: [&'static str; 2] = ["wis", "analytic"];
    pub fn name(self) -> &'static str {
        match self {
            Normalization::Wis => "wis",
            Normalization::Analytic => "analytic",
        }
    }
}

/// How the pipe estimator takes ∂f/∂z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Derivative {
    /// (f(q + δa) − f(q − δa)) / 2δ: second-order accurate, 2 evaluations besides f(q).
    Central,
    /// (f(q + δa) − f(q)) / δ: first-order, 1 evaluation besides f(q).
    Forward,
    /// a · ∇f(q) exactly, from one evaluation of the scene on dual numbers (`dual`), which
    /// also gives f(q).
    Analytic,
}

impl Derivative {
    pub const ALL: [Derivative; 3] = [
        Derivative::Central,
        Derivative::Forward,
        Derivative::Analytic,
    ];
    pub const NAMES: [&'static str; 3] = ["central", "forward", "analytic"];
    pub fn name(self) -> &'static str {
        match self {
            Derivative::Central => "central",
            Derivative::Forward => "forward",
            Derivative::Analytic => "analytic",
        }
    }
}

/// Which points of the unit disk the pipes pass through.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SampleSetKind {
    /// Best-candidate Poisson disk, Lloyd-relaxed (the default).
    Poisson,
    /// Independent uniform points (seeded).
    Random,
    /// A Fibonacci spiral: one point per equal-area ring.
    Spiral,
    /// Roberts' R2 sequence on the concentric map: every prefix is well spread, so that pipes
    /// can be added a batch at a time (the target-error mode).
    Progressive,
}

impl SampleSetKind {
    pub const ALL: [SampleSetKind; 4] = [
        SampleSetKind::Poisson,
        SampleSetKind::Random,
        SampleSetKind::Spiral,
        SampleSetKind::Progressive,
    ];
    pub const NAMES: [&'static str; 4] = ["poisson", "random", "spiral", "progressive"];
    pub fn name(self) -> &'static str {
        match self {
            SampleSetKind::Poisson => "poisson",
            SampleSetKind::Random => "random",
            SampleSetKind::Spiral => "spiral",
            SampleSetKind::Progressive => "progressive",
        }
    }
}

/// Which part of a pipe's chord counts as open: the two definitions of a pipe's free length.
/// They agree wherever a chord crosses the surface at most once (docs/thin-occluders.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FreeLength {
    /// Eq. 6: every free part of the chord counts, also the space hidden behind an occluder.
    Volume,
    /// The chord is open from its end on the tangent-plane side along its first free run, up to
    /// its first solid point after it, and hidden beyond: the visible part of the tangent sphere,
    /// seen along the pipe. Under a horizontal occluder above the tangent sphere's centre (so
    /// that every chord starts below it) it equals ray-traced obscurance with the cubic
    /// membership. A chord whose end lies in a solid (a concave surface within S) starts
    /// its run where it leaves that solid, so a single crossing counts as in Eq. 6.
    FirstHit,
}

impl FreeLength {
    pub const ALL: [FreeLength; 2] = [FreeLength::Volume, FreeLength::FirstHit];
    pub const NAMES: [&'static str; 2] = ["volume", "first_hit"];
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

/// How the volumetric estimator finds the free part of a pipe's chord.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PipeModel {
    /// The paper's estimator (Eq. 7): one Taylor step at the chord's centre, everything on one
    /// side of z* solid; optionally refined by `newton_steps`.
    Taylor,
    /// The chord cut into `pipe_steps` equal segments, each with its own Taylor step.
    Segments,
    /// Certified subdivision: a segment whose centre is at least half its length from every
    /// surface (|f| ≥ L/2, f being 1-Lipschitz) is wholly free or wholly solid; other segments are
    /// halved, down to depth `pipe_steps`, where a Taylor step decides.
    Certified,
    /// Certified subdivision whose effort follows the geometry: a segment is halved until it is
    /// certified or no longer than R/32 (`contract::PIPE_LEAF_HALF_PER_RADIUS`), where a Taylor
    /// step decides, within a budget of `pipe_steps` evaluations a pipe, shared out between the
    /// halves of each node; where a piece's share runs short, its Taylor step decides it.
    Refined,
    /// Sphere tracing along the chord from its tangent-plane end, `pipe_steps` evaluations at
    /// most: steps of |f|, but at least the chord over `pipe_steps − 1`, so that the budget
    /// reaches the far end; each crossing is the secant's root between the samples around it.
    March,
}

impl PipeModel {
    pub const ALL: [PipeModel; 5] = [
        PipeModel::Taylor,
        PipeModel::Segments,
        PipeModel::Certified,
        PipeModel::Refined,
        PipeModel::March,
    ];
    pub const NAMES: [&'static str; 5] = ["taylor", "segments", "certified", "refined", "march"];
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The range `pipe_steps` takes for the model (segments, subdivision depth, evaluations),
    /// and its default. The refined model's default budget, 32, pays for every node of a walk
    /// to leaves of R/16 (31); a lower one is shared out between the halves of each node, so
    /// that 8 walks as `certified` at depth 2 and 16 as depth 3 (docs/speed-accuracy.md). Taylor has no steps (`newton_steps` is its knob). The certified model
    /// subdivides to depth 3: once the per-pixel pattern took the sample set's imprint away,
    /// depth 2's own error under thin boards was what showed (the table at 320×240 against
    /// `exact`: structure 0.044 at depth 2, 0.016 at 3), for 20% more AO pass (docs/pictures.md).
    pub fn steps_range(self) -> (u32, u32, u32) {
        match self {
            PipeModel::Taylor => (0, 0, 0),
            PipeModel::Segments => (1, MAX_PIPE_SEGMENTS, 4),
            PipeModel::Certified => (0, MAX_PIPE_DEPTH, 3),
            PipeModel::Refined => (3, MAX_PIPE_BUDGET, MAX_PIPE_BUDGET),
            PipeModel::March => (2, MAX_PIPE_MARCH, 6),
        }
    }
}

/// The most segments a pipe is cut into by [`PipeModel::Segments`].
pub const MAX_PIPE_SEGMENTS: u32 = 8;
/// The deepest subdivision of [`PipeModel::Certified`]: at most 2^(D+1) − 1 segments a pipe.
pub const MAX_PIPE_DEPTH: u32 = 4;
/// The largest evaluation budget of [`PipeModel::Refined`], its default.
pub const MAX_PIPE_BUDGET: u32 = 32;
// `wgsl/pipe_refined.wgsl` packs each depth's share of the budget into 6 bits of one word.
const _: () = assert!(MAX_PIPE_BUDGET < 64 && 6 * (MAX_PIPE_DEPTH + 1) <= 32);
/// The largest evaluation budget of [`PipeModel::March`].
pub const MAX_PIPE_MARCH: u32 = 32;

/// The names of `Display` for the option enums, and `FromStr` from them (scene files, flags).
macro_rules! named_option {
    ($($t:ty),*) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.name())
            }
        }
        impl std::str::FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, String> {
                Self::ALL
                    .into_iter()
                    .find(|v| v.name() == s)
                    .ok_or_else(|| format!("`{s}` is not one of: {}", Self::NAMES.join(", ")))
            }
        }
    )*};
}
named_option!(
    AoMethod,
    FreeLength,
    PipeModel,
    Normalization,
    Derivative,
    SampleSetKind,
    Axis,
    Decorrelation,
    Denoise
);

/// Largest number of Newton steps refining z*.
pub const MAX_NEWTON_STEPS: u32 = 8;

/// The direction of the pipes (the paper's z axis).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The pixel's view ray, the paper's choice (it matches the z-buffer variant).
    View,
    /// The surface normal.
    Normal,
    /// The world's +y axis: the up axis of unrotated height fields, along which their surface
    /// is read directly (the paper's height-field VAO).
    Up,
}

impl Axis {
    pub const ALL: [Axis; 3] = [Axis::View, Axis::Normal, Axis::Up];
    pub const NAMES: [&'static str; 3] = ["view", "normal", "up"];
    pub fn name(self) -> &'static str {
        match self {
            Axis::View => "view",
            Axis::Normal => "normal",
            Axis::Up => "up",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// μ(μ⁻¹(ξ)) = ξ for every membership that has an inverse on (0, 1).
    #[test]
    fn membership_inverse_round_trips() {
        let all = [
            Membership::Linear,
            Membership::Sqrt,
            Membership::Cubic,
            Membership::Exponential { tau: 2.5 },
        ];
        for m in all {
            for xi in [0.05, 0.3, 0.5, 0.77, 0.99] {
                let r = m.inverse(xi, 2.0);
                assert!((m.mu(r, 2.0) - xi).abs() < 1e-12, "{m:?} at {xi}");
            }
        }
        assert_eq!(Membership::Step.mu(1.99, 2.0), 0.0);
        assert_eq!(Membership::Step.mu(f64::INFINITY, 2.0), 1.0);
        let e = Membership::Exponential { tau: 3.0 };
        assert!(1.0 - e.mu(e.max_distance(1.0), 1.0) <= 1.0000001e-6);
    }
}
