//! The sample sets every backend uses: one source of truth, generated once in Rust.
//!
//! The GPU renderer uploads exactly these numbers; the CPU mirror reads them from the same
//! [`SampleSet`]. Generation is deterministic (seeded), so two renders are identical.

use std::f64::consts::PI;

use crate::numeric::SplitMix64;

/// Number of interleaved rotations: one per pixel of a repeating 4×4 tile (Section 3.3).
pub const ROTATION_COUNT: usize = 16;
/// Side of the interleaving tile and of the box filter.
pub const TILE: usize = 4;

/// Points and radii for the volumetric and containment estimators.
#[derive(Clone, Debug, PartialEq)]
pub struct SampleSet {
    /// Poisson-disk points in the unit disk, uniform by area (`(x_i, y_i)` of Eqs. 7–8).
    pub disk: Vec<[f32; 2]>,
    /// Stratified ξ_i in (0, 1), shuffled, for the containment test's radii r_i = μ⁻¹(ξ_i).
    pub radius_xi: Vec<f32>,
    /// Points in the unit ball, uniform by volume, for Crytek's SSAO kernel: directions on a
    /// Fibonacci sphere at radii ξ_i^(1/3), so radii and directions are both stratified.
    pub ball: Vec<[f32; 3]>,
    /// What the per-pixel pattern turns and shifts ([`DiskStrata`]).
    pub strata: DiskStrata,
}

/// The sample set as the per-pixel pattern ([`crate::contract::Decorrelation::PerPixel`]) reads
/// it: every stratified coordinate on a lattice of n points in [0, 1), which a pixel's
/// Cranley–Patterson shift moves rigidly (mod 1), so that each pixel's set stays one point a
/// stratum, and each point, over the shifts, covers its coordinate's range uniformly.
#[derive(Clone, Debug, PartialEq)]
pub struct DiskStrata {
    /// The disk point's direction from the centre, (cos θ_i, sin θ_i).
    pub direction: Vec<[f32; 2]>,
    /// Its r² on the lattice: (k + ½)/n, where k is the rank of its r² in the set, so that
    /// the n points lie one in each of n equal-area rings.
    pub area: Vec<f32>,
    /// Crytek's kernel: its direction's azimuth (cos φ_i, sin φ_i) on the Fibonacci sphere...
    pub ball_direction: Vec<[f32; 2]>,
    /// ...and its height ζ_i = (i + ½)/n, the point lying at z = 1 − 2ζ_i (one a band of equal
    /// area); its radius is ξ_i^(1/3), ξ_i being `radius_xi`, already a lattice.
    pub ball_height: Vec<f32>,
}

impl DiskStrata {
    /// The strata of `disk` and of the `n`-point Fibonacci ball kernel, in f64.
    pub fn of(disk: &[[f32; 2]]) -> Self {
        let n = disk.len();
        let r2: Vec<f64> = disk
            .iter()
            .map(|p| (p[0] as f64).powi(2) + (p[1] as f64).powi(2))
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| r2[a].total_cmp(&r2[b]).then(a.cmp(&b)));
        let mut area = vec![0.0f32; n];
        for (rank, &i) in order.iter().enumerate() {
            area[i] = ((rank as f64 + 0.5) / n as f64) as f32;
        }
        let direction = disk
            .iter()
            .map(|p| {
                let (x, y) = (p[0] as f64, p[1] as f64);
                let r = x.hypot(y);
                if r > 0.0 {
                    [(x / r) as f32, (y / r) as f32]
                } else {
                    [1.0, 0.0]
                }
            })
            .collect();
        let golden = PI * (3.0 - 5f64.sqrt());
        Self {
            direction,
            area,
            ball_direction: (0..n)
                .map(|i| {
                    let phi = golden * i as f64;
                    [phi.cos() as f32, phi.sin() as f32]
                })
                .collect(),
            ball_height: (0..n)
                .map(|i| ((i as f64 + 0.5) / n as f64) as f32)
                .collect(),
        }
    }
}

/// The side of the square tiles over which the per-pixel pattern's Hilbert curve runs.
pub const PATTERN_TILE: u32 = 64;
/// Roberts' R3 sequence, the Kronecker sequence of 1/φ₃, 1/φ₃², 1/φ₃³ (φ₃ the real root of
/// x⁴ = x + 1), in 32-bit fixed point: the d-th value of point k is (2³¹ + k·R3_FIXED[d]) mod
/// 2³², over 2³². Integer arithmetic, so that both backends compute the same bits.
pub const R3_FIXED: [u32; 3] = [3_518_319_155, 2_882_110_345, 2_360_945_575];
/// How far the pattern's index moves from one frame to the next. At least PATTERN_TILE² so
/// that no two pixels of a tile share a point within a frame or across frames, and chosen
/// (from 4096 to 5119) for the best worst case, over 4, 16 and 64 frames, of the smallest
/// toroidal distance between one pixel's points, relative to R3's own first points: 0.94.
pub const PATTERN_FRAME_STRIDE: u32 = 4383;
/// The rotations a pixel's jitter takes its angle from: the top 10 bits of its first value.
pub const PATTERN_ROTATIONS: usize = 1024;

