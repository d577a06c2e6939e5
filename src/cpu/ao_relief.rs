//! The self-occlusion factor of displaced surfaces, the paper's second height field (its
//! Fig. 12): the CPU twin of `wgsl/ao_relief.wgsl`.
//!
//! At a point x on a displaced object the rest of the scene sees the object's undisplaced base
//! surface, and the relief is a height field over that base: `amplitude · H` above it, H read at
//! the point's foot on the base's tangent plane at x (the tangent-space parametrisation), the
//! height measured by the base's own distance so that a curved base keeps its curvature. The
//! pipe estimator intersects each pipe's free part under this height field with the other
//! factors' (the product of characteristic functions).

use glam::Vec3;

use crate::cpu::ao_heightfield::UP_PARALLEL;
use crate::cpu::pipes::pipe_free_interval;
use crate::sdf::Program;

/// The tangent-space height field at one shaded point.
#[derive(Clone, Copy, Debug)]
pub struct Relief<'a> {
    pub program: &'a Program<'a>,
    /// The displaced object's index among the scene's top-level objects.
    pub index: usize,
    /// Its function in the program.
    pub id: usize,
    /// The point's foot on the base surface, x − N_b d_base(x).
    pub base_point: Vec3,
    /// The base surface's unit normal there.
    pub base_normal: Vec3,
}

/// The relief at x if x lies on a displaced top-level object (the nearest top-level object
/// there, first on a tie), with the base normal from central differences of step `step`.
pub fn relief_at<'a>(program: &'a Program<'a>, x: Vec3, step: f32) -> Option<Relief<'a>> {
    let mut nearest = None;
    let mut best = f32::INFINITY;
    for (i, (id, _)) in program.top_functions().enumerate() {
        let d = program.function_distance(id, x);
        if d < best {
            best = d;
            nearest = Some(i);
        }
    }
    let index = nearest.filter(|&i| program.functions[program.top[i]].object.is_relief_factor())?;
    let id = program.top[index];
    let f = |p: Vec3| program.base_distance(id, p);
    let g = crate::sdf::gradient(f, x, step);
    let base_normal = g.normalize();
    if !base_normal.is_finite() {
        return None;
    }
    Some(Relief {
        program,
        index,
        id,
        base_point: x - base_normal * f(x),
        base_normal,
    })
}

impl Relief<'_> {
    /// The relief's height at p's foot on the base tangent plane.
    fn height(&self, p: Vec3) -> f32 {
        let n = self.base_normal;
        self.program
            .relief_height(self.id, p - n * (p - self.base_point).dot(n))
    }

    /// Height of p above the base surface minus the relief's height: positive outside it.
    fn above(&self, p: Vec3) -> f32 {
        self.program.base_distance(self.id, p) - self.height(p)
    }

    /// The free part of the chord `[-h, h]` through q along `axis` that the relief leaves: read
    /// from the heights where the pipe runs along the base normal, z* = (a H − d_base(q)) / (a·N_b)
    /// with H at the pipe's foot on the tangent plane; otherwise a Taylor step on `above`, with a
    /// central difference of step `delta`.
    pub fn free(&self, q: Vec3, axis: Vec3, h: f32, delta: f32) -> (f32, f32) {
        let a_n = axis.dot(self.base_normal);
        if a_n.abs() >= UP_PARALLEL {
            let z = (-self.above(q) / a_n).clamp(-h, h);
            return if a_n > 0.0 { (z, h) } else { (-h, z) };
        }
        let f = self.above(q);
        let g = (self.above(q + axis * delta) - self.above(q - axis * delta)) / (2.0 * delta);
        pipe_free_interval(f, g, h, crate::contract::PARALLEL_EPS)
    }
}

/// Distance evaluations of [`relief_at`]: the nearest object (one evaluation of the scene),
/// its base distance and 6 for the gradient.
pub const RELIEF_SETUP_EVALS: u64 = 8;
