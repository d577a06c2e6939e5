//! What the GPU renders, in one place: the CLI, the viewer, the probe, the regression suite and
//! the browser page ask here before they hand it a scene.

use super::AoMethod;

/// The most chords a side of the GPU's exact reference (`wgsl/ao_exact.wgsl`): 16² chords of at
/// most 64 steps stay within llvmpipe's budget of 65535 iterations a loop (docs/numerics.md).
pub const GPU_EXACT_MAX_CHORDS: u32 = 16;

/// The AO methods the GPU renders with their default settings. `exact` is the CPU's f64 ground
/// truth; the GPU has an f32 twin of it for the viewer's reference, with at most
/// [`GPU_EXACT_MAX_CHORDS`] chords a side ([`gpu_supports_settings`]).
pub fn gpu_supports(method: AoMethod) -> bool {
    method != AoMethod::Exact
}

/// Whether the GPU renders these settings: every method but `exact` (the default's 64² chords
/// are the CPU's), and `exact` with at most [`GPU_EXACT_MAX_CHORDS`] chords a side.
pub fn gpu_supports_settings(method: AoMethod, chords: u32) -> bool {
    gpu_supports(method) || chords <= GPU_EXACT_MAX_CHORDS
}

/// Why the GPU does not render `method` with `chords` chords a side, if it does not: the one
/// wording of the refusal.
pub fn gpu_refusal(method: AoMethod, chords: u32) -> Option<String> {
    (!gpu_supports_settings(method, chords)).then(|| {
        format!(
            "the {} method with {chords} chords a side is a CPU-only f64 reference (the GPU's f32 twin takes at most {GPU_EXACT_MAX_CHORDS})",
            method.name()
        )
    })
}