/// The `(cos α, sin α)` of the [`PATTERN_ROTATIONS`] equally spaced angles, computed in f64.
pub fn pattern_rotation_table() -> Vec<[f32; 2]> {
    (0..PATTERN_ROTATIONS)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / PATTERN_ROTATIONS as f64;
            [a.cos() as f32, a.sin() as f32]
        })
        .collect()
}

/// The unit-ball kernel of `radius_xi.len()` points: the i-th Fibonacci-sphere direction at
/// radius ξ_i^(1/3) (the cube root makes the radii uniform by volume).
pub fn ball_kernel(radius_xi: &[f32]) -> Vec<[f32; 3]> {
    let n = radius_xi.len();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    radius_xi
        .iter()
        .enumerate()
        .map(|(i, &xi)| {
            let z = 1.0 - (2 * i + 1) as f64 / n as f64;
            let ring = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            let r = (xi as f64).cbrt();
            [
                (r * ring * phi.cos()) as f32,
                (r * ring * phi.sin()) as f32,
                (r * z) as f32,
            ]
        })
        .collect()
}

impl SampleSet {
    /// `n` samples from `seed`. Poisson-disk by Mitchell's best-candidate algorithm, then
    /// evened out by Lloyd relaxation (see [`lloyd_relax`]).
    pub fn new(n: usize, seed: u64) -> Self {
        let mut rng = SplitMix64(seed ^ 0x5dee_ce66_d1ce_5eed);
        let mut points: Vec<[f64; 2]> = Vec::with_capacity(n);
        const CANDIDATES: usize = 32;
        for _ in 0..n {
            let mut best = [0.0; 2];
            let mut best_d2 = -1.0;
            for _ in 0..CANDIDATES {
                let c = uniform_disk(rng.next_f64(), rng.next_f64());
                let d2 = points
                    .iter()
                    .map(|p| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2))
                    .fold(f64::INFINITY, f64::min);
                if d2 > best_d2 {
                    best_d2 = d2;
                    best = c;
                }
            }
            points.push(best);
        }
        lloyd_relax(&mut points, LLOYD_ITERATIONS);
        let mut radius_xi: Vec<f32> = (0..n)
            .map(|i| ((i as f64 + 0.5) / n as f64) as f32)
            .collect();
        for i in (1..n).rev() {
            let j = (rng.next_u64() % (i as u64 + 1)) as usize;
            radius_xi.swap(i, j);
        }
        let disk: Vec<[f32; 2]> = points.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
        Self {
            strata: DiskStrata::of(&disk),
            disk,
            ball: ball_kernel(&radius_xi),
            radius_xi,
        }
    }

    /// `n` samples of the given kind; the radii ξ_i are the same stratified shuffle for all.
    pub fn of_kind(kind: crate::contract::SampleSetKind, n: usize, seed: u64) -> Self {
        use crate::contract::SampleSetKind;
        let mut set = Self::new(n, seed);
        match kind {
            SampleSetKind::Poisson => {}
            SampleSetKind::Random => {
                let mut rng = SplitMix64(seed ^ 0x0bad_5eed);
                for p in &mut set.disk {
                    let [x, y] = uniform_disk(rng.next_f64(), rng.next_f64());
                    *p = [x as f32, y as f32];
                }
            }
            SampleSetKind::Spiral => {
                for (i, p) in set.disk.iter_mut().enumerate() {
                    let [x, y] = fibonacci_disk(i, n);
                    *p = [x as f32, y as f32];
                }
            }
            SampleSetKind::Progressive => {
                let mut rng = SplitMix64(seed ^ 0x9e0_9e55);
                let offset = [rng.next_f64(), rng.next_f64()];
                for (i, p) in set.disk.iter_mut().enumerate() {
                    let [x, y] = progressive_disk(i, offset);
                    *p = [x as f32, y as f32];
                }
            }
        }
        set.strata = DiskStrata::of(&set.disk);
        set
    }

    /// A set of the given points, radii and kernel, with their strata.
    pub fn from_parts(disk: Vec<[f32; 2]>, radius_xi: Vec<f32>, ball: Vec<[f32; 3]>) -> Self {
        Self {
            strata: DiskStrata::of(&disk),
            disk,
            radius_xi,
            ball,
        }
    }

    pub fn len(&self) -> usize {
        self.disk.len()
    }

    pub fn is_empty(&self) -> bool {
        self.disk.is_empty()
    }
}

