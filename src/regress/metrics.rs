//! Image comparison metrics for regression testing, on 8-bit RGB images.

/// An 8-bit RGB image, row-major, 3 bytes a pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rgb8 {
    pub width: u32,
    pub height: u32,
    pub data: Vec<u8>,
}

impl Rgb8 {
    pub fn new(width: u32, height: u32, data: Vec<u8>) -> Self {
        debug_assert_eq!(data.len(), (width * height * 3) as usize);
        Self {
            width,
            height,
            data,
        }
    }

    pub fn pixels(&self) -> usize {
        (self.width * self.height) as usize
    }
}

/// How an actual image differs from its golden one. Differences are in [0, 1] (8-bit steps
/// divided by 255), per channel.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Metrics {
    /// The largest channel difference.
    pub max_abs: f64,
    /// Root mean square of the channel differences.
    pub rmse: f64,
    /// Pixels whose largest channel difference exceeds the threshold.
    pub over_threshold: usize,
    /// `over_threshold` over the pixel count.
    pub over_fraction: f64,
    /// Mean of NVIDIA's FLIP perceptual error map (0 = identical, 1 = maximal).
    pub flip_mean: f64,
    /// The difference's structure (`picture::structure`): the 99th percentile of the
    /// mean channel difference after a Gaussian blur of σ = 2 pixels, which keeps a coherent
    /// change (a band, a ring) and averages noise out. Reported, not held to a tolerance.
    #[serde(default)]
    pub structure: f64,
}

/// Compares `actual` with `golden`; `threshold` is the per-pixel threshold of
/// [`Metrics::over_threshold`]. Images of different sizes are an error, not a panic.
pub fn compare(golden: &Rgb8, actual: &Rgb8, threshold: f64) -> Result<Metrics, String> {
    if (golden.width, golden.height) != (actual.width, actual.height) {
        return Err(format!(
            "size differs: golden {}x{}, actual {}x{}",
            golden.width, golden.height, actual.width, actual.height
        ));
    }
    let mut max_abs = 0u8;
    let mut sum_sq = 0.0f64;
    let mut over = 0usize;
    for (g, a) in golden.data.chunks_exact(3).zip(actual.data.chunks_exact(3)) {
        let mut pixel_max = 0u8;
        for c in 0..3 {
            let d = g[c].abs_diff(a[c]);
            pixel_max = pixel_max.max(d);
            sum_sq += (d as f64 / 255.0).powi(2);
        }
        max_abs = max_abs.max(pixel_max);
        if pixel_max as f64 / 255.0 > threshold {
            over += 1;
        }
    }
    let n = golden.pixels().max(1);
    Ok(Metrics {
        max_abs: max_abs as f64 / 255.0,
        rmse: (sum_sq / (3 * n) as f64).sqrt(),
        over_threshold: over,
        over_fraction: over as f64 / n as f64,
        flip_mean: if golden.data == actual.data {
            0.0
        } else {
            flip_error_map(golden, actual)
                .iter()
                .map(|&e| e as f64)
                .sum::<f64>()
                / n as f64
        },
        structure: {
            let diffs: Vec<Option<f32>> = golden
                .data
                .chunks_exact(3)
                .zip(actual.data.chunks_exact(3))
                .map(|(g, a)| {
                    let d: f32 = (0..3).map(|c| a[c] as f32 - g[c] as f32).sum();
                    Some(d / (3.0 * 255.0))
                })
                .collect();
            crate::picture::structure(&diffs, golden.width, golden.height)
        },
    })
}

/// FLIP's per-pixel error, at the default 67 pixels per degree (a 0.7 m viewing distance from
/// a 24" monitor).
pub fn flip_error_map(golden: &Rgb8, actual: &Rgb8) -> Vec<f32> {
    let g = nv_flip::FlipImageRgb8::with_data(golden.width, golden.height, &golden.data);
    let a = nv_flip::FlipImageRgb8::with_data(actual.width, actual.height, &actual.data);
    nv_flip::flip(g, a, nv_flip::DEFAULT_PIXELS_PER_DEGREE).to_vec()
}

