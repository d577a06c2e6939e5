//! The depth buffer as the screen-space estimators read it: the CPU twin of
//! `wgsl/depth_buffer.wgsl`.

use glam::Vec3;

use crate::scene::Camera;

/// A frame's view depths and the pinhole projection that made them.
#[derive(Clone, Copy, Debug)]
pub struct DepthBuffer<'a> {
    pub width: u32,
    pub height: u32,
    /// View depth along the camera axis, row-major; infinite where the ray missed.
    pub depth: &'a [f32],
    pub position: Vec3,
    pub right: Vec3,
    pub up: Vec3,
    pub forward: Vec3,
    /// tan(fov_y / 2).
    pub tan_half_fov: f32,
}

impl<'a> DepthBuffer<'a> {
    /// The buffer of a `width`×`height` frame of `camera`, in the f32 values the GPU's uniform
    /// block holds.
    pub fn new(camera: &Camera, width: u32, height: u32, depth: &'a [f32]) -> Self {
        let (right, up, forward) = camera.frame();
        Self {
            width,
            height,
            depth,
            position: camera.position.as_vec3(),
            right: right.as_vec3(),
            up: up.as_vec3(),
            forward: forward.as_vec3(),
            tan_half_fov: (0.5 * camera.fov_y).to_radians().tan() as f32,
        }
    }

    /// The view depth of `p`: its distance from the camera along the camera axis.
    pub fn view_depth(&self, p: Vec3) -> f32 {
        (p - self.position).dot(self.forward)
    }

    /// The stored depth at the pixel that `p` projects into; infinite where there is nothing
    /// to occlude `p`: a miss, a point off screen or behind the camera.
    pub fn stored_depth(&self, p: Vec3) -> f32 {
        let d = p - self.position;
        let z = d.dot(self.forward);
        if z <= 0.0 {
            return f32::INFINITY;
        }
        let aspect = self.width as f32 / self.height as f32;
        // The inverse of `raymarch::camera_ray`: pixel i spans [i, i + 1) in u.
        let u =
            (d.dot(self.right) / z / (aspect * self.tan_half_fov) + 1.0) * 0.5 * self.width as f32;
        let v = (1.0 - d.dot(self.up) / z / self.tan_half_fov) * 0.5 * self.height as f32;
        if !(u >= 0.0 && v >= 0.0 && u < self.width as f32 && v < self.height as f32) {
            return f32::INFINITY;
        }
        self.depth[(v as u32 * self.width + u as u32) as usize]
    }
}
