//! How the volumetric estimator finds the free part of one pipe's chord: the CPU twins of
//! `wgsl/pipe_taylor.wgsl`, `pipe_newton.wgsl`, `pipe_segments.wgsl`, `pipe_certified.wgsl`,
//! `pipe_refined.wgsl`, `subdivide.wgsl` and `pipe_march.wgsl` ([`PipeModel`]).
//!
//! Every model walks the chord `t ∈ [-h, h]` through q along the unit axis a, from the end on
//! the tangent-plane side (the caller orients a so), and hands each resolved piece to a
//! [`Chord`], which counts it by the chosen definition and may end the walk early.

use glam::Vec3;

use crate::contract::{MAX_PIPE_DEPTH, NEWTON_MIN_SLOPE, PIPE_MIN_DEPTH, PipeModel};
use crate::cpu::chord::Chord;
use crate::cpu::pipes::{interval_beyond, linear_piece, pipe_free_interval};

/// The scene's implicit part along a pipe, as the models evaluate it.
pub struct PipeField<'a> {
    /// f(p): one evaluation.
    pub value: &'a dyn Fn(Vec3) -> f32,
    /// f(p) and ∂f/∂a there by the chosen derivative (`ao::Derivative`).
    pub value_and_slope: &'a dyn Fn(Vec3, Vec3) -> (f32, f32),
    /// Below this |∂f/∂z| a piece counts as parallel to the surface (no division).
    pub parallel_eps: f32,
    /// Whether the slope comes with the value (dual numbers), so that every node of a
    /// subdivision takes both, as the GPU's `node_value` does.
    pub slope_with_value: bool,
}

/// The model and its budget.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelChoice {
    pub model: PipeModel,
    /// Segments, subdivision depth or evaluations (`ao::PipeModel::steps_range`).
    pub steps: u32,
    /// Newton steps refining the Taylor z* (the Taylor model only).
    pub newton_steps: u32,
    /// The refined model's leaf limit: a piece whose half length is at most this is decided by
    /// its Taylor step (`AoParams::pipe_leaf_half`).
    pub leaf_half: f32,
}

impl ModelChoice {
    /// The walk of a subdividing model (certified or refined) from the root of the chord
    /// through q along a, of half length h.
    pub fn subdivision(
        &self,
        (q, a, h): (Vec3, Vec3, f32),
        chord: Chord<f32>,
        parallel_eps: f32,
    ) -> Subdivision {
        let limits = match self.model {
            PipeModel::Refined => Limits {
                depth: MAX_PIPE_DEPTH,
                leaf_half: self.leaf_half,
                budget: self.steps,
            },
            _ => Limits {
                depth: self.steps,
                leaf_half: 0.0,
                budget: u32::MAX,
            },
        };
        Subdivision::new(q, a, h, limits, chord, parallel_eps)
    }
}

/// Where a subdivision stops halving: at `depth` (at most `MAX_PIPE_DEPTH`), at pieces no
/// longer than `2 leaf_half`, and where the node's share of `budget` evaluations would not
/// cover itself and its two halves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub depth: u32,
    pub leaf_half: f32,
    pub budget: u32,
}

/// Walks the chord of half length `h` through `q` along `a` with the chosen model.
pub fn pipe_free(
    choice: ModelChoice,
    field: &PipeField,
    q: Vec3,
    a: Vec3,
    h: f32,
    chord: &mut Chord<f32>,
) {
    let (lo, hi, _) = choice.model.steps_range();
    debug_assert!(
        (lo..=hi).contains(&choice.steps),
        "{:?} with {} steps (AoSettings::pipe_steps keeps them in range)",
        choice.model,
        choice.steps
    );
    match choice.model {
        PipeModel::Taylor if choice.newton_steps > 0 => {
            pipe_newton(field, q, a, h, choice.newton_steps, chord)
        }
        PipeModel::Taylor => pipe_taylor(field, q, a, h, chord),
        PipeModel::Segments => pipe_segments(field, q, a, h, choice.steps, chord),
        PipeModel::Certified | PipeModel::Refined => subdivide(
            field,
            choice.subdivision((q, a, h), *chord, field.parallel_eps),
            chord,
        ),
        PipeModel::March => pipe_march(field, q, a, h, choice.steps, chord),
    }
}

