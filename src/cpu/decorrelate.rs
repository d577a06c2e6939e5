//! Each pixel's view of the sample set: which rotation and shifts its [`Decorrelation`] gives
//! it, and the points, radii and kernel it then reads. The CPU twin of `wgsl/pattern_*.wgsl`
//! (the jitter) and `wgsl/samples_turned.wgsl` and `wgsl/samples_shifted.wgsl` (the points).

use crate::contract::samples::{
    DiskStrata, PATTERN_FRAME_STRIDE, PATTERN_ROTATIONS, PATTERN_TILE, R3_FIXED, SampleSet,
    rotation_index,
};
use crate::contract::{AoParams, Decorrelation, Jitter, Membership};

/// The index of `(x, y)` along the Hilbert curve that fills a [`PATTERN_TILE`]-sided square,
/// the tile repeating over the image. Consecutive indices are neighbouring pixels, so pixels
/// near each other take points far apart in the sequence's order, and so well spread values.
pub fn hilbert_index(x: u32, y: u32) -> u32 {
    let n = PATTERN_TILE;
    let (mut x, mut y) = (x % n, y % n);
    let mut d = 0;
    let mut s = n / 2;
    while s > 0 {
        let rx = u32::from(x & s > 0);
        let ry = u32::from(y & s > 0);
        d += s * s * ((3 * rx) ^ ry);
        // Turn the quadrant, so that the curve through it starts where the last one ended.
        if ry == 0 {
            if rx == 1 {
                x = n - 1 - x;
                y = n - 1 - y;
            }
            std::mem::swap(&mut x, &mut y);
        }
        s /= 2;
    }
    d
}

/// The top 24 bits of a fixed-point fraction, as the f32 it is exactly.
fn unit(v: u32) -> f32 {
    (v >> 8) as f32 * (1.0 / 16_777_216.0)
}

/// The per-pixel pattern's jitter at pixel (x, y) of frame `frame`: the R3 point at the pixel's
/// Hilbert index, moved on by [`PATTERN_FRAME_STRIDE`] a frame; its first value picks the
/// rotation, the others are the shifts. GPU twin: `pixel_jitter` in
/// `wgsl/pattern_per_pixel.wgsl`.
pub fn per_pixel_jitter(rotations: &[[f32; 2]], x: u32, y: u32, frame: u32) -> Jitter {
    let k = hilbert_index(x, y).wrapping_add(frame.wrapping_mul(PATTERN_FRAME_STRIDE));
    let v = R3_FIXED.map(|a| 0x8000_0000u32.wrapping_add(k.wrapping_mul(a)));
    let bits = PATTERN_ROTATIONS.trailing_zeros();
    Jitter {
        rotation: rotations[(v[0] >> (32 - bits)) as usize],
        shift: [unit(v[1]), unit(v[2])],
    }
}

/// The jitter of pixel (x, y) under `params`' decorrelation: none, the 4×4 tile's rotation
/// (`wgsl/pattern_tile4.wgsl`), or the per-pixel one.
pub fn pixel_jitter(params: &AoParams, x: u32, y: u32) -> Jitter {
    match params.decorrelation {
        Decorrelation::None => Jitter::NONE,
        Decorrelation::Tile4 => Jitter {
            rotation: params.rotations[rotation_index(x, y)],
            shift: [0.0, 0.0],
        },
        Decorrelation::PerPixel => {
            per_pixel_jitter(&params.pattern_rotations, x, y, params.frame_index)
        }
    }
}

/// `p` turned by `(cos α, sin α)`.
pub fn turn([x, y]: [f32; 2], [c, s]: [f32; 2]) -> [f32; 2] {
    [c * x - s * y, s * x + c * y]
}

/// A lattice coordinate moved by a Cranley–Patterson shift, mod 1.
fn shifted(lattice: f32, shift: f32) -> f32 {
    (lattice + shift).fract()
}

/// Disk point i of the per-pixel pattern: its direction, turned, at the radius of its shifted
/// share of the disk's area, √frac(σ_i + ξ₂). GPU twin: `disk_point` in
/// `wgsl/samples_shifted.wgsl`.
pub fn shifted_disk_point(s: &DiskStrata, i: usize, jitter: &Jitter) -> [f32; 2] {
    let [x, y] = turn(s.direction[i], jitter.rotation);
    let r = shifted(s.area[i], jitter.shift[0]).sqrt();
    [x * r, y * r]
}

