//! Height maps: grids of heights in [0, 1] from a grayscale PNG (8 or 16 bit) or baked from
//! fractal value noise, sampled bilinearly. They shape `heightfield` objects and the
//! `displace` modifier. Decoding takes bytes, not paths: the caller reads the file.

use std::sync::Arc;

use crate::numeric::Real;
use crate::numeric::SplitMix64;

/// The largest side of a height map, in samples (a 4096² map is 64 MiB of f32).
pub const MAX_SIDE: u32 = 4096;

/// A `width`×`height` grid of heights in [0, 1], row-major; sample (0, 0) sits at the corner
/// u = v = 0 and sample (width − 1, height − 1) at u = v = 1.
#[derive(Clone)]
pub struct HeightMap {
    pub width: u32,
    pub height: u32,
    pub samples: Arc<[f32]>,
}

impl PartialEq for HeightMap {
    fn eq(&self, o: &Self) -> bool {
        (self.width, self.height) == (o.width, o.height) && self.samples == o.samples
    }
}

/// The dimensions and a content hash, not 65 536 numbers.
impl std::fmt::Debug for HeightMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let hash = self.samples.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, s| {
            (h ^ s.to_bits() as u64).wrapping_mul(0x0000_0100_0000_01b3)
        });
        write!(f, "HeightMap({}x{}, {hash:016x})", self.width, self.height)
    }
}

/// Parameters of fractal value noise: `octaves` layers, the first with `frequency` cells
/// across the map, each next one `lacunarity` times finer and `gain` times weaker.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fbm {
    pub octaves: u32,
    pub frequency: f64,
    pub lacunarity: f64,
    pub gain: f64,
    pub seed: u64,
    /// Samples per side of the baked map.
    pub resolution: u32,
}

impl Default for Fbm {
    fn default() -> Self {
        Self {
            octaves: 5,
            frequency: 4.0,
            lacunarity: 2.0,
            gain: 0.5,
            seed: 1,
            resolution: 257,
        }
    }
}