/// The paper's estimator: one Taylor step at the centre decides the whole chord.
/// GPU twin: `wgsl/pipe_taylor.wgsl`.
fn pipe_taylor(field: &PipeField, q: Vec3, a: Vec3, h: f32, chord: &mut Chord<f32>) {
    let (f, g) = (field.value_and_slope)(q, a);
    let (lo, hi) = pipe_free_interval(f, g, h, field.parallel_eps);
    chord.piece(h, lo, hi);
}

/// The Taylor crossing refined by Newton steps, each moving to z − f(q + z a) / (∂f/∂z there).
/// Refinement starts only from a slope of at least `NEWTON_MIN_SLOPE`: from a flatter one the
/// Taylor step lands far outside the chord and Newton wanders to any root; a step meeting such a
/// slope, or leaving the finite numbers, stops at the last good z.
/// GPU twin: `wgsl/pipe_newton.wgsl`.
fn pipe_newton(field: &PipeField, q: Vec3, a: Vec3, h: f32, steps: u32, chord: &mut Chord<f32>) {
    let (f, g) = (field.value_and_slope)(q, a);
    let (lo, hi) = if g.abs() < NEWTON_MIN_SLOPE {
        pipe_free_interval(f, g, h, field.parallel_eps)
    } else {
        let mut z = -f / g;
        for _ in 0..steps {
            let (fp, gp) = (field.value_and_slope)(q + a * z, a);
            let next = z - fp / gp;
            if gp.abs() < NEWTON_MIN_SLOPE || !next.is_finite() {
                break;
            }
            z = next;
        }
        interval_beyond(z, g, h)
    };
    chord.piece(h, lo, hi);
}

/// `k` equal segments, each decided by its own Taylor step at its centre (k = 1 is the paper's
/// estimator). GPU twin: `wgsl/pipe_segments.wgsl`.
fn pipe_segments(field: &PipeField, q: Vec3, a: Vec3, h: f32, k: u32, chord: &mut Chord<f32>) {
    let length = 2.0 * h / k as f32;
    let mut lo = -h;
    for j in 0..k {
        let hi = if j + 1 == k { h } else { lo + length };
        let m = 0.5 * (lo + hi);
        let (f, g) = (field.value_and_slope)(q + a * m, a);
        let (l, u) = linear_piece(f, g, m, lo, hi, field.parallel_eps);
        chord.piece(hi, l, u);
        if chord.done() {
            return;
        }
        lo = hi;
    }
}

/// Certified subdivision, in walk order: the segment of node (depth d, index i) is
/// `[-h + 2h i / 2^d, -h + 2h (i + 1) / 2^d]`. A node whose centre is at least half its length
/// from every surface (|f| ≥ L/2, f 1-Lipschitz) is wholly free or wholly solid; any other node
/// is halved until it is a leaf ([`Subdivision::at_leaf`]), where a Taylor step at the centre
/// decides. An open chord costs one node; the `certified` model's chord at most
/// 2^(depth+1) − 1, the `refined` model's at most its budget, each one evaluation with dual
/// numbers (a leaf's slope by differences adds one or two).
/// GPU twin: `wgsl/subdivide.wgsl`.
fn subdivide(field: &PipeField, mut walk: Subdivision, chord: &mut Chord<f32>) {
    loop {
        let p = walk.point();
        let (f, g) = if walk.at_leaf() || field.slope_with_value {
            (field.value_and_slope)(p, walk.a)
        } else {
            ((field.value)(p), 0.0)
        };
        if let Some(walked) = walk.advance(f, g) {
            *chord = walked;
            return;
        }
    }
}

/// [`subdivide`]'s walk as a state machine (`cpu::packets`): [`Subdivision::point`] is the
/// centre of the node it needs next, [`Subdivision::advance`] takes f and ∂f/∂z there.
#[derive(Clone, Copy, Debug)]
pub struct Subdivision {
    q: Vec3,
    a: Vec3,
    h: f32,
    /// The node (depth, index) under way.
    d: u32,
    i: u32,
    limits: Limits,
    /// Evaluations taken so far.
    used: u32,
    /// By how many evaluations in all the node at each depth on the way to the one under way
    /// must be done: its share of the budget (`wgsl/pipe_refined.wgsl`'s `pipe_ends`).
    ends: [u32; MAX_PIPE_DEPTH as usize + 1],
    /// The walk is certified free from -h up to here: the union of the free balls
    /// [m − f, m + f] met so far that reach back to it.
    free_to: f32,
    chord: Chord<f32>,
    parallel_eps: f32,
}

