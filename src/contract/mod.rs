//! The contract both backends consume, and nothing else: [`AoParams`] (samples and constants of
//! the AO estimators), the raymarcher's [`StepPolicy`] and the sample sets. The CPU mirror reads
//! it; codegen emits it into WGSL and the GPU renderer uploads it. It sits above the scene model
//! (whose option enums it re-exports, as the estimators' vocabulary) and the distance functions,
//! and below both backends, which never name each other.

pub mod capability;
pub mod codes;
pub(crate) mod params;
pub(crate) mod policy;
pub(crate) mod reach;
pub(crate) mod reference;
pub mod samples;

pub use crate::scene::options::{
    AoMethod, Axis, Decorrelation, Denoise, Derivative, FreeLength, MAX_ACCUMULATE,
    MAX_NEWTON_STEPS, MAX_PIPE_BUDGET, MAX_PIPE_DEPTH, MAX_PIPE_MARCH, MAX_PIPE_SEGMENTS,
    Membership, Normalization, PipeModel, SampleSetKind,
};
pub use params::*;
pub use policy::{SHADOW_CLEAR_STEPS, StepPolicy};
pub use reach::Reach;
pub use reference::{
    gpu_reference_scene, physical_reference_settings, reference_label, reference_settings,
    unfiltered,
};
