//! Inigo Quilez's normal-march AO, the Shadertoy standard: the CPU twin of
//! `wgsl/ao_normal_march.wgsl`. A baseline, not one of the paper's estimators.

use glam::Vec3;

/// Taps along the normal.
pub const TAPS: usize = 5;
/// Quilez's constants: each tap's weight falls by this factor…
pub const FALLOFF: f32 = 0.95;
/// …the summed occlusion is scaled by this…
pub const STRENGTH: f32 = 3.0;
/// …and the march stops once it exceeds this.
pub const EARLY_OUT: f32 = 0.35;

/// Quilez's `calcAO`: five taps at heights h_i along the normal, summing `(h_i - f(x + h_i N))`
/// with weights 0.95^i, then `1 - 3 occ`. His taps are at 0.01 + 0.12 i/4 scene units (the
/// last at 0.13); here they are scaled so that the last one is at R, and `occ` is measured in
/// the same unit, so the constants keep their meaning at any scale. His final
/// `(0.5 + 0.5 N.y)` hemisphere factor is lighting, not occlusion, and is left out.
pub fn ao_normal_march(f: &impl Fn(Vec3) -> f32, x: Vec3, normal: Vec3, radius: f32) -> f32 {
    let unit = radius / 0.13;
    let mut occ = 0.0f32;
    let mut weight = 1.0f32;
    for i in 0..TAPS {
        let h = 0.01 + 0.12 * i as f32 / 4.0;
        let d = f(x + normal * (h * unit)) / unit;
        occ += (h - d) * weight;
        weight *= FALLOFF;
        if occ > EARLY_OUT {
            break;
        }
    }
    (1.0 - STRENGTH * occ).clamp(0.0, 1.0)
}
