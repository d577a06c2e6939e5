//! The references an AO estimate is scored against (by the sweep, the viewer's and the
//! browser's compare mode): the method's own definition, and the physical target.

use crate::contract::{AoMethod, Membership};
use crate::scene::AoSettings;

/// The reference a variant is scored against, its own definition: `exact` with the variant's
/// `pipes` for estimates of the tangent sphere's volume, `raytraced` (256 rays) with the
/// variant's membership for the containment test and for the ray tracer with fewer rays.
pub fn reference_settings(variant: &AoSettings) -> AoSettings {
    let mut r = neutral(variant);
    r.method = match variant.method {
        AoMethod::Containment | AoMethod::Raytraced => AoMethod::Raytraced,
        _ => AoMethod::Exact,
    };
    if r.method == AoMethod::Exact {
        // The exact reference does not depend on μ: one cache entry serves every variant.
        r.membership = Membership::Cubic;
    } else {
        r.free_length = AoSettings::default().free_length;
    }
    r
}

/// The physical target every variant is also scored against: ray-traced obscurance with the
/// cubic membership, which VAO derives from (docs/thin-occluders.md).
pub fn physical_reference_settings(variant: &AoSettings) -> AoSettings {
    let mut r = neutral(variant);
    r.method = AoMethod::Raytraced;
    r.membership = Membership::Cubic;
    r.free_length = AoSettings::default().free_length;
    r
}

/// The variant's settings with the estimators' knobs at their defaults, which no reference
/// reads, so that variants share references.
fn neutral(variant: &AoSettings) -> AoSettings {
    let d = AoSettings::default();
    let mut r = variant.clone();
    r.decorrelation = Some(crate::contract::Decorrelation::None);
    r.denoise = Some(crate::contract::Denoise::None);
    r.accumulate = 1;
    r.frame_index = 0;
    r.samples = d.samples;
    // A ray-traced variant's n is its rays; the references trace the default 256.
    r.rays = d.rays;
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

/// The reference the shown scene's AO is compared with in a viewer's compare mode: the sweep's
/// (`exact` for estimates of the free volume, `raytraced` with the same membership for the
/// containment test), on the GPU, so `exact` is its f32 twin at
/// [`GPU_EXACT_MAX_CHORDS`](crate::contract::capability::GPU_EXACT_MAX_CHORDS) chords a side.
pub fn gpu_reference_scene(shown: &crate::scene::Scene) -> crate::scene::Scene {
    let mut r = shown.clone();
    r.ao = reference_settings(&shown.ao);
    if r.ao.method == AoMethod::Exact {
        r.ao.chords = crate::contract::capability::GPU_EXACT_MAX_CHORDS;
    }
    r
}

/// What a [`gpu_reference_scene`] is, for a compare mode's label: `reference: exact (16x16
/// chords, f32)`, or the rays of `raytraced`.
pub fn reference_label(reference: &crate::scene::Scene) -> String {
    let method = reference.ao.method;
    let detail = if method == AoMethod::Exact {
        format!(" ({0}x{0} chords, f32)", reference.ao.chords)
    } else {
        format!(" ({} rays)", reference.ao.rays)
    };
    format!("reference: {}{detail}", method.name())
}

/// `scene` without a filter of its AO term: what is rendered a band of rows at a time, whose
/// filter's taps would cross the bands.
pub fn unfiltered(scene: &crate::scene::Scene) -> crate::scene::Scene {
    let mut s = scene.clone();
    s.ao.denoise = Some(crate::contract::Denoise::None);
    s
}
