//! The filters of the AO term and the bent normal between the AO pass and shading: the
//! edge-aware à-trous filter ([`Denoise::EdgeAware`]), the CPU twin of `wgsl/denoise.wgsl`, and
//! the paper's 4×4 box ([`Denoise::Box4`], `cpu::interleave`).

use glam::Vec3;
use rayon::prelude::*;

use crate::contract::{AoParams, Denoise, EdgeAware};
use crate::cpu::ao_texel::AoTexel;

/// The à-trous transform's 3×3 kernel, (1, 2, 1) / 4 a side.
pub const KERNEL: [f32; 3] = [0.25, 0.5, 0.25];

/// The weight of a tap at `q` with normal `nq`, seen from the pixel at `p` with normal `np`,
/// before its kernel weight: 0 past either cut-off (a depth step, a crease), else the product
/// of the tangent-plane, normal and distance terms of [`EdgeAware`], the distance's scale
/// shrunk by √`last_weight` (1 / the frames accumulated: the noise's deviation falls so).
pub fn edge_weight(e: &EdgeAware, last_weight: f32, p: Vec3, np: Vec3, q: Vec3, nq: Vec3) -> f32 {
    let d = np.dot(q - p);
    let c = np.dot(nq);
    if d.abs() > e.plane_cutoff || c < e.normal_cutoff {
        return 0.0;
    }
    let plane = d / e.plane;
    let far = q - p;
    let far2 = far.dot(far) / (e.distance * e.distance * last_weight);
    // c³², by five squarings.
    let c2 = c * c;
    let c4 = c2 * c2;
    let c8 = c4 * c4;
    let c16 = c8 * c8;
    (-(plane * plane) - far2).exp() * (c16 * c16)
}

/// One iteration of the filter at a step of `step` pixels: each hit pixel's AO and bent normal
/// become the weighted mean of its 3×3 taps `step` apart that hit, each at its view depth along
/// its view ray `rays[j]` (`raymarch::view_ray`); misses keep theirs. Rows in parallel.
pub fn atrous_step(
    texels: &[AoTexel],
    rays: &[Vec3],
    (width, height): (u32, u32),
    step: i64,
    e: &EdgeAware,
    last_weight: f32,
) -> Vec<AoTexel> {
    let (w, h) = (width as i64, height as i64);
    // Each texel's point, once: the taps of nine pixels read it.
    let points: Vec<Vec3> = texels.iter().zip(rays).map(|(t, r)| *r * t.z).collect();
    let mut out = texels.to_vec();
    out.par_chunks_mut(width as usize)
        .enumerate()
        .for_each(|(y, row)| {
            let y = y as i64;
            for (x, out) in (0..w).zip(row) {
                let i = (y * w + x) as usize;
                let centre = texels[i];
                if centre.z < 0.0 {
                    continue;
                }
                let p = points[i];
                let mut sum = [0.0f32; 4];
                let mut total = 0.0f32;
                for (ky, &hy) in KERNEL.iter().enumerate() {
                    for (kx, &hx) in KERNEL.iter().enumerate() {
                        let qx = x + step * (kx as i64 - 1);
                        let qy = y + step * (ky as i64 - 1);
                        if qx < 0 || qy < 0 || qx >= w || qy >= h {
                            continue;
                        }
                        let j = (qy * w + qx) as usize;
                        let tap = texels[j];
                        if tap.z < 0.0 {
                            continue;
                        }
                        let weight = hx
                            * hy
                            * edge_weight(e, last_weight, p, centre.normal, points[j], tap.normal);
                        if weight > 0.0 {
                            let v = [tap.ao, tap.bent.x, tap.bent.y, tap.bent.z];
                            for (s, v) in sum.iter_mut().zip(v) {
                                *s += weight * v;
                            }
                            total += weight;
                        }
                    }
                }
                // The centre always counts (its own plane and normal), unless its values are
                // NaN.
                if total > 0.0 {
                    let [ao, bx, by, bz] = sum.map(|s| s / total);
                    *out = AoTexel {
                        ao,
                        bent: Vec3::new(bx, by, bz),
                        ..centre
                    }
                    .stored();
                }
            }
        });
    out
}

/// The whole edge-aware filter of `frames` accumulated frames: `e.iterations` à-trous steps of
/// 1, 2, 4, … pixels.
pub fn edge_aware_filter(
    texels: &[AoTexel],
    rays: &[Vec3],
    size: (u32, u32),
    e: &EdgeAware,
    frames: u32,
) -> Vec<AoTexel> {
    let last_weight = crate::contract::accumulate_weight(frames.max(1) - 1);
    let mut v = texels.to_vec();
    for i in 0..e.iterations {
        v = atrous_step(&v, rays, size, 1 << i, e, last_weight);
    }
    v
}

