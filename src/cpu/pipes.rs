//! What the pipe estimators share (Eqs. 7–8): the CPU twin of `wgsl/pipes.wgsl`.

use glam::Vec3;

use crate::contract::Normalization;

/// The pipe through the pixel's disk point `[px, py]` (turned and shifted by its jitter), of the
/// tangent sphere with centre `c`, radius `r` and the frame `(u, v)` across the axis: its
/// centre q and its chord's half length h. GPU twin: `pipe_at` in `wgsl/pipes.wgsl`.
pub fn pipe_at([px, py]: [f32; 2], c: Vec3, (u, v): (Vec3, Vec3), r: f32) -> (Vec3, f32) {
    let h = r * (1.0 - px * px - py * py).max(0.0).sqrt();
    (c + (u * px + v * py) * r, h)
}

/// The free length of the chord `[-h, h]` when the surface crosses it at `z_star` and the pipe
/// enters the solid going up (`g < 0`) or down (`g > 0`) the axis.
pub fn free_length_beyond(z_star: f32, g: f32, h: f32) -> f32 {
    let z = z_star.clamp(-h, h);
    if g < 0.0 { z + h } else { h - z }
}

/// The free part `(lo, hi)` of the chord `[-h, h]` when the surface crosses it at `z_star`:
/// below the crossing when the pipe enters the solid going up the axis (`g < 0`), above it
/// when going down (`g > 0`). Its length is [`free_length_beyond`].
pub fn interval_beyond(z_star: f32, g: f32, h: f32) -> (f32, f32) {
    let z = z_star.clamp(-h, h);
    if g < 0.0 { (-h, z) } else { (z, h) }
}

/// The free part of the chord `[-h, h]` under the linear model `f + z g` (Eq. 7); a pipe
/// parallel to the surface (`|g| < parallel_eps`) is all free or all solid by the sign of f.
/// An empty part has `lo = hi`.
pub fn pipe_free_interval(f: f32, g: f32, h: f32, parallel_eps: f32) -> (f32, f32) {
    if g.abs() < parallel_eps {
        return if f >= 0.0 { (-h, h) } else { (h, h) };
    }
    interval_beyond(-f / g, g, h)
}

/// The free part of the piece `[lo, hi]` under the linear model `f + g (t − m)` of Eq. 7
/// around its centre m: up to z* = m − f/g where the walk enters the solid (g < 0), from it
/// where it leaves (g > 0), all or nothing by the sign of f where the piece runs parallel.
/// GPU twin: `linear_piece` in `wgsl/pipes.wgsl`.
pub fn linear_piece(f: f32, g: f32, m: f32, lo: f32, hi: f32, parallel_eps: f32) -> (f32, f32) {
    if g.abs() < parallel_eps {
        return if f >= 0.0 { (lo, hi) } else { (hi, hi) };
    }
    let z = (m - f / g).clamp(lo, hi);
    if g < 0.0 { (lo, z) } else { (z, hi) }
}

/// V from the summed free lengths and chord lengths of `n` pipes of a tangent sphere of
/// diameter `radius` (R): WIS `Σ Δz / Σ 2h` (1 when no pipe has a chord) or Eq. 8
/// `3 Σ Δz / (2 R n)`, clamped to [0, 1].
pub fn pipe_openness(
    free: f32,
    chords: f32,
    n: usize,
    radius: f32,
    normalization: Normalization,
) -> f32 {
    let v = match normalization {
        Normalization::Wis => {
            if chords > 0.0 {
                free / chords
            } else {
                1.0
            }
        }
        // No pipe (the target-error mode's certified-open sphere) is open.
        Normalization::Analytic if n == 0 => 1.0,
        Normalization::Analytic => 3.0 * free / (2.0 * radius * n as f32),
    };
    v.clamp(0.0, 1.0)
}

/// The standard error of the ratio V = Σ Δ / Σ w of `k` pipes (free lengths Δ_i, chord lengths
/// w_i), by the delta method: se² = k / (k − 1) · Σ (Δ_i − V w_i)² / (Σ w_i)², from the sums
/// Σ Δ, Σ w, Σ Δ², Σ Δ w and Σ w². It is the spread of independent pipes; a well-spread set
/// errs less, so it overstates the error where the pipes see smooth variation. 0 for k < 2.
/// GPU twin: `pipe_standard_error` in `wgsl/pipes_target.wgsl`.
pub fn pipe_standard_error(k: usize, sd: f32, sw: f32, sdd: f32, sdw: f32, sww: f32) -> f32 {
    if k < 2 || sw <= 0.0 {
        return 0.0;
    }
    let v = sd / sw;
    let residual = (sdd - 2.0 * v * sdw + v * v * sww).max(0.0);
    (residual * k as f32 / (k as f32 - 1.0)).sqrt() / sw
}

