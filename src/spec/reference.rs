//! The references an AO estimate is scored against (by the sweep, the viewer's and the
//! browser's compare mode): the method's own definition, and the physical target.

use crate::scene::AoSettings;
use crate::spec::{AoMethod, Membership};

/// The reference a variant is scored against, its own definition: `exact` with the variant's
/// `pipes` for estimates of the tangent sphere's volume, `raytraced` with the variant's
/// membership for the containment test.
pub fn reference_settings(variant: &AoSettings) -> AoSettings {
    let mut r = neutral(variant);
    r.method = match variant.method {
        AoMethod::Containment => AoMethod::Raytraced,
        _ => AoMethod::Exact,
    };
    if r.method == AoMethod::Exact {
        // The exact reference does not depend on μ: one cache entry serves every variant.
        r.membership = Membership::Cubic;
    } else {
        r.pipes = AoSettings::default().pipes;
    }
    r
}

/// The physical target every variant is also scored against: ray-traced obscurance with the
/// cubic membership, which VAO derives from (docs/thin-occluders.md).
pub fn physical_reference_settings(variant: &AoSettings) -> AoSettings {
    let mut r = neutral(variant);
    r.method = AoMethod::Raytraced;
    r.membership = Membership::Cubic;
    r.pipes = AoSettings::default().pipes;
    r
}

/// The variant's settings with the estimators' knobs at their defaults, which no reference
/// reads, so that variants share references.
fn neutral(variant: &AoSettings) -> AoSettings {
    let d = AoSettings::default();
    let mut r = variant.clone();
    r.interleave = false;
    r.samples = d.samples;
    r.normalization = d.normalization;
    r.axis = d.axis;
    r.newton_steps = d.newton_steps;
    r.derivative = d.derivative;
    r.sample_set = d.sample_set;
    r.seed = d.seed;
    r.relief_occlusion = d.relief_occlusion;
    r.pipe_model = d.pipe_model;
    r.pipe_steps = d.pipe_steps;
    r.target_error = None;
    r
}