/// A false-colour heat map (FLIP's magma) of the per-pixel difference: the largest channel
/// difference, scaled so that the worst pixel is the brightest (black when identical).
pub fn heat_map(golden: &Rgb8, actual: &Rgb8) -> Rgb8 {
    let diffs: Vec<f32> = golden
        .data
        .chunks_exact(3)
        .zip(actual.data.chunks_exact(3))
        .map(|(g, a)| (0..3).map(|c| g[c].abs_diff(a[c])).max().unwrap_or(0) as f32)
        .collect();
    let worst = diffs.iter().copied().fold(0.0f32, f32::max).max(1.0);
    let scaled: Vec<f32> = diffs.iter().map(|d| d / worst).collect();
    let map = nv_flip::FlipImageFloat::with_data(golden.width, golden.height, &scaled);
    Rgb8::new(
        golden.width,
        golden.height,
        map.apply_color_lut(&nv_flip::magma_lut()).to_vec(),
    )
}

/// Golden | actual | heat map, side by side.
pub fn side_by_side(golden: &Rgb8, actual: &Rgb8, heat: &Rgb8) -> Rgb8 {
    let (w, h) = (golden.width as usize, golden.height as usize);
    let mut data = Vec::with_capacity(w * h * 9);
    for y in 0..h {
        for img in [golden, actual, heat] {
            data.extend_from_slice(&img.data[y * w * 3..(y + 1) * w * 3]);
        }
    }
    Rgb8::new(3 * golden.width, golden.height, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat(w: u32, h: u32, v: u8) -> Rgb8 {
        Rgb8::new(w, h, vec![v; (w * h * 3) as usize])
    }

    #[test]
    fn identical_images_have_zero_error() {
        let a = flat(8, 8, 100);
        let m = compare(&a, &a, 0.0).unwrap();
        assert_eq!(
            (m.max_abs, m.rmse, m.over_threshold, m.flip_mean),
            (0.0, 0.0, 0, 0.0)
        );
    }

    /// A uniform offset of 51 steps (0.2): max and RMSE are both 0.2, every pixel is over a
    /// 0.1 threshold and none over 0.3.
    #[test]
    fn uniform_offset() {
        let (a, b) = (flat(4, 4, 100), flat(4, 4, 151));
        let m = compare(&a, &b, 0.1).unwrap();
        assert!((m.max_abs - 0.2).abs() < 1e-12 && (m.rmse - 0.2).abs() < 1e-12);
        assert_eq!((m.over_threshold, m.over_fraction), (16, 1.0));
        assert_eq!(compare(&a, &b, 0.3).unwrap().over_threshold, 0);
        assert!(m.flip_mean > 0.0);
    }

    /// One channel of one pixel in 4×4 changed by 255: max 1, RMSE sqrt(1 / 48), one pixel over.
    #[test]
    fn single_channel_outlier() {
        let a = flat(4, 4, 0);
        let mut b = a.clone();
        b.data[5] = 255;
        let m = compare(&a, &b, 0.5).unwrap();
        assert_eq!(m.max_abs, 1.0);
        assert!((m.rmse - (1.0f64 / 48.0).sqrt()).abs() < 1e-12);
        assert_eq!((m.over_threshold, m.over_fraction), (1, 1.0 / 16.0));
    }

    #[test]
    fn size_mismatch_is_an_error() {
        assert!(compare(&flat(4, 4, 0), &flat(4, 5, 0), 0.0).is_err());
    }

    #[test]
    fn heat_map_is_black_where_equal() {
        let a = flat(4, 4, 10);
        let mut b = a.clone();
        b.data[0] = 200;
        let heat = heat_map(&a, &b);
        assert_eq!(
            &heat.data[3..6],
            &heat.data[6..9],
            "equal pixels share the zero colour"
        );
        assert_ne!(&heat.data[0..3], &heat.data[3..6]);
        let s = side_by_side(&a, &b, &heat);
        assert_eq!((s.width, s.height), (12, 4));
    }
}