impl Subdivision {
    pub fn new(
        q: Vec3,
        a: Vec3,
        h: f32,
        limits: Limits,
        chord: Chord<f32>,
        parallel_eps: f32,
    ) -> Self {
        Self {
            q,
            a,
            h,
            d: 0,
            i: 0,
            limits,
            used: 0,
            ends: [limits.budget; MAX_PIPE_DEPTH as usize + 1],
            free_to: -h,
            chord,
            parallel_eps,
        }
    }

    /// The node's segment `[lo, hi]`.
    fn segment(&self) -> (f32, f32) {
        let scale = 1.0 / (1u32 << self.d) as f32;
        let lo = -self.h + 2.0 * self.h * (self.i as f32 * scale);
        let hi = -self.h + 2.0 * self.h * ((self.i + 1) as f32 * scale);
        (lo, hi)
    }

    pub fn point(&self) -> Vec3 {
        let (lo, hi) = self.segment();
        self.q + self.a * (0.5 * (lo + hi))
    }

    /// Whether the node is a leaf, which needs the slope: at the depth limit, or (below the
    /// root, which is halved wherever it is not certified) at depth `PIPE_MIN_DEPTH` or below
    /// and no longer than `2 leaf_half`, or where the node's share of the budget cannot pay for
    /// itself and both halves. A halved node's share, less its own evaluation, goes half to
    /// its first half (rounded up) and the rest, with whatever the first half left unspent,
    /// to its second. So a walk takes at most `budget` evaluations (for a budget of at least
    /// 3), and where the budget runs short the chord is cut evenly, each piece decided by its
    /// own Taylor step.
    pub fn at_leaf(&self) -> bool {
        if self.d == self.limits.depth {
            return true;
        }
        if self.d == 0 {
            return false;
        }
        if self.ends[self.d as usize].saturating_sub(self.used) < 3 {
            return true;
        }
        let (lo, hi) = self.segment();
        self.d >= PIPE_MIN_DEPTH && 0.5 * (hi - lo) <= self.limits.leaf_half
    }

    /// Takes f and ∂f/∂z (0 where not needed) at the node's centre: `Some` with the chord once
    /// the walk is over.
    pub fn advance(&mut self, f: f32, g: f32) -> Option<Chord<f32>> {
        let leaf = self.at_leaf();
        self.used += 1;
        let (lo, hi) = self.segment();
        let m = 0.5 * (lo + hi);
        let half = 0.5 * (hi - lo);
        if f > 0.0 && m - f <= self.free_to {
            self.free_to = self.free_to.max(m + f);
        }
        if f.abs() >= half {
            if f >= 0.0 {
                self.chord.piece(hi, lo, hi);
            } else {
                self.chord.piece(hi, hi, hi);
            }
        } else if leaf {
            let free = linear_piece(f, g, m, lo, hi, self.parallel_eps);
            leaf_piece(&mut self.chord, lo, hi, free, self.free_to.min(hi));
        } else {
            let end = self.ends[self.d as usize];
            self.d += 1;
            self.i *= 2;
            // The first half's share: half of what this node leaves, rounded up.
            self.ends[self.d as usize] = self.used + end.saturating_sub(self.used).div_ceil(2);
            return None;
        }
        // The next node in walk order: the right sibling, or the nearest ancestor's.
        self.i += 1;
        while self.d > 0 && self.i % 2 == 0 {
            self.d -= 1;
            self.i /= 2;
        }
        if self.d == 0 || self.chord.done() {
            return Some(self.chord);
        }
        // A second half ends where its parent does.
        self.ends[self.d as usize] = self.ends[self.d as usize - 1];
        None
    }
}

/// One pipe's walk by the models that run on packets (`cpu::ao_volumetric`): the paper's Taylor
/// step, or the certified subdivision, with f and ∂f/∂z from one evaluation on dual numbers.
#[derive(Clone, Copy, Debug)]
pub enum PipeWalk {
    Taylor {
        q: Vec3,
        h: f32,
        chord: Chord<f32>,
        parallel_eps: f32,
    },
    /// The certified or refined subdivision.
    Subdivision(Subdivision),
}