/// The filter `params` names of the AO texels of a frame (pixel `i`'s view ray `rays[i]`, its
/// view depth `depth[i]`): none, the 4×4 box (GPU twin: `fs_interleave`, wgsl/interleave.wgsl)
/// or the edge-aware filter (`fs_denoise`, wgsl/denoise.wgsl).
pub fn filter_pass(
    params: &AoParams,
    texels: Vec<AoTexel>,
    depth: &[f32],
    rays: &[Vec3],
    w: u32,
    h: u32,
) -> Vec<AoTexel> {
    match params.denoise {
        Denoise::None => texels,
        Denoise::Box4 => {
            let channel = |f: fn(&AoTexel) -> f32| {
                let v: Vec<f32> = texels.iter().map(f).collect();
                crate::cpu::interleave::interleave_filter(
                    &v,
                    depth,
                    w,
                    h,
                    params.filter_depth_limit,
                )
            };
            let (ao, bx, by, bz) = (
                channel(|t| t.ao),
                channel(|t| t.bent.x),
                channel(|t| t.bent.y),
                channel(|t| t.bent.z),
            );
            texels
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    if !depth[i].is_finite() {
                        return *t;
                    }
                    AoTexel {
                        ao: ao[i],
                        bent: Vec3::new(bx[i], by[i], bz[i]),
                        ..*t
                    }
                    .stored()
                })
                .collect()
        }
        Denoise::EdgeAware => {
            edge_aware_filter(&texels, rays, (w, h), &params.edge_aware, params.accumulate)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Texels and view rays of points seen from the camera at the origin looking along +z.
    fn texels(points: &[(Vec3, Vec3, f32)]) -> (Vec<AoTexel>, Vec<Vec3>) {
        let texels = points
            .iter()
            .map(|&(p, n, ao)| {
                AoTexel {
                    ao,
                    z: p.z,
                    normal: n,
                    bent: n,
                }
                .stored()
            })
            .collect();
        // Seen along +z: the view ray to depth 1 of p is p / p.z.
        (texels, points.iter().map(|p| p.0 / p.0.z).collect())
    }

    /// The kernel sums to one, so a constant image stays constant.
    #[test]
    fn the_kernel_is_normalised_and_a_constant_stays() {
        assert_eq!(KERNEL.iter().sum::<f32>(), 1.0);
        let e = EdgeAware::for_radius(1.0);
        let points: Vec<(Vec3, Vec3, f32)> = (0..64)
            .map(|i| {
                (
                    Vec3::new((i % 8) as f32 * 0.01, (i / 8) as f32 * 0.01, 1.0),
                    -Vec3::Z,
                    0.25,
                )
            })
            .collect();
        let (t, rays) = texels(&points);
        let out = edge_aware_filter(&t, &rays, (8, 8), &e, 1);
        assert!(out.iter().all(|t| (t.ao - 0.25).abs() < 1e-6));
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
        let points: Vec<(Vec3, Vec3, f32)> = pixels
            .iter()
            .map(|&(p, n, a)| (p, n, if a { ao_a } else { ao_b }))
            .collect();
        let (t, rays) = texels(&points);
        let out = edge_aware_filter(&t, &rays, (w, h), &EdgeAware::for_radius(1.0), 1);
        out.iter().zip(&pixels).map(|(o, p)| (o.ao, p.2)).collect()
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
                Vec3::new((x - 32) as f32 * s * z, (y - 24) as f32 * s * z, z),
                -Vec3::Z,
                near,
            )
        };
        for (ao, near) in filtered_halves(surface, 0.3, 0.9) {
            let want = if near { 0.3 } else { 0.9 };
            assert!(
                (ao - want).abs() <= 1.0 / 255.0,
                "{ao} on the near side: {near}"
            );
        }
    }

    /// A 90° crease: the left half a wall (normal +x), the right half the floor it stands on
    /// (normal +y), meeting along the image's middle column, with AO 0.4 and 0.8, seen from 1.5
    /// away. The normals' cosine is 0 across it, below the cut-off cos 25°: each side keeps its
    /// AO within 1/255.
    #[test]
    fn nothing_leaks_across_a_crease() {
        let s = 0.01;
        let surface = |x: i64, y: i64| {
            let wall = x < 32;
            let d = (x - 32) as f32 * s;
            let z = 1.5 + (y - 24) as f32 * s;
            if wall {
                (Vec3::new(-0.2, -0.3 - d, z), Vec3::X, true)
            } else {
                (Vec3::new(-0.2 + d + s, -0.3, z), Vec3::Y, false)
            }
        };
        for (ao, wall) in filtered_halves(surface, 0.4, 0.8) {
            let want = if wall { 0.4 } else { 0.8 };
            assert!((ao - want).abs() <= 1.0 / 255.0, "{ao} on the wall: {wall}");
        }
    }

    /// On one plane the filter does average: independent noise of deviation 0.1 on a flat wall
    /// (pixels 0.01 R apart, so that the distance term hardly weighs) leaves less than a third of
    /// it. Measured 0.010: three iterations of the 3×3 kernel.
    #[test]
    fn noise_on_a_plane_is_averaged() {
        let mut rng = crate::numeric::SplitMix64(3);
        let (w, h) = (64u32, 48u32);
        let s = 0.01;
        let points: Vec<(Vec3, Vec3, f32)> = (0..(w * h) as i64)
            .map(|i| {
                let (x, y) = (i % w as i64, i / w as i64);
                let g: f64 = (0..12).map(|_| rng.next_f64()).sum::<f64>() - 6.0;
                (
                    Vec3::new((x - 32) as f32 * s, (y - 24) as f32 * s, 1.0),
                    -Vec3::Z,
                    (0.5 + 0.1 * g) as f32,
                )
            })
            .collect();
        let (t, rays) = texels(&points);
        let out = edge_aware_filter(&t, &rays, (w, h), &EdgeAware::for_radius(1.0), 1);
        let mean = out.iter().map(|t| t.ao as f64).sum::<f64>() / out.len() as f64;
        let sd = (out
            .iter()
            .map(|t| (t.ao as f64 - mean).powi(2))
            .sum::<f64>()
            / out.len() as f64)
            .sqrt();
        assert!(sd < 0.1 / 3.0, "{sd}");
    }
}
