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
    /// Non-finite values each pass produced (`render --check-finite` reports them).
    pub non_finite: NonFinite,
    /// Distance-function evaluations of the AO pass, where the renderer counted them (the CPU
    /// does; the GPU does not).
    pub sdf_evals: Option<u64>,
}

/// Counts of NaN and infinite values per pass. Misses' infinite depth is by design and not
/// counted; everything else should be finite.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NonFinite {
    /// G-buffer of hits: position, depth, normal.
    pub raymarch: usize,
    pub ao: usize,
    /// The AO filter's output.
    pub denoise: usize,
    pub shade: usize,
}

impl NonFinite {
    pub fn total(&self) -> usize {
        self.raymarch + self.ao + self.denoise + self.shade
    }
}

/// How many of `values` are NaN or infinite.
pub fn count_non_finite<'a>(values: impl IntoIterator<Item = &'a f32>) -> usize {
    values.into_iter().filter(|v| !v.is_finite()).count()
}

impl Frame {
    pub fn hit(&self, i: usize) -> bool {
        self.depth[i].is_finite()
    }
}