impl PipeWalk {
    /// Whether `choice` runs on packets: the paper's Taylor step and the certified and refined
    /// subdivisions with the slope from the value's evaluation (dual numbers); not Newton's
    /// steps, segments or march, nor a leaf's slope by differences.
    pub fn runs_on_packets(choice: ModelChoice, slope_with_value: bool) -> bool {
        slope_with_value
            && matches!(
                (choice.model, choice.newton_steps),
                (PipeModel::Taylor, 0) | (PipeModel::Certified | PipeModel::Refined, _)
            )
    }

    /// The walk of `choice` ([`PipeWalk::runs_on_packets`]) along the chord through q.
    pub fn new(
        choice: ModelChoice,
        (q, a, h): (Vec3, Vec3, f32),
        chord: Chord<f32>,
        parallel_eps: f32,
    ) -> Self {
        match choice.model {
            PipeModel::Certified | PipeModel::Refined => {
                Self::Subdivision(choice.subdivision((q, a, h), chord, parallel_eps))
            }
            _ => Self::Taylor {
                q,
                h,
                chord,
                parallel_eps,
            },
        }
    }

    pub fn point(&self) -> Vec3 {
        match self {
            Self::Taylor { q, .. } => *q,
            Self::Subdivision(walk) => walk.point(),
        }
    }

    /// As [`pipe_taylor`] and [`subdivide`] take f and ∂f/∂z at [`PipeWalk::point`].
    pub fn advance(&mut self, f: f32, g: f32) -> Option<Chord<f32>> {
        match self {
            Self::Taylor {
                h,
                chord,
                parallel_eps,
                ..
            } => {
                let (lo, hi) = pipe_free_interval(f, g, *h, *parallel_eps);
                chord.piece(*h, lo, hi);
                Some(*chord)
            }
            Self::Subdivision(walk) => walk.advance(f, g),
        }
    }
}

/// A leaf `[lo, hi]` whose linear model leaves `(l, u)` free, where the walk is certified free
/// up to `reach` (a ball met earlier, as the one beside a thin occluder's near face, which the
/// leaf's centre beyond its far face cannot see): free on the union of the two.
/// GPU twin: `leaf_piece` in `wgsl/subdivide.wgsl`.
fn leaf_piece(chord: &mut Chord<f32>, lo: f32, hi: f32, (l, u): (f32, f32), reach: f32) {
    if reach <= lo {
        chord.piece(hi, l, u);
    } else if u <= l || l <= reach {
        chord.piece(hi, lo, if u <= l { reach } else { u.max(reach) });
    } else {
        chord.piece(l, lo, reach);
        chord.piece(hi, l, u);
    }
}

