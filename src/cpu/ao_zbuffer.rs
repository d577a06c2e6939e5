//! The paper's z-buffer VAO (Section 3.2): pipes along the view ray through the tangent
//! sphere, each crossing z* read from the depth buffer. The CPU twin of `wgsl/ao_zbuffer.wgsl`.

use glam::Vec3;

use crate::cpu::ao_volumetric::PipeSet;
use crate::cpu::depth_buffer::DepthBuffer;
use crate::cpu::pipes::{free_length_beyond, pipe_at, pipe_openness};
use crate::numeric::tangent_frame;

/// V(x) ≈ free fraction of the tangent sphere (centre x + N R/2, radius R/2) with the depth
/// buffer's characteristic function: a point is solid when it lies behind the stored depth at
/// its pixel. Pipe i runs along the view ray `view` through q_i; the stored depth D there
/// crosses it at z* = (D − depth(q_i)) / (view · forward), and the pipe is free in front of
/// that (Eq. 7 with z* from the buffer instead of a Taylor step). Of `pipes` it reads the disk,
/// the rotation and the normalisation (Eq. 8 or WIS).
pub fn ao_zbuffer(
    depth: &DepthBuffer,
    x: Vec3,
    normal: Vec3,
    view: Vec3,
    radius: f32,
    pipes: &PipeSet,
) -> f32 {
    let disk = pipes.disk;
    let r = 0.5 * radius;
    let tangent_sphere_centre = x + normal * r;
    let (u, v) = tangent_frame(view);
    // How fast view depth grows along the pipe; at least the cosine at the image corner.
    let rate = view.dot(depth.forward).max(1e-3);
    let mut free = 0.0f32;
    let mut chords = 0.0f32;
    for i in 0..disk.len() {
        let (q, h) = pipe_at(pipes.disk_point(i), tangent_sphere_centre, (u, v), r);
        let z_star = (depth.stored_depth(q) - depth.view_depth(q)) / rate;
        // Free in front of the stored surface: the case g < 0 of the implicit estimator.
        free += free_length_beyond(z_star, -1.0, h);
        chords += 2.0 * h;
    }
    pipe_openness(free, chords, disk.len(), radius, pipes.normalization)
}
