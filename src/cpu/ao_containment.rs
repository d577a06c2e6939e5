//! The containment test (Eq. 5), in f32: the CPU twin of `wgsl/ao_containment.wgsl`.

use glam::Vec3;

use crate::cpu::decorrelate::PixelSamples;
use crate::numeric::tangent_frame;

/// Obscurance O(x) ≈ (1/n) Σ I(x + r_i ω_i) (Eq. 5): the fraction of sample points in the
/// hemisphere that lie in free space (`f ≥ 0`). ω_i is the pixel's disk point `(x_i, y_i)`
/// (turned and shifted by its jitter) lifted to the hemisphere (Malley's method, so
/// cosine-distributed), and `r_i = μ⁻¹(ξ_i)` places it at the membership's distance.
pub fn ao_containment(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    normal: Vec3,
    samples: &PixelSamples,
) -> f32 {
    let (t, b) = tangent_frame(normal);
    let mut free = 0u32;
    for i in 0..samples.len() {
        let [px, py] = samples.disk_point(i);
        let pz = (1.0 - px * px - py * py).max(0.0).sqrt();
        let p = x + (t * px + b * py + normal * pz) * samples.containment_radius(i);
        if f(p) >= 0.0 {
            free += 1;
        }
    }
    free as f32 / samples.len().max(1) as f32
}