/// The share of the tangent sphere outside the free ball of radius f(c) about its centre c
/// (the distance function is 1-Lipschitz), for `clearance` = f(c)/r: 1 − (f(c)/r)³. Pipes that
/// all came out open may have missed an occluder there, and no more: under Eq. 6, V ≥ 1 minus
/// this. GPU twin: `unseen_share` in `wgsl/pipes_target.wgsl`.
pub fn unseen_share(clearance: f32) -> f32 {
    let c = clearance.clamp(0.0, 1.0);
    1.0 - c * c * c
}

/// The target-error mode's estimate of V's error after `k` pipes: their delta-method standard
/// error ([`pipe_standard_error`]), unless every pipe so far came out the same, all open or all
/// shut to within [`UNIFORM_PIPES`](crate::contract::UNIFORM_PIPES), where that spread is zero
/// whatever the pipes missed. Then it is what they may have missed: the `unseen` share of
/// the sphere ([`unseen_share`]) when all are open, all of it when all are shut (the free side
/// of the tangent point is there, unseen). GPU twin: `pipe_error_estimate` in
/// `wgsl/pipes_target.wgsl`.
pub fn pipe_error_estimate(k: usize, sums: [f32; 5], unseen: f32) -> f32 {
    let [sd, sw, sdd, sdw, sww] = sums;
    let uniform = crate::contract::UNIFORM_PIPES * sw;
    if sd >= sw - uniform {
        unseen
    } else if sd <= uniform {
        1.0
    } else {
        pipe_standard_error(k, sd, sw, sdd, sdw, sww)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The standard error from the five sums equals the delta method's formula written out on
    /// the pipes themselves, in f64: the residuals Δ_i − V w_i, their mean square times
    /// k / (k − 1), over (Σ w)².
    #[test]
    fn standard_error_from_sums_matches_the_residuals() {
        let pipes = [(0.9, 1.0), (0.2, 0.8), (0.6, 0.6), (0.0, 0.3), (1.2, 1.4)];
        let (sd, sw): (f64, f64) = pipes.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
        let v = sd / sw;
        let k = pipes.len() as f64;
        let residuals: f64 = pipes.iter().map(|(d, w)| (d - v * w).powi(2)).sum();
        let want = (residuals * k / (k - 1.0)).sqrt() / sw;
        let f = |g: fn(f64, f64) -> f64| pipes.iter().map(|&(d, w)| g(d, w)).sum::<f64>() as f32;
        let got = pipe_standard_error(
            pipes.len(),
            f(|d, _| d),
            f(|_, w| w),
            f(|d, _| d * d),
            f(|d, w| d * w),
            f(|_, w| w * w),
        );
        assert!((got as f64 - want).abs() < 1e-6, "{got} vs {want}");
        assert_eq!(pipe_standard_error(1, 0.5, 1.0, 0.25, 0.5, 1.0), 0.0);
    }

    /// Uniform pipes say nothing of what they missed: all open leaves the shell outside the free
    /// ball (1 − (1/2)³ = 7/8 for a ball of half the radius, none for the whole sphere, all of it
    /// for none), all shut everything; mixed pipes fall back to the standard error.
    #[test]
    fn uniform_pipes_are_judged_by_the_free_ball() {
        assert_eq!(unseen_share(0.5), 0.875);
        assert_eq!(unseen_share(1.3), 0.0);
        assert_eq!(unseen_share(-0.3), 1.0);
        let open = [4.0, 4.0, 4.0, 4.0, 4.0];
        assert_eq!(pipe_error_estimate(8, open, 0.875), 0.875);
        assert_eq!(pipe_error_estimate(8, [0.0, 4.0, 0.0, 0.0, 4.0], 0.0), 1.0);
        let mixed = [0.9, 1.0, 0.405, 0.45, 0.5];
        assert_eq!(
            pipe_error_estimate(8, mixed, 0.0),
            pipe_standard_error(8, 0.9, 1.0, 0.405, 0.45, 0.5)
        );
    }
}
