//! The 4×4 depth-aware box filter of interleaved sampling (Section 3.3): the CPU twin of
//! `wgsl/interleave.wgsl`.

use crate::contract::samples::TILE;

/// Averages each pixel's AO over the 4×4 window `[x-2, x+1] × [y-2, y+1]`, which holds each of
/// the 16 interleaved rotations once, skipping neighbours that missed (`depth` infinite) or
/// whose view depth differs from the centre by more than `depth_limit`.
pub fn interleave_filter(
    ao: &[f32],
    depth: &[f32],
    width: u32,
    height: u32,
    depth_limit: f32,
) -> Vec<f32> {
    let (w, h) = (width as i64, height as i64);
    let half = (TILE / 2) as i64;
    let mut out = ao.to_vec();
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let d0 = depth[i];
            if !d0.is_finite() {
                continue;
            }
            let mut sum = 0.0f32;
            let mut count = 0u32;
            for ny in (y - half)..(y - half + TILE as i64) {
                for nx in (x - half)..(x - half + TILE as i64) {
                    if nx < 0 || ny < 0 || nx >= w || ny >= h {
                        continue;
                    }
                    let j = (ny * w + nx) as usize;
                    if (depth[j] - d0).abs() <= depth_limit {
                        sum += ao[j];
                        count += 1;
                    }
                }
            }
            // The centre always counts unless its depth is NaN; then it keeps its own value.
            if count > 0 {
                out[i] = sum / count as f32;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_keeps_depth_edges() {
        // Left half near (depth 1, AO 0), right half far (depth 5, AO 1).
        let (w, h) = (8u32, 4u32);
        let depth: Vec<f32> = (0..w * h)
            .map(|i| if i % w < 4 { 1.0 } else { 5.0 })
            .collect();
        let ao: Vec<f32> = depth
            .iter()
            .map(|&d| if d < 2.0 { 0.0 } else { 1.0 })
            .collect();
        let out = interleave_filter(&ao, &depth, w, h, 0.5);
        assert_eq!(out, ao, "no value may leak across the depth edge");
        let smooth = interleave_filter(&ao, &depth, w, h, 10.0);
        assert!(
            smooth[3] > 0.0 && smooth[4] < 1.0,
            "without the limit it blurs"
        );
    }
}
