//! Two figures of an AO picture against its reference that a mean error does not give
//! (docs/pictures.md): NVIDIA's FLIP of the AO-only images, and the structure of the error, the
//! 99th percentile of |AO − reference| after a Gaussian blur of σ = 2 pixels. An imprint of the
//! sample set (discs, rings, bands) is coherent error and survives the blur; noise that differs
//! from pixel to pixel averages out (a blur of σ = 2 divides independent noise by about 7).
//! FLIP is NVIDIA's C++, behind the `flip` feature (on with `tools`); the structure is plain
//! Rust, so the viewer scores by it without the C++.

/// σ of the structure figure's blur, in pixels.
pub const STRUCTURE_SIGMA: f64 = 2.0;

/// The structure of the error: `errors` holds AO − reference at each compared pixel (`None`
/// where the pixel is not compared: a miss, or a different surface). The signed error is
/// blurred by a separable Gaussian of σ = [`STRUCTURE_SIGMA`] and radius 3σ, edges clamped,
/// over the compared pixels only (each tap's weight renormalised over those), and the result is
/// the 99th percentile (nearest rank) of its magnitude at the compared pixels; 0 when none is.
pub fn structure(errors: &[Option<f32>], width: u32, height: u32) -> f64 {
    let (w, h) = (width as usize, height as usize);
    if errors.len() != w * h || w == 0 || h == 0 {
        return 0.0;
    }
    let radius = (3.0 * STRUCTURE_SIGMA).ceil() as i64;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|d| (-(d * d) as f64 / (2.0 * STRUCTURE_SIGMA * STRUCTURE_SIGMA)).exp())
        .collect();
    // The blurred error is the blur of (e m) over the blur of m, m the mask of compared pixels.
    let values: Vec<[f64; 2]> = errors
        .iter()
        .map(|e| match e {
            Some(e) => [*e as f64, 1.0],
            None => [0.0, 0.0],
        })
        .collect();
    let pass = |input: &[[f64; 2]], horizontal: bool| -> Vec<[f64; 2]> {
        let mut out = vec![[0.0; 2]; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut sum = [0.0; 2];
                for (k, weight) in kernel.iter().enumerate() {
                    let d = k as i64 - radius;
                    let (qx, qy) = if horizontal {
                        ((x as i64 + d).clamp(0, w as i64 - 1) as usize, y)
                    } else {
                        (x, (y as i64 + d).clamp(0, h as i64 - 1) as usize)
                    };
                    let v = input[qy * w + qx];
                    sum[0] += weight * v[0];
                    sum[1] += weight * v[1];
                }
                out[y * w + x] = sum;
            }
        }
        out
    };
    let blurred = pass(&pass(&values, true), false);
    let mut magnitudes: Vec<f64> = errors
        .iter()
        .zip(&blurred)
        .filter(|(e, _)| e.is_some())
        .map(|(_, b)| if b[1] > 0.0 { (b[0] / b[1]).abs() } else { 0.0 })
        .collect();
    if magnitudes.is_empty() {
        return 0.0;
    }
    magnitudes.sort_by(f64::total_cmp);
    let rank = ((0.99 * magnitudes.len() as f64).ceil() as usize).clamp(1, magnitudes.len());
    magnitudes[rank - 1]
}

/// FLIP (LDR, nv-flip, its default 67 pixels a degree) of the AO-only picture `ao` against the
/// reference's, both as the 8-bit grey that `render --ao-only` writes (the AO value itself, 1
/// where a ray missed), averaged over every pixel.
#[cfg(feature = "flip")]
pub fn flip(ao: &[f32], reference: &[f32], width: u32, height: u32) -> f64 {
    let grey = |v: &[f32]| -> Vec<u8> {
        v.iter()
            .flat_map(|&a| [crate::output::quantize8(a.clamp(0.0, 1.0)); 3])
            .collect()
    };
    let (a, r) = (grey(ao), grey(reference));
    if a == r {
        return 0.0;
    }
    let r = nv_flip::FlipImageRgb8::with_data(width, height, &r);
    let a = nv_flip::FlipImageRgb8::with_data(width, height, &a);
    let map = nv_flip::flip(r, a, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec();
    map.iter().map(|&e| e as f64).sum::<f64>() / map.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numeric::SplitMix64;

    /// A uniform error is all structure: the blur keeps it, so the figure is its size.
    #[test]
    fn a_uniform_error_keeps_its_size() {
        let e = vec![Some(0.1f32); 40 * 30];
        assert!((structure(&e, 40, 30) - 0.1).abs() < 1e-6);
    }

    /// Independent noise of standard deviation s leaves about s/(2σ√π) = s/7.1 after the blur
    /// (the Gaussian's ∑w² = 1/(4πσ²) in 2-D), and its 99th percentile about 2.58 times that:
    /// 0.036 for s = 0.1, where the noise's own 99th percentile is 0.258. Measured within 25%.
    #[test]
    fn independent_noise_averages_out() {
        let mut rng = SplitMix64(7);
        let (w, h) = (160u32, 120u32);
        let e: Vec<Option<f32>> = (0..w * h)
            .map(|_| {
                // A sum of 12 uniforms: nearly Gaussian, variance 1.
                let g: f64 = (0..12).map(|_| rng.next_f64()).sum::<f64>() - 6.0;
                Some((0.1 * g) as f32)
            })
            .collect();
        let s = structure(&e, w, h);
        let expected = 2.576 * 0.1 / (2.0 * STRUCTURE_SIGMA * std::f64::consts::PI.sqrt());
        assert!((s / expected - 1.0).abs() < 0.25, "{s} against {expected}");
    }

    /// Pixels left out (None) neither count nor leak into their neighbours: an error only on
    /// the compared half, next to garbage-free uncompared pixels, is kept whole.
    #[test]
    fn uncompared_pixels_do_not_dilute() {
        let (w, h) = (20u32, 10u32);
        let e: Vec<Option<f32>> = (0..w * h)
            .map(|i| if i % w < 10 { Some(0.2) } else { None })
            .collect();
        assert!((structure(&e, w, h) - 0.2).abs() < 1e-6);
        assert_eq!(structure(&vec![None; 200], w, h), 0.0);
    }

    #[cfg(feature = "flip")]
    #[test]
    fn identical_pictures_have_no_flip() {
        let a = vec![0.5f32; 64];
        assert_eq!(flip(&a, &a, 8, 8), 0.0);
        let mut b = a.clone();
        b[10] = 0.0;
        assert!(flip(&b, &a, 8, 8) > 0.0);
    }
}
