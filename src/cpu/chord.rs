//! The free part of one chord as a [`FreeLength`] counts it: the CPU twin of
//! `wgsl/chord_volume.wgsl` and `wgsl/chord_first_hit.wgsl`, and what the f64 `exact` sums.
//!
//! A pipe model walks its chord `t ∈ [-h, h]` from the end on the tangent-plane side and hands
//! over each piece `[lo, hi]` it has resolved, in walk order, with the piece's free part. The
//! chord's other factors (height fields, reliefs) leave one interval, `clip`, of it open.

use crate::contract::FreeLength;
use crate::sdf::Scalar;

/// The running free length and first moment `∫ t dt` of a chord's open part.
#[derive(Clone, Copy, Debug)]
pub struct Chord<S: Scalar> {
    definition: FreeLength,
    clip: (S, S),
    free: S,
    moment: S,
    /// Where the free run under way ends so far (first hit).
    run_end: S,
    /// Whether the first run has begun to count (first hit).
    started: bool,
    /// Whether the first run is over, so that nothing further counts (first hit).
    done: bool,
    /// Gaps narrower than this are not solid: rounding between the pieces' ends.
    gap: S,
}

impl<S: Scalar> Chord<S> {
    /// A chord of half length `h` whose other factors leave `clip` open.
    pub fn new(definition: FreeLength, clip: (S, S), h: S) -> Self {
        Self {
            definition,
            clip,
            free: S::lit(0.0),
            moment: S::lit(0.0),
            run_end: -h,
            started: false,
            done: false,
            // 2^-20 of the chord: far below any occluder a pipe can resolve.
            gap: h * S::lit(1.0 / 1048576.0),
        }
    }

    /// The piece `[lo, hi]` of the chord, next in walk order, is free on `[free_lo, free_hi]`
    /// (empty when `free_hi <= free_lo`) and solid on the rest.
    pub fn piece(&mut self, hi: S, free_lo: S, free_hi: S) {
        let nonempty = free_hi > free_lo;
        match self.definition {
            FreeLength::Volume => {
                if nonempty {
                    self.add(free_lo, free_hi);
                }
            }
            FreeLength::FirstHit => {
                if self.done {
                    return;
                }
                if nonempty {
                    if self.started && free_lo > self.run_end + self.gap {
                        self.done = true;
                        return;
                    }
                    if self.add(free_lo, free_hi) {
                        self.started = true;
                    }
                    self.run_end = free_hi;
                }
                // The run ends at a solid point, or where the other factors' clip does.
                if self.started && (!nonempty || free_hi < hi || free_hi >= self.clip.1) {
                    self.done = true;
                }
            }
        }
    }

    /// Adds the free part `[lo, hi]` as far as the clip leaves it; whether anything was left.
    fn add(&mut self, lo: S, hi: S) -> bool {
        let l = lo.max(self.clip.0);
        let u = hi.min(self.clip.1);
        if u > l {
            let length = u - l;
            self.free = self.free + length;
            self.moment = self.moment + S::lit(0.5) * (l + u) * length;
            true
        } else {
            false
        }
    }

    /// Whether nothing further along the chord can count (the first hit has been passed).
    pub fn done(&self) -> bool {
        self.done
    }

    /// The free length.
    pub fn free(&self) -> S {
        self.free
    }

    /// `∫ t dt` over the free part, for the bent normal.
    pub fn moment(&self) -> S {
        self.moment
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chord [-1, 1] free on [-1, -0.5], solid to 0, free on [0, 1]: the volume counts 1.5,
    /// the first hit only the first run, 0.5.
    #[test]
    fn definitions_part_on_a_second_free_run() {
        for (definition, want) in [(FreeLength::Volume, 1.5), (FreeLength::FirstHit, 0.5)] {
            let mut c = Chord::new(definition, (-1.0f64, 1.0), 1.0);
            c.piece(-0.5, -1.0, -0.5);
            c.piece(0.0, 0.0, 0.0);
            c.piece(1.0, 0.0, 1.0);
            assert_eq!(c.free(), want, "{definition:?}");
        }
    }

    /// Adjacent free pieces are one run; a chord that starts in a solid starts its run where
    /// it leaves it; the clip cuts the run.
    #[test]
    fn first_hit_runs() {
        let mut c = Chord::new(FreeLength::FirstHit, (-1.0f64, 1.0), 1.0);
        c.piece(-0.6, -0.8, -0.6);
        c.piece(0.2, -0.6, 0.2);
        c.piece(0.6, 0.2, 0.4);
        c.piece(1.0, 0.8, 1.0);
        assert!((c.free() - 1.2).abs() < 1e-12, "{}", c.free());
        assert!(c.done());
        let mut c = Chord::new(FreeLength::FirstHit, (-0.5f64, 0.25), 1.0);
        c.piece(0.0, -1.0, 0.0);
        c.piece(1.0, 0.0, 1.0);
        assert!((c.free() - 0.75).abs() < 1e-12, "{}", c.free());
        // Moment of [-0.5, 0.25]: (0.25² - 0.5²) / 2.
        assert!((c.moment() - (0.0625 - 0.25) / 2.0).abs() < 1e-12);
    }
}