/// A lattice value in [0, 1) for cell corner (i, j) of octave `o`.
fn lattice(seed: u64, o: u32, i: i64, j: i64) -> f64 {
    let key = seed
        ^ (o as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
        ^ (i as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f)
        ^ (j as u64).wrapping_mul(0x1656_67b1_9e37_79f9);
    SplitMix64(key).next_f64()
}

impl HeightMap {
    /// Decodes a PNG, 8 or 16 bit, grey or colour (colour is reduced to its luma).
    pub fn from_png(bytes: &[u8]) -> Result<Self, String> {
        let img = image::load_from_memory_with_format(bytes, image::ImageFormat::Png)
            .map_err(|e| format!("not a readable PNG: {e}"))?;
        let (width, height) = (img.width(), img.height());
        if width < 2 || height < 2 || width > MAX_SIDE || height > MAX_SIDE {
            return Err(format!(
                "the height map is {width}x{height}; it needs 2 to {MAX_SIDE} samples a side"
            ));
        }
        let luma = img.into_luma16();
        let samples: Vec<f32> = luma.pixels().map(|p| p.0[0] as f32 / 65535.0).collect();
        Ok(Self {
            width,
            height,
            samples: samples.into(),
        })
    }

    /// A flat map of 2×2 zero samples: what stands for noise when a scene is only validated
    /// (`scene::ValidateOnly`).
    pub fn flat() -> Self {
        Self {
            width: 2,
            height: 2,
            samples: vec![0.0; 4].into(),
        }
    }

    /// Fractal value noise with smoothstep interpolation, stretched to span [0, 1] exactly (so
    /// that a height field's `height` and a displacement's `amplitude` are peak to valley).
    pub fn fbm(p: &Fbm) -> Self {
        Self::fbm_with_progress(p, &|_| {})
    }

    /// The work of [`HeightMap::fbm`]: samples times octaves.
    pub fn fbm_work(p: &Fbm) -> u64 {
        let n = p.resolution.clamp(2, MAX_SIDE) as u64;
        n * n * p.octaves as u64
    }

    /// [`HeightMap::fbm`], its rows in parallel, telling `progress` of each row's work.
    pub fn fbm_with_progress(p: &Fbm, progress: &(dyn Fn(u64) + Sync)) -> Self {
        use rayon::prelude::*;
        let n = p.resolution.clamp(2, MAX_SIDE);
        let total: f64 = (0..p.octaves).map(|o| p.gain.powi(o as i32)).sum();
        let mut samples = vec![0.0f64; (n * n) as usize];
        samples
            .par_chunks_mut(n as usize)
            .enumerate()
            .for_each(|(j, row)| {
                Self::fbm_row(p, n, j as u32, total, row);
                progress(n as u64 * p.octaves as u64);
            });
        let lo = samples.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = samples.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = if hi > lo { hi - lo } else { 1.0 };
        let samples: Vec<f32> = samples.iter().map(|s| ((s - lo) / span) as f32).collect();
        Self {
            width: n,
            height: n,
            samples: samples.into(),
        }
    }

    /// Row `j` of an `n`×`n` map of fractal noise into `row`, before the stretch; `total` the
    /// octaves' summed amplitudes.
    fn fbm_row(p: &Fbm, n: u32, j: u32, total: f64, row: &mut [f64]) {
        for (i, sample) in (0..n).zip(row.iter_mut()) {
            let (u, v) = (i as f64 / (n - 1) as f64, j as f64 / (n - 1) as f64);
            let mut sum = 0.0;
            let mut freq = p.frequency;
            let mut amp = 1.0;
            for o in 0..p.octaves {
                let (x, y) = (u * freq, v * freq);
                let (x0, y0) = (x.floor(), y.floor());
                let smooth = |t: f64| t * t * (3.0 - 2.0 * t);
                let (sx, sy) = (smooth(x - x0), smooth(y - y0));
                let (ix, iy) = (x0 as i64, y0 as i64);
                let c = |di: i64, dj: i64| lattice(p.seed, o, ix + di, iy + dj);
                let top = c(0, 0) + (c(1, 0) - c(0, 0)) * sx;
                let bottom = c(0, 1) + (c(1, 1) - c(0, 1)) * sx;
                sum += amp * (top + (bottom - top) * sy);
                freq *= p.lacunarity;
                amp *= p.gain;
            }
            *sample = sum / total.max(1e-12);
        }
    }

    fn at(&self, i: u32, j: u32) -> f32 {
        self.samples[(j * self.width + i) as usize]
    }

    /// The bilinear height at (u, v), each clamped to [0, 1]. Generic so that the f32 mirror,
    /// the f64 references and dual numbers share it; `wgsl/sdf_heightfield.wgsl`'s
    /// `height_bilinear` is its GPU twin, with the same clamping and cell choice.
    pub fn bilinear<S: Real>(&self, u: S, v: S) -> S {
        let (zero, one) = (S::lit(0.0), S::lit(1.0));
        let tx = u.clamp(zero, one) * S::lit((self.width - 1) as f64);
        let ty = v.clamp(zero, one) * S::lit((self.height - 1) as f64);
        // The cell: floor, but the last cell for the far edge (whole numbers, exact in f32).
        let i = tx.floor().min(S::lit((self.width - 2) as f64));
        let j = ty.floor().min(S::lit((self.height - 2) as f64));
        let fx = tx - i;
        let fy = ty - j;
        let s =
            |di: u32, dj: u32| S::lookup(i, j, |i, j| self.at(i as u32 + di, j as u32 + dj) as f64);
        let top = s(0, 0) + (s(1, 0) - s(0, 0)) * fx;
        let bottom = s(0, 1) + (s(1, 1) - s(0, 1)) * fx;
        top + (bottom - top) * fy
    }

    /// The largest slopes of the bilinear surface per unit of u and of v: within a cell
    /// ∂h/∂u varies linearly between its two edges, so the steepest edge difference bounds it.
    pub fn slope_bounds(&self) -> (f64, f64) {
        let (mut du, mut dv) = (0.0f64, 0.0f64);
        for j in 0..self.height {
            for i in 0..self.width {
                let h = self.at(i, j) as f64;
                if i + 1 < self.width {
                    du = du.max((self.at(i + 1, j) as f64 - h).abs());
                }
                if j + 1 < self.height {
                    dv = dv.max((self.at(i, j + 1) as f64 - h).abs());
                }
            }
        }
        (du * (self.width - 1) as f64, dv * (self.height - 1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(width: u32, height: u32, f: impl Fn(u32, u32) -> f32) -> HeightMap {
        let s: Vec<f32> = (0..height)
            .flat_map(|j| (0..width).map(move |i| (i, j)))
            .map(|(i, j)| f(i, j))
            .collect();
        HeightMap {
            width,
            height,
            samples: s.into(),
        }
    }

    /// Bilinear interpolation reproduces a plane exactly, corners included, and clamps.
    #[test]
    fn bilinear_reproduces_planes() {
        let m = map(5, 3, |i, j| 0.1 * i as f32 + 0.2 * j as f32);
        for (u, v) in [(0.0, 0.0), (1.0, 1.0), (0.3, 0.7), (0.5, 0.5), (1.5, -1.0)] {
            let (cu, cv) = (f64::clamp(u, 0.0, 1.0), f64::clamp(v, 0.0, 1.0));
            let expected = 0.1 * cu * 4.0 + 0.2 * cv * 2.0;
            assert!((m.bilinear(u, v) - expected).abs() < 1e-6, "{u} {v}");
        }
        let (du, dv) = m.slope_bounds();
        assert!((du - 0.4).abs() < 1e-6 && (dv - 0.4).abs() < 1e-6);
    }

    #[test]
    fn png_round_trip_8_and_16_bit() {
        let mut bytes = std::io::Cursor::new(Vec::new());
        let img = image::GrayImage::from_fn(4, 3, |x, y| image::Luma([(x * 60 + y) as u8]));
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        let m = HeightMap::from_png(bytes.get_ref()).unwrap();
        assert_eq!((m.width, m.height), (4, 3));
        assert!((m.at(3, 2) - 182.0 / 255.0).abs() < 1e-6);
        let mut bytes = std::io::Cursor::new(Vec::new());
        let img = image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_fn(2, 2, |x, _| {
            image::Luma([x as u16 * 65535])
        });
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        let m = HeightMap::from_png(bytes.get_ref()).unwrap();
        assert_eq!(m.at(1, 0), 1.0);
        assert!(HeightMap::from_png(b"not a png").is_err());
    }

    #[test]
    fn fbm_is_deterministic_and_in_range() {
        let p = Fbm {
            resolution: 33,
            ..Fbm::default()
        };
        let (a, b) = (HeightMap::fbm(&p), HeightMap::fbm(&p));
        assert_eq!(a, b);
        assert!(a.samples.iter().all(|s| (0.0..=1.0).contains(s)));
        let extremes = (
            a.samples.iter().copied().fold(1.0f32, f32::min),
            a.samples.iter().copied().fold(0.0f32, f32::max),
        );
        assert_eq!(extremes, (0.0, 1.0), "stretched to span [0, 1]");
        let spread = a.samples.iter().fold(0.0f32, |m, s| m.max(*s))
            - a.samples.iter().fold(1.0f32, |m, s| m.min(*s));
        assert!(spread > 0.2, "noise has relief: {spread}");
        let c = HeightMap::fbm(&Fbm { seed: 2, ..p });
        assert_ne!(a, c);
    }
}
