//! Crytek's screen-space AO (Mittring 2007), a baseline: the CPU twin of `wgsl/ao_crytek.wgsl`.

use glam::Vec3;

use crate::cpu::decorrelate::PixelSamples;
use crate::cpu::depth_buffer::DepthBuffer;
use crate::numeric::tangent_frame;

/// The fraction of the pixel's kernel points around `x` (scaled to radius R, turned about the
/// view axis and shifted by its jitter) that the depth buffer does not hide. A point counts as
/// occluded when it lies behind the stored depth at its pixel, but by less than R (Crytek's
/// range check, so that a distant foreground object casts no halo). The kernel fills the
/// whole ball, so an open plane gives about 0.5: the darkening the paper calls unrealistic.
pub fn ao_crytek(
    depth: &DepthBuffer,
    x: Vec3,
    view: Vec3,
    radius: f32,
    samples: &PixelSamples,
) -> f32 {
    let (u, v) = tangent_frame(view);
    let mut occluded = 0u32;
    for i in 0..samples.len() {
        let [kx, ky, kz] = samples.ball_point(i);
        let p = x + (u * kx + v * ky + view * kz) * radius;
        let behind = depth.view_depth(p) - depth.stored_depth(p);
        if behind > 0.0 && behind < radius {
            occluded += 1;
        }
    }
    1.0 - occluded as f32 / samples.len().max(1) as f32
}
