//! A rendered frame: linear colour, the AO term and view depth, per pixel, row-major.

/// What a renderer produces, whichever backend.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    /// Linear radiance.
    pub color: Vec<[f32; 3]>,
    /// The AO term in [0, 1]; 1 where the ray missed.
    pub ao: Vec<f32>,
    /// View depth along the camera axis; infinite where the ray missed.
    pub depth: Vec<f32>,
}

impl Frame {
    pub fn hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }
}
