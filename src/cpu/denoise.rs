//! The edge-aware à-trous filter of the AO term and the bent normal
//! ([`Denoise::EdgeAware`](crate::spec::Denoise::EdgeAware)): the CPU twin of
//! `wgsl/denoise.wgsl`.

use glam::Vec3;

use crate::spec::EdgeAware;

/// The B3-spline kernel of the à-trous transform, (1, 4, 6, 4, 1) / 16.
pub const B3: [f32; 5] = [1.0 / 16.0, 1.0 / 4.0, 3.0 / 8.0, 1.0 / 4.0, 1.0 / 16.0];

/// What the filter reads of the G-buffer at a pixel: its point (camera-relative, as the AO pass
/// saw it) and unit normal; `None` where the ray missed.
pub type Surface = Option<(Vec3, Vec3)>;

/// The weight of a tap at `q` with normal `nq`, seen from the pixel at `p` with normal `np`,
/// before its B3 weight: 0 past either cut-off (a depth step, a crease), else the product of
/// the tangent-plane, normal and distance terms of [`EdgeAware`].
pub fn edge_weight(e: &EdgeAware, p: Vec3, np: Vec3, q: Vec3, nq: Vec3) -> f32 {
    let d = np.dot(q - p);
    let c = np.dot(nq);
    if d.abs() > e.plane_cutoff || c < e.normal_cutoff {
        return 0.0;
    }
    let plane = d / e.plane;
    let far = (q - p).length() / e.distance;
    (-(plane * plane) - far * far).exp() * c.powf(e.normal_power)
}

/// One iteration of the filter at a step of `step` pixels: each hit pixel's value becomes the
/// weighted mean of its 5×5 taps `step` apart that hit; misses keep theirs.
pub fn atrous_step(
    values: &[[f32; 4]],
    surfaces: &[Surface],
    width: u32,
    height: u32,
    step: i64,
    e: &EdgeAware,
) -> Vec<[f32; 4]> {
    let (w, h) = (width as i64, height as i64);
    let mut out = values.to_vec();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let Some((p, np)) = surfaces[i] else {
                continue;
            };
            let mut sum = [0.0f32; 4];
            let mut total = 0.0f32;
            for (ky, &hy) in B3.iter().enumerate() {
                for (kx, &hx) in B3.iter().enumerate() {
                    let qx = x + step * (kx as i64 - 2);
                    let qy = y + step * (ky as i64 - 2);
                    if qx < 0 || qy < 0 || qx >= w || qy >= h {
                        continue;
                    }
                    let j = (qy * w + qx) as usize;
                    let Some((q, nq)) = surfaces[j] else {
                        continue;
                    };
                    let weight = hx * hy * edge_weight(e, p, np, q, nq);
                    if weight > 0.0 {
                        for (s, v) in sum.iter_mut().zip(values[j]) {
                            *s += weight * v;
                        }
                        total += weight;
                    }
                }
            }
            // The centre always counts (its own plane and normal), unless its values are NaN.
            if total > 0.0 {
                out[i] = sum.map(|s| s / total);
            }
        }
    }
    out
}