/// Sphere tracing from the chord's tangent-plane end with at most `budget` evaluations: each
/// step is |f| (no surface is nearer) but at least 2h / (budget − 1), so that the budget always
/// reaches the far end. Between samples of opposite sign the crossing is the secant's root;
/// samples of one sign are taken to enclose no surface. GPU twin: `wgsl/pipe_march.wgsl`.
fn pipe_march(field: &PipeField, q: Vec3, a: Vec3, h: f32, budget: u32, chord: &mut Chord<f32>) {
    let min_step = 2.0 * h / (budget - 1) as f32;
    let mut t = -h;
    let mut ft = (field.value)(q + a * t);
    for _ in 1..budget {
        if t >= h {
            return;
        }
        let t1 = (t + ft.abs().max(min_step)).min(h);
        let f1 = (field.value)(q + a * t1);
        match (ft >= 0.0, f1 >= 0.0) {
            (true, true) => chord.piece(t1, t, t1),
            (false, false) => chord.piece(t1, t1, t1),
            (open_before, _) => {
                let root = t + (t1 - t) * (ft / (ft - f1));
                if open_before {
                    chord.piece(t1, t, root);
                } else {
                    chord.piece(t1, root, t1);
                }
            }
        }
        if chord.done() {
            return;
        }
        t = t1;
        ft = f1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contract::{FreeLength, MAX_PIPE_BUDGET};

    /// A slab solid for |t − 0.2| < 0.1 across the chord [-1, 1], planar: every model that cuts
    /// the chord finely enough (a piece no longer than the slab's distance to its
    /// neighbours' faces, here 1/4) finds both faces, and the first hit ends at the lower face.
    #[test]
    fn models_find_both_faces_of_a_slab() {
        let value = |p: Vec3| (p.z - 0.2).abs() - 0.1;
        let value_and_slope = |p: Vec3, a: Vec3| {
            let d = 1e-3;
            (value(p), (value(p + a * d) - value(p - a * d)) / (2.0 * d))
        };
        let field = PipeField {
            value: &value,
            value_and_slope: &value_and_slope,
            parallel_eps: 1e-3,
            slope_with_value: false,
        };
        for (model, steps) in [
            (PipeModel::Segments, 8),
            (PipeModel::Certified, 3),
            (PipeModel::Refined, 16),
            (PipeModel::March, 12),
        ] {
            let choice = ModelChoice {
                model,
                steps,
                newton_steps: 0,
                leaf_half: 1.0 / 32.0,
            };
            for (definition, want) in [(FreeLength::Volume, 1.8), (FreeLength::FirstHit, 1.1)] {
                let mut chord = Chord::new(definition, (-1.0, 1.0), 1.0);
                pipe_free(choice, &field, Vec3::ZERO, Vec3::Z, 1.0, &mut chord);
                assert!(
                    (chord.free() - want).abs() < 1e-4,
                    "{model:?} {definition:?}: {}",
                    chord.free()
                );
            }
        }
    }

    /// Stacks of thin slabs at pseudo-random heights and thicknesses across the chord [-1, 1]:
    /// fields on which a walk subdivides deep in several places.
    fn slab_stacks() -> Vec<Vec<(f32, f32)>> {
        let mut state = 0x2545_f491_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        (0..200)
            .map(|_| {
                let count = 1 + (next() * 4.0) as usize;
                (0..count)
                    .map(|_| (2.0 * next() - 1.0, 0.002 + 0.05 * next()))
                    .collect()
            })
            .collect()
    }

    /// A walk of `choice` over the union of `slabs` (centre, half thickness): its chord and how
    /// many evaluations it took.
    fn walk_slabs(choice: ModelChoice, slabs: &[(f32, f32)]) -> (f32, u32) {
        let value = |p: Vec3| {
            slabs
                .iter()
                .map(|&(c, t)| (p.z - c).abs() - t)
                .fold(f32::INFINITY, f32::min)
        };
        let count = std::cell::Cell::new(0u32);
        let value_and_slope = |p: Vec3, a: Vec3| {
            count.set(count.get() + 1);
            let d = 1e-3;
            (value(p), (value(p + a * d) - value(p - a * d)) / (2.0 * d))
        };
        let field = PipeField {
            value: &value,
            value_and_slope: &value_and_slope,
            parallel_eps: 1e-3,
            slope_with_value: true,
        };
        let mut chord = Chord::new(FreeLength::Volume, (-1.0, 1.0), 1.0);
        pipe_free(choice, &field, Vec3::ZERO, Vec3::Z, 1.0, &mut chord);
        (chord.free(), count.get())
    }

    /// The refined walk never takes more than its budget, at any budget.
    #[test]
    fn refined_walks_keep_to_their_budget() {
        for slabs in slab_stacks() {
            for budget in 3..=MAX_PIPE_BUDGET {
                let choice = ModelChoice {
                    model: PipeModel::Refined,
                    steps: budget,
                    newton_steps: 0,
                    leaf_half: 0.0,
                };
                let (_, used) = walk_slabs(choice, &slabs);
                assert!(used <= budget, "{used} > {budget} on {slabs:?}");
            }
        }
    }

    /// At the largest budget, with no leaf limit, the refined walk is the certified walk to
    /// depth 4 (31 nodes at most, all paid for), to the bit; so the budget's sharing binds only
    /// below it.
    #[test]
    fn the_largest_budget_is_the_certified_walk_to_depth_4() {
        for slabs in slab_stacks() {
            let refined = ModelChoice {
                model: PipeModel::Refined,
                steps: MAX_PIPE_BUDGET,
                newton_steps: 0,
                leaf_half: 0.0,
            };
            let certified = ModelChoice {
                model: PipeModel::Certified,
                steps: MAX_PIPE_DEPTH,
                ..refined
            };
            assert_eq!(walk_slabs(refined, &slabs), walk_slabs(certified, &slabs));
        }
    }
}