/// Lloyd iterations applied to the best-candidate points.
const LLOYD_ITERATIONS: usize = 12;

/// Lloyd relaxation in the unit disk: each point moves to the centroid of its Voronoi cell,
/// measured on a fixed regular grid of about 64 cells per point. The points keep their
/// Poisson-disk spacing but cover area far more evenly, which is what the pipe estimator's
/// sum needs: at n = 32 it roughly halves the error on a straight occluder edge.
pub fn lloyd_relax(points: &mut [[f64; 2]], iterations: usize) {
    let n = points.len();
    if n < 2 {
        return;
    }
    let side = ((64 * n) as f64 * 4.0 / PI).sqrt().ceil() as usize;
    let grid: Vec<[f64; 2]> = (0..side * side)
        .map(|k| {
            let x = -1.0 + (2.0 * (k % side) as f64 + 1.0) / side as f64;
            let y = -1.0 + (2.0 * (k / side) as f64 + 1.0) / side as f64;
            [x, y]
        })
        .filter(|p| p[0] * p[0] + p[1] * p[1] < 1.0)
        .collect();
    let mut sums = vec![[0.0f64; 3]; n];
    for _ in 0..iterations {
        sums.iter_mut().for_each(|s| *s = [0.0; 3]);
        for g in &grid {
            let mut best = 0;
            let mut best_d2 = f64::INFINITY;
            for (i, p) in points.iter().enumerate() {
                let d2 = (p[0] - g[0]).powi(2) + (p[1] - g[1]).powi(2);
                if d2 < best_d2 {
                    best_d2 = d2;
                    best = i;
                }
            }
            sums[best][0] += g[0];
            sums[best][1] += g[1];
            sums[best][2] += 1.0;
        }
        for (p, s) in points.iter_mut().zip(&sums) {
            if s[2] > 0.0 {
                *p = [s[0] / s[2], s[1] / s[2]];
            }
        }
    }
}

/// The 16 `(cos α, sin α)` rotations of the interleaving tile, indexed by `x % 4 + 4 (y % 4)`.
/// Angles are spread so that neighbours in the tile differ by large angles.
pub fn rotation_table() -> [[f32; 2]; ROTATION_COUNT] {
    // A 4×4 Bayer matrix orders the 16 equally spaced angles over the tile.
    const BAYER: [usize; ROTATION_COUNT] = [0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5];
    let mut table = [[0.0; 2]; ROTATION_COUNT];
    for (slot, &k) in table.iter_mut().zip(BAYER.iter()) {
        let a = 2.0 * PI * k as f64 / ROTATION_COUNT as f64;
        *slot = [a.cos() as f32, a.sin() as f32];
    }
    table
}

/// The rotation index of pixel (x, y).
pub fn rotation_index(x: u32, y: u32) -> usize {
    (x as usize % TILE) + TILE * (y as usize % TILE)
}

/// Area-uniform point in the unit disk from two uniforms.
pub fn uniform_disk(u1: f64, u2: f64) -> [f64; 2] {
    let r = u1.sqrt();
    let a = 2.0 * PI * u2;
    [r * a.cos(), r * a.sin()]
}

/// The `i`-th of `n` points of a Fibonacci spiral in the unit disk: area-stratified (one point
/// per equal-area ring), deterministic. Lifted to the hemisphere it gives cosine-distributed
/// directions (Malley's method).
pub fn fibonacci_disk(i: usize, n: usize) -> [f64; 2] {
    let golden = PI * (3.0 - 5f64.sqrt());
    let r = ((i as f64 + 0.5) / n as f64).sqrt();
    let a = golden * i as f64;
    [r * a.cos(), r * a.sin()]
}

/// The `i`-th point of the progressive disk sequence: Roberts' R2 sequence (the Kronecker
/// sequence of the plastic number, whose every prefix is evenly spread over the unit square)
/// moved by `offset` and mapped onto the disk by Shirley and Chiu's concentric map, which keeps
/// area and adjacency. Every prefix of k points is a well-spread set of k: what the target-error
/// mode adds pipes from.
pub fn progressive_disk(i: usize, offset: [f64; 2]) -> [f64; 2] {
    // The plastic number, the real root of x³ = x + 1.
    const G: f64 = 1.324_717_957_244_746;
    let k = (i + 1) as f64;
    let u = (offset[0] + k / G).fract();
    let v = (offset[1] + k / (G * G)).fract();
    concentric_disk(u, v)
}

