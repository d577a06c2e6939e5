//! Error of an AO image against its reference, over the pixels both renders hit on the same
//! surface.

/// Depths within this relative difference count as the same surface: CPU and GPU G-buffers
/// agree to about 1e-5 on one surface, while a silhouette pixel that one renderer hits and the
/// other misses, or hits on another object, differs by far more.
pub const SAME_SURFACE_DEPTH: f32 = 1e-3;

/// Error statistics of an AO image, in AO units (openness, 0 to 1).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AoError {
    pub mae: f64,
    pub rmse: f64,
    pub max_error: f64,
    /// The 99th percentile of the absolute error (nearest rank).
    pub p99_error: f64,
    /// Peak signal-to-noise ratio in dB with a peak of 1; infinite for identical images.
    pub psnr: f64,
    /// The pixels compared.
    pub pixels: usize,
    /// FLIP of the AO-only pictures (`picture::flip`), 0 until [`AoError::pictured`].
    #[serde(default)]
    pub flip: f64,
    /// The error's structure, the 99th percentile after a blur of σ = 2 px
    /// (`picture::structure`), 0 until [`AoError::pictured`].
    #[serde(default)]
    pub structure: f64,
}

impl AoError {
    /// These statistics with the picture's FLIP and structure: `ao` against `reference`, both
    /// `width`×`height`, with `errors` their signed differences ([`signed_errors`]).
    pub fn pictured(
        self,
        ao: &[f32],
        reference: &[f32],
        errors: &[Option<f32>],
        width: u32,
        height: u32,
    ) -> Self {
        Self {
            flip: crate::picture::flip(ao, reference, width, height),
            structure: crate::picture::structure(errors, width, height),
            ..self
        }
    }
}

/// The absolute error per pixel, `None` where the pixel is not compared: either render missed,
/// or their depths differ by more than [`SAME_SURFACE_DEPTH`].
pub fn abs_errors(
    ao: &[f32],
    depth: &[f32],
    ref_ao: &[f32],
    ref_depth: &[f32],
) -> Vec<Option<f32>> {
    signed_errors(ao, depth, ref_ao, ref_depth)
        .into_iter()
        .map(|e| e.map(f32::abs))
        .collect()
}

/// AO − reference per pixel, `None` where the pixel is not compared (as [`abs_errors`]).
pub fn signed_errors(
    ao: &[f32],
    depth: &[f32],
    ref_ao: &[f32],
    ref_depth: &[f32],
) -> Vec<Option<f32>> {
    ao.iter()
        .zip(depth)
        .zip(ref_ao.iter().zip(ref_depth))
        .map(|((&a, &d), (&ra, &rd))| {
            let same = d.is_finite()
                && rd.is_finite()
                && (d - rd).abs() <= SAME_SURFACE_DEPTH * d.abs().max(rd.abs());
            same.then_some(a - ra)
        })
        .collect()
}

/// The statistics of the compared pixels' errors; `None` when no pixel was compared.
pub fn ao_error(errors: &[Option<f32>]) -> Option<AoError> {
    let mut e: Vec<f64> = errors.iter().flatten().map(|&x| x as f64).collect();
    if e.is_empty() {
        return None;
    }
    e.sort_by(f64::total_cmp);
    let n = e.len() as f64;
    let mse = e.iter().map(|x| x * x).sum::<f64>() / n;
    // Nearest rank: the smallest value with at least 99% of the values at or below it.
    let rank = ((0.99 * n).ceil() as usize).clamp(1, e.len());
    Some(AoError {
        mae: e.iter().sum::<f64>() / n,
        rmse: mse.sqrt(),
        max_error: e[e.len() - 1],
        p99_error: e[rank - 1],
        psnr: if mse > 0.0 {
            -10.0 * mse.log10()
        } else {
            f64::INFINITY
        },
        pixels: e.len(),
        flip: 0.0,
        structure: 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-9
    }

    /// A uniform error of 0.1: every statistic is 0.1 and PSNR is 20 dB.
    #[test]
    fn uniform_error() {
        let e = ao_error(&vec![Some(0.1); 50]).unwrap();
        assert!(close(e.mae, 0.1f32 as f64) && close(e.rmse, 0.1f32 as f64));
        assert!(close(e.max_error, 0.1f32 as f64) && close(e.p99_error, 0.1f32 as f64));
        assert!((e.psnr - 20.0).abs() < 1e-5);
        assert_eq!(e.pixels, 50);
    }

    /// 99 zeros and one 1: MAE 0.01, RMSE 0.1, max 1, the 99th percentile still 0 (rank 99 of
    /// 100) and PSNR 20 dB. With 98 zeros and two ones the 99th percentile is 1.
    #[test]
    fn one_outlier_in_a_hundred() {
        let mut v = vec![Some(0.0f32); 99];
        v.push(Some(1.0));
        let e = ao_error(&v).unwrap();
        assert!(close(e.mae, 0.01) && close(e.rmse, 0.1) && close(e.max_error, 1.0));
        assert_eq!(e.p99_error, 0.0);
        assert!((e.psnr - 20.0).abs() < 1e-9);
        v[0] = Some(1.0);
        assert_eq!(ao_error(&v).unwrap().p99_error, 1.0);
    }

    #[test]
    fn identical_images_have_infinite_psnr() {
        let e = ao_error(&[Some(0.0), Some(0.0), None]).unwrap();
        assert_eq!((e.mae, e.max_error, e.pixels), (0.0, 0.0, 2));
        assert!(e.psnr.is_infinite());
        assert!(ao_error(&[None, None]).is_none());
    }

    /// Misses and pixels on different surfaces are left out; the same surface is compared.
    #[test]
    fn only_shared_surfaces_are_compared() {
        let inf = f32::INFINITY;
        let ao = [0.5, 0.5, 0.5, 0.5];
        let depth = [1.0, inf, 2.0, 3.0];
        let ref_ao = [0.25, 0.5, 0.0, 0.5];
        let ref_depth = [1.0000001, 1.0, 2.5, inf];
        let e = abs_errors(&ao, &depth, &ref_ao, &ref_depth);
        assert_eq!(e, vec![Some(0.25), None, None, None]);
    }
}