/// The whole filter: `e.iterations` à-trous steps of 1, 2, 4, … pixels.
pub fn edge_aware_filter(
    values: &[[f32; 4]],
    surfaces: &[Surface],
    width: u32,
    height: u32,
    e: &EdgeAware,
) -> Vec<[f32; 4]> {
    let mut v = values.to_vec();
    for i in 0..e.iterations {
        v = atrous_step(&v, surfaces, width, height, 1 << i, e);
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The kernel sums to one, so a constant image stays constant.
    #[test]
    fn b3_is_normalised_and_a_constant_stays() {
        assert_eq!(B3.iter().sum::<f32>(), 1.0);
        let e = EdgeAware::for_radius(1.0);
        let surfaces: Vec<Surface> = (0..64)
            .map(|i| Some((Vec3::new((i % 8) as f32 * 0.01, 0.0, 1.0), Vec3::Z)))
            .collect();
        let v = vec![[0.25, 0.0, 0.0, 1.0]; 64];
        let out = edge_aware_filter(&v, &surfaces, 8, 8, &e);
        assert!(
            out.iter()
                .all(|t| (t[0] - 0.25).abs() < 1e-6 && (t[3] - 1.0).abs() < 1e-6)
        );
    }

    /// Side `a` of a 64×48 image carrying AO `ao_a`, the other `ao_b`, through the whole filter
    /// at R = 1; every pixel's AO after it and the side it was on.
    fn filtered_halves(
        surface: impl Fn(i64, i64) -> (Vec3, Vec3, bool),
        ao_a: f32,
        ao_b: f32,
    ) -> Vec<(f32, bool)> {
        let (w, h) = (64u32, 48u32);
        let pixels: Vec<(Vec3, Vec3, bool)> = (0..(w * h) as i64)
            .map(|i| surface(i % w as i64, i / w as i64))
            .collect();
        let values: Vec<[f32; 4]> = pixels
            .iter()
            .map(|&(_, n, a)| [if a { ao_a } else { ao_b }, n.x, n.y, n.z])
            .collect();
        let surfaces: Vec<Surface> = pixels.iter().map(|&(p, n, _)| Some((p, n))).collect();
        let out = edge_aware_filter(&values, &surfaces, w, h, &EdgeAware::for_radius(1.0));
        out.iter().zip(&pixels).map(|(o, p)| (o[0], p.2)).collect()
    }

    /// A depth step: the left half of the image a wall 1 away, the right half a wall 3 away,
    /// both facing the camera, with AO 0.3 and 0.9. The filter's weights are 0 across it (the far
    /// wall lies 2 = 2 R off the near one's tangent plane, past the cut-off of 0.2 R), so every
    /// pixel keeps its side's AO within 1/255, the columns at the step included.
    #[test]
    fn nothing_leaks_across_a_depth_step() {
        let s = 0.01;
        let surface = |x: i64, y: i64| {
            let near = x < 32;
            let z = if near { 1.0 } else { 3.0 };
            (
                Vec3::new(x as f32 * s * z, y as f32 * s * z, z),
                -Vec3::Z,
                near,
            )
        };
        for (ao, near) in filtered_halves(surface, 0.3, 0.9) {
            let want = if near { 0.3 } else { 0.9 };
            assert!((ao - want).abs() <= 1.0 / 255.0, "{ao} on the {near} side");
        }
    }

    /// A 90° crease: the left half a wall (normal +x), the right half the floor it stands on
    /// (normal +y), meeting along the image's middle column, with AO 0.4 and 0.8. The normals'
    /// cosine is 0 across it, below the cut-off cos 25°: each side keeps its AO within 1/255.
    #[test]
    fn nothing_leaks_across_a_crease() {
        let s = 0.01;
        let surface = |x: i64, y: i64| {
            let wall = x < 32;
            let d = (x - 32) as f32 * s;
            if wall {
                (Vec3::new(0.0, -d, y as f32 * s), Vec3::X, true)
            } else {
                (Vec3::new(d + s, 0.0, y as f32 * s), Vec3::Y, false)
            }
        };
        for (ao, wall) in filtered_halves(surface, 0.4, 0.8) {
            let want = if wall { 0.4 } else { 0.8 };
            assert!((ao - want).abs() <= 1.0 / 255.0, "{ao} on the wall: {wall}");
        }
    }

    /// On one plane the filter does average: independent noise of deviation 0.1 on a flat wall
    /// (pixels 0.01 R apart, so that the distance term hardly weighs) leaves less than a third
    /// of it. Measured 0.008: the three iterations' B3 weights, Σw² ≈ 1/150.
    #[test]
    fn noise_on_a_plane_is_averaged() {
        let mut rng = crate::numeric::SplitMix64(3);
        let (w, h) = (64u32, 48u32);
        let s = 0.01;
        let surfaces: Vec<Surface> = (0..(w * h) as i64)
            .map(|i| {
                let (x, y) = (i % w as i64, i / w as i64);
                Some((Vec3::new(x as f32 * s, y as f32 * s, 1.0), -Vec3::Z))
            })
            .collect();
        let values: Vec<[f32; 4]> = (0..w * h)
            .map(|_| {
                let g: f64 = (0..12).map(|_| rng.next_f64()).sum::<f64>() - 6.0;
                [(0.5 + 0.1 * g) as f32, 0.0, 0.0, -1.0]
            })
            .collect();
        let out = edge_aware_filter(&values, &surfaces, w, h, &EdgeAware::for_radius(1.0));
        let mean = out.iter().map(|t| t[0] as f64).sum::<f64>() / out.len() as f64;
        let sd = (out
            .iter()
            .map(|t| (t[0] as f64 - mean).powi(2))
            .sum::<f64>()
            / out.len() as f64)
            .sqrt();
        assert!(sd < 0.1 / 3.0, "{sd}");
    }
}
