//! Inputs that both backends read from `contract` (and so that no GPU-vs-CPU test can check),
//! against derivations that do not use the code under test: the ray-traced estimator's
//! directions by statistical tests of the cosine distribution, and the SH basis of the
//! environment light by its orthonormality, integrated by quadrature.

use sdf_vao::contract::samples::fibonacci_disk;
use sdf_vao::environment::sh9;

/// The Kolmogorov–Smirnov statistic of `values` against the uniform distribution on [0, 1].
fn ks_uniform(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len() as f64;
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| (v - i as f64 / n).max((i + 1) as f64 / n - v))
        .fold(0.0, f64::max)
}

/// The ray directions, lifted from the disk as both backends lift them (z = √(1 − x² − y²)),
/// are cosine-distributed about the normal, p(ω) = cos θ / π:
/// - sin²θ is uniform on [0, 1], since P(cos θ ≥ c) = 1 − c²;
/// - the azimuth is uniform on [0, 2π);
/// - E[cos θ] = 2/3, E[x²] = E[y²] = 1/4 and E[x] = E[y] = 0 (∫ f cos θ / π dω in closed form).
///
/// The KS statistics must pass at the 5% level (1.36/√n) as independent uniform samples would;
/// the moments, to 2/n, a bound on the error of a rule of n equal-area rings for these smooth
/// integrands (E[cos θ] measured 1.5e-5 off at n = 256; its error falls as n^-1.5).
#[test]
fn ray_directions_are_cosine_distributed() {
    for n in [16usize, 64, 256, 1024] {
        let dirs: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let [x, y] = fibonacci_disk(i, n);
                [x, y, (1.0 - x * x - y * y).max(0.0).sqrt()]
            })
            .collect();
        for d in &dirs {
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-12 && d[2] >= 0.0, "n = {n}: {d:?}");
        }
        let critical = 1.36 / (n as f64).sqrt();
        let sin2: Vec<f64> = dirs.iter().map(|d| 1.0 - d[2] * d[2]).collect();
        let ks = ks_uniform(sin2);
        assert!(ks <= critical, "n = {n}: sin²θ KS {ks} > {critical}");
        let azimuth: Vec<f64> = dirs
            .iter()
            .map(|d| d[1].atan2(d[0]).rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU)
            .collect();
        let ks = ks_uniform(azimuth);
        assert!(ks <= critical, "n = {n}: azimuth KS {ks} > {critical}");
        let mean = |f: &dyn Fn(&[f64; 3]) -> f64| dirs.iter().map(f).sum::<f64>() / n as f64;
        let tolerance = 2.0 / n as f64;
        for (what, got, want) in [
            ("E[cos θ]", mean(&|d| d[2]), 2.0 / 3.0),
            ("E[x²]", mean(&|d| d[0] * d[0]), 0.25),
            ("E[y²]", mean(&|d| d[1] * d[1]), 0.25),
            ("E[x]", mean(&|d| d[0]), 0.0),
            ("E[y]", mean(&|d| d[1]), 0.0),
        ] {
            assert!(
                (got - want).abs() <= tolerance,
                "n = {n}: {what} = {got}, want {want} ± {tolerance}"
            );
        }
    }
}

/// The GPU's ray buffer holds the same disk points the CPU reads, in f32.
#[test]
fn the_gpu_ray_buffer_is_the_fibonacci_disk() {
    let settings = sdf_vao::scene::AoSettings {
        rays: 100,
        ..Default::default()
    };
    let ao = sdf_vao::contract::AoParams::new(&settings);
    let buffer = sdf_vao::gpu::ray_buffer(&ao);
    assert_eq!(buffer.len(), 100);
    for (i, r) in buffer.iter().enumerate() {
        let [x, y] = fibonacci_disk(i, 100);
        assert_eq!([r[0], r[1]], [x as f32, y as f32]);
    }
}

/// The nine SH basis functions of bands 0 to 2 are orthonormal on the sphere:
/// ∫ Y_i Y_j dω = δ_ij. A midpoint rule on a 200 × 400 (θ, φ) grid integrates these degree-4
/// polynomials to about 1e-5; the basis's constants are written to 6 digits, so 1e-4.
#[test]
fn sh_basis_is_orthonormal() {
    let (nt, np) = (200, 400);
    let mut gram = [[0.0f64; 9]; 9];
    for j in 0..nt {
        let theta = std::f64::consts::PI * (j as f64 + 0.5) / nt as f64;
        let weight =
            theta.sin() * (std::f64::consts::PI / nt as f64) * (std::f64::consts::TAU / np as f64);
        for i in 0..np {
            let phi = std::f64::consts::TAU * (i as f64 + 0.5) / np as f64;
            let d = glam::Vec3::new(
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            );
            let y = sh9(d);
            for a in 0..9 {
                for b in 0..9 {
                    gram[a][b] += weight * y[a] as f64 * y[b] as f64;
                }
            }
        }
    }
    for (a, row) in gram.iter().enumerate() {
        for (b, &g) in row.iter().enumerate() {
            let want = if a == b { 1.0 } else { 0.0 };
            assert!((g - want).abs() < 1e-4, "∫ Y{a} Y{b} = {g}");
        }
    }
}