/// μ⁻¹(ξ) in f32: where the containment test's shifted sample lies. GPU twin:
/// `membership_inverse` in `wgsl/samples_shifted.wgsl`.
pub fn membership_inverse(membership: Membership, xi: f32, radius: f32) -> f32 {
    match membership {
        Membership::Step => radius,
        Membership::Linear => radius * xi,
        Membership::Sqrt => radius * xi * xi,
        Membership::Cubic => radius * xi.cbrt(),
        Membership::Exponential { tau } => -(1.0 - xi).ln() / tau as f32,
    }
}

/// One pixel's samples: the set turned by the jitter's rotation, and with the per-pixel
/// pattern also shifted along each stratified coordinate.
#[derive(Clone, Copy)]
pub struct PixelSamples<'a> {
    pub set: &'a SampleSet,
    /// r_i = μ⁻¹(ξ_i) of the unshifted set.
    pub containment_radii: &'a [f32],
    pub jitter: Jitter,
    /// Whether the shifts apply (the per-pixel pattern).
    pub shifted: bool,
    pub membership: Membership,
    pub radius: f32,
}

impl<'a> PixelSamples<'a> {
    pub fn new(params: &'a AoParams, jitter: Jitter) -> Self {
        Self {
            set: &params.samples,
            containment_radii: &params.containment_radii,
            jitter,
            shifted: params.decorrelation == Decorrelation::PerPixel,
            membership: params.membership,
            radius: params.radius,
        }
    }

    pub fn len(&self) -> usize {
        self.set.len()
    }

    pub fn is_empty(&self) -> bool {
        self.set.is_empty()
    }

    /// Disk point i: the set's, turned; shifted, its direction at the radius of its shifted
    /// share of the disk's area, √frac(σ_i + ξ₂).
    pub fn disk_point(&self, i: usize) -> [f32; 2] {
        if !self.shifted {
            return turn(self.set.disk[i], self.jitter.rotation);
        }
        shifted_disk_point(&self.set.strata, i, &self.jitter)
    }

    /// The containment test's radius of sample i: r_i, or μ⁻¹ of its shifted ξ.
    pub fn containment_radius(&self, i: usize) -> f32 {
        if !self.shifted {
            return self.containment_radii[i];
        }
        let xi = shifted(self.set.radius_xi[i], self.jitter.shift[1]);
        membership_inverse(self.membership, xi, self.radius)
    }

    /// Crytek's kernel point i in the unit ball: the set's, turned about the axis; shifted, at
    /// the shifted height 1 − 2 frac(ζ_i + ξ₂) of its Fibonacci azimuth and the shifted radius
    /// frac(ξ_i + ξ₃)^(1/3).
    pub fn ball_point(&self, i: usize) -> [f32; 3] {
        if !self.shifted {
            let [x, y, z] = self.set.ball[i];
            let [x, y] = turn([x, y], self.jitter.rotation);
            return [x, y, z];
        }
        let s = &self.set.strata;
        let z = 1.0 - 2.0 * shifted(s.ball_height[i], self.jitter.shift[0]);
        let ring = (1.0 - z * z).max(0.0).sqrt();
        let r = shifted(self.set.radius_xi[i], self.jitter.shift[1]).cbrt();
        let [x, y] = turn(s.ball_direction[i], self.jitter.rotation);
        [x * ring * r, y * ring * r, z * r]
    }
}

/// One pixel's rays of the ray-traced estimator: `count` points of the Fibonacci disk of
/// `ao_raytraced`, turned by the jitter, and shifted along their rings with the per-pixel
/// pattern.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelRays {
    pub count: u32,
    pub jitter: Jitter,
    pub shifted: bool,
}

impl PixelRays {
    /// The rays of `params` at the pixel with `jitter`.
    pub fn new(params: &AoParams, jitter: Jitter) -> Self {
        Self {
            count: params.rays,
            jitter,
            shifted: params.decorrelation == Decorrelation::PerPixel,
        }
    }

    /// `count` rays taken as they are.
    pub fn unturned(count: u32) -> Self {
        Self {
            count,
            jitter: Jitter::NONE,
            shifted: false,
        }
    }