/// Shirley and Chiu's concentric map from the unit square onto the unit disk.
pub fn concentric_disk(u: f64, v: f64) -> [f64; 2] {
    let (a, b) = (2.0 * u - 1.0, 2.0 * v - 1.0);
    if a == 0.0 && b == 0.0 {
        return [0.0, 0.0];
    }
    let (r, phi) = if a.abs() > b.abs() {
        (a, PI / 4.0 * (b / a))
    } else {
        (b, PI / 2.0 - PI / 4.0 * (a / b))
    };
    [r * phi.cos(), r * phi.sin()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_set_is_deterministic_and_inside_the_disk() {
        let a = SampleSet::new(64, 7);
        assert_eq!(a, SampleSet::new(64, 7));
        assert_ne!(a, SampleSet::new(64, 8));
        assert!(a.disk.iter().all(|p| p[0] * p[0] + p[1] * p[1] < 1.0));
        assert!(a.radius_xi.iter().all(|&x| x > 0.0 && x < 1.0));
    }

    /// Best-candidate points keep a minimum spacing well above that of random points: for n
    /// points in a unit disk, a Poisson-disk set reaches ~0.7–0.8 of the hexagonal packing
    /// distance sqrt(2π / (√3 n)); independent random points get far below half of it.
    #[test]
    fn poisson_disk_points_are_spread() {
        let n = 64;
        let s = SampleSet::new(n, 1);
        let mut min_d = f64::INFINITY;
        for (i, p) in s.disk.iter().enumerate() {
            for q in &s.disk[i + 1..] {
                let d = (((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)) as f64).sqrt();
                min_d = min_d.min(d);
            }
        }
        let hex = (2.0 * PI / (3f64.sqrt() * n as f64)).sqrt();
        assert!(min_d > 0.5 * hex, "min spacing {min_d} vs hexagonal {hex}");
    }

    #[test]
    fn every_kind_is_deterministic_and_inside_the_disk() {
        use crate::contract::SampleSetKind;
        for kind in SampleSetKind::ALL {
            let a = SampleSet::of_kind(kind, 32, 3);
            assert_eq!(a, SampleSet::of_kind(kind, 32, 3), "{kind:?}");
            assert!(
                a.disk.iter().all(|p| p[0] * p[0] + p[1] * p[1] < 1.0),
                "{kind:?}"
            );
            assert_eq!(a.radius_xi, SampleSet::new(32, 3).radius_xi);
        }
        let spiral = SampleSet::of_kind(SampleSetKind::Spiral, 8, 1);
        let [x, y] = fibonacci_disk(5, 8);
        assert_eq!(spiral.disk[5], [x as f32, y as f32]);
    }

    /// The progressive set's prefixes are sets of their own: the first k points of 64 are the
    /// k-point set, and every prefix of 16 to 64 points (the target-error mode's batches) keeps
    /// a minimum spacing of 0.4 times the hexagonal packing distance (measured: at least 0.43),
    /// where 99% of sets of as many random points fall below 0.38 (at k = 16; 0.18 at 64).
    #[test]
    fn progressive_prefixes_are_spread() {
        use crate::contract::SampleSetKind;
        let all = SampleSet::of_kind(SampleSetKind::Progressive, 64, 1);
        for k in (4..=64).step_by(4) {
            let prefix = SampleSet::of_kind(SampleSetKind::Progressive, k, 1);
            assert_eq!(prefix.disk[..], all.disk[..k], "k = {k}");
        }
        for k in (16..=64).step_by(4) {
            let p = &all.disk[..k];
            let mut min_d = f64::INFINITY;
            for (i, a) in p.iter().enumerate() {
                for b in &p[i + 1..] {
                    let d = (((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)) as f64).sqrt();
                    min_d = min_d.min(d);
                }
            }
            let hex = (2.0 * PI / (3f64.sqrt() * k as f64)).sqrt();
            assert!(min_d >= 0.4 * hex, "k = {k}: {min_d} against {hex}");
        }
    }

    #[test]
    fn rotations_cover_sixteen_distinct_angles() {
        let t = rotation_table();
        for (i, a) in t.iter().enumerate() {
            assert!((a[0] * a[0] + a[1] * a[1] - 1.0).abs() < 1e-6);
            for b in &t[i + 1..] {
                assert!((a[0] - b[0]).abs() + (a[1] - b[1]).abs() > 1e-3);
            }
        }
    }
}