    /// Ray i's disk point: turned; shifted, its direction at √frac((i + ½)/count + ξ₂). In
    /// f64, the reference's precision; the GPU's f32 twin is `ray_point` in
    /// `wgsl/samples_*.wgsl`.
    pub fn point(&self, i: usize) -> [f64; 2] {
        let [c, s] = self.jitter.rotation.map(f64::from);
        let n = self.count as usize;
        let [x, y] = crate::contract::samples::fibonacci_disk(i, n);
        let [x, y] = [c * x - s * y, s * x + c * y];
        if !self.shifted {
            return [x, y];
        }
        let r = x.hypot(y);
        let (ux, uy) = if r > 0.0 { (x / r, y / r) } else { (1.0, 0.0) };
        let area = ((i as f64 + 0.5) / n as f64 + self.jitter.shift[0] as f64).fract();
        let r = area.sqrt();
        [ux * r, uy * r]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hilbert index is a bijection of the tile onto 0..64², and consecutive indices are
    /// 4-neighbours: the two properties that make it a Hilbert curve's order of the pixels.
    #[test]
    fn hilbert_index_is_a_curve_through_the_tile() {
        let n = PATTERN_TILE;
        let mut at = vec![None; (n * n) as usize];
        for y in 0..n {
            for x in 0..n {
                let d = hilbert_index(x, y) as usize;
                assert!(at[d].is_none(), "index {d} twice");
                at[d] = Some((x as i32, y as i32));
            }
        }
        let at: Vec<(i32, i32)> = at.into_iter().map(|p| p.expect("every index")).collect();
        for w in at.windows(2) {
            let ((x0, y0), (x1, y1)) = (w[0], w[1]);
            assert_eq!(
                (x0 - x1).abs() + (y0 - y1).abs(),
                1,
                "{:?} -> {:?}",
                w[0],
                w[1]
            );
        }
        assert_eq!(hilbert_index(n + 3, 2 * n + 5), hilbert_index(3, 5));
    }

    /// The fixed-point R3 values are the f64 sequence frac(½ + k α_d), α_d = φ₃^-(d+1) with φ₃
    /// from x⁴ = x + 1 by fixed-point iteration, to within 2⁻²⁴ (the bits kept) plus k 2⁻³³ (the
    /// constants' rounding): within a frame's tile, k < 4096. The rotation is the table's
    /// entry at or below the first value's angle.
    #[test]
    fn the_fixed_point_sequence_is_r3() {
        let mut phi = 1.0f64;
        for _ in 0..200 {
            phi = (1.0 + phi).powf(0.25);
        }
        for (d, &a) in R3_FIXED.iter().enumerate() {
            assert_eq!(
                a,
                (phi.powi(-(d as i32 + 1)) * 2f64.powi(32)).round() as u32
            );
        }
        let rotations = crate::contract::samples::pattern_rotation_table();
        for (x, y) in [(0, 0), (5, 9), (63, 63), (17, 40), (100, 7)] {
            let j = per_pixel_jitter(&rotations, x, y, 0);
            let k = hilbert_index(x, y) as f64;
            let value = |d: i32| (0.5 + k * phi.powi(-(d + 1))).fract();
            for d in 1..3 {
                let e = (j.shift[d as usize - 1] as f64 - value(d)).abs();
                assert!(e.min(1.0 - e) < 2e-6, "({x}, {y}) value {d}: {e}");
            }
            let angle = j.rotation[1].atan2(j.rotation[0]) as f64;
            let e = (value(0) - angle.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU)
                .rem_euclid(1.0);
            // In [0, 1/1024) but for f32 rounding of the table's angle, either way.
            assert!(
                !(1.0 / 1024.0 + 1e-6..=1.0 - 1e-6).contains(&e),
                "({x}, {y}) angle: {e}"
            );
        }
    }

    /// One pixel's jitters over 4, 16 and 64 frames keep at least 0.9 of the smallest toroidal
    /// distance of R3's own first points (PATTERN_FRAME_STRIDE's criterion, measured 0.94), and
    /// pixels of a tile share none of their first 64 frames' points.
    #[test]
    fn frames_advance_each_pixel_along_a_well_spread_sequence() {
        let point = |k: u32| R3_FIXED.map(|a| unit(0x8000_0000u32.wrapping_add(k.wrapping_mul(a))));
        let spread = |pts: &[[f32; 3]]| {
            let mut m = f32::INFINITY;
            for (i, a) in pts.iter().enumerate() {
                for b in &pts[i + 1..] {
                    let d: f32 = (0..3)
                        .map(|t| {
                            let e = (a[t] - b[t]).abs();
                            e.min(1.0 - e).powi(2)
                        })
                        .sum();
                    m = m.min(d.sqrt());
                }
            }
            m
        };
        for frames in [4u32, 16, 64] {
            let own: Vec<[f32; 3]> = (0..frames).map(point).collect();
            for pixel in [0u32, 1, 777, 4095] {
                let pts: Vec<[f32; 3]> = (0..frames)
                    .map(|f| point(pixel + f * PATTERN_FRAME_STRIDE))
                    .collect();
                let q = spread(&pts) / spread(&own);
                assert!(q >= 0.9, "{frames} frames of pixel {pixel}: {q}");
            }
        }
        const { assert!(PATTERN_FRAME_STRIDE >= PATTERN_TILE * PATTERN_TILE) };
    }
}
