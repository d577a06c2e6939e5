//! The scene's distance as the CPU's estimators evaluate it: split into the parts the
//! volumetric estimator treats apart ([`Occluders`]), in f32, f64, on packets and on dual
//! numbers, counted, and restricted to the objects that can be nearest within a region
//! ([`Fields::within`]).

use std::borrow::Cow;
use std::sync::Arc;

use glam::{DVec3, Vec3};

use crate::cpu::ao_exact::LANES as CHORD_LANES;
use crate::cpu::ao_volumetric::PIPE_LANES;
use crate::cpu::packets::LANES;
use crate::cpu::{ao_heightfield, ao_relief};
use crate::dual::{Dual, DualVec};
use crate::lanes::LanesVec;
use crate::sdf::{Compiled, Program, Real, Vector};

/// Distance returned for "no surface" where a part of the scene is empty: large, finite, so
/// that differences of it are 0 and the pipe counts as parallel and free, as on the GPU.
pub const NO_SURFACE: f32 = 3.0e38;

/// The scene's top-level objects as the volumetric estimator splits them: those it steps by
/// Taylor, and the height fields it reads directly, each a factor of the product of
/// characteristic functions (`cpu::ao_heightfield`); and whether displaced objects carry their
/// own relief factor (`cpu::ao_relief`).
pub struct Occluders {
    /// Indices of every top-level object: the whole scene's union.
    pub scene: Vec<usize>,
    /// Indices of the top-level objects stepped by Taylor.
    pub implicit: Vec<usize>,
    pub height_fields: Vec<crate::scene::Object>,
    pub relief: bool,
}

impl Occluders {
    /// `relief`: whether displaced objects get their self-occlusion factor, in which case the
    /// Taylor part sees the shaded object's base surface.
    pub fn split(objects: &[crate::scene::Object], relief: bool) -> Self {
        Self {
            scene: (0..objects.len()).collect(),
            implicit: (0..objects.len())
                .filter(|&i| !objects[i].is_height_field_factor())
                .collect(),
            height_fields: objects
                .iter()
                .filter(|o| o.is_height_field_factor())
                .cloned()
                .collect(),
            relief: relief && objects.iter().any(|o| o.is_relief_factor()),
        }
    }
}

/// The program compiled once for each vector type the estimators evaluate it in
/// ([`Compiled`]): points and packets, in f32, f64 and on dual numbers.
pub struct Compilations<'a> {
    f32: Compiled<'a, Vec3>,
    f64: Compiled<'a, DVec3>,
    dual: Compiled<'a, DualVec>,
    f32_lanes: Compiled<'a, LanesVec<f32, LANES>>,
    f64_lanes: Compiled<'a, LanesVec<f64, CHORD_LANES>>,
    dual_lanes: Compiled<'a, LanesVec<Dual, PIPE_LANES>>,
}

impl<'a> Compilations<'a> {
    pub fn new(program: &Program<'a>) -> Self {
        Self {
            f32: Compiled::new(program),
            f64: Compiled::new(program),
            dual: Compiled::new(program),
            f32_lanes: Compiled::new(program),
            f64_lanes: Compiled::new(program),
            dual_lanes: Compiled::new(program),
        }
    }
}

/// A vector type that [`Compilations`] holds the program for.
pub trait Evaluated: Vector {
    fn compiled<'s, 'a>(set: &'s Compilations<'a>) -> &'s Compiled<'a, Self>;
}

macro_rules! evaluated {
    ($v:ty, $field:ident) => {
        impl Evaluated for $v {
            #[inline]
            fn compiled<'s, 'a>(set: &'s Compilations<'a>) -> &'s Compiled<'a, Self> {
                &set.$field
            }
        }
    };
}
evaluated!(Vec3, f32);
evaluated!(DVec3, f64);
evaluated!(DualVec, dual);
evaluated!(LanesVec<f32, LANES>, f32_lanes);
evaluated!(LanesVec<f64, CHORD_LANES>, f64_lanes);
evaluated!(LanesVec<Dual, PIPE_LANES>, dual_lanes);

/// The scene's distance function as the estimators evaluate it, in f32 (the GPU mirrors), f64
/// (the references) and on dual numbers, counting evaluations when given a counter.
#[derive(Clone)]
pub struct Fields<'a> {
    program: &'a Program<'a>,
    compiled: Arc<Compilations<'a>>,
    occluders: &'a Occluders,
    evals: Option<&'a std::cell::Cell<u64>>,
    /// The top-level objects (indices into `program.top`) that the whole scene's and the
    /// implicit part's fields take: all of them, or those [`Fields::within`] keeps.
    scene: Cow<'a, [usize]>,
    implicit: Cow<'a, [usize]>,
    /// Whether [`Fields::within`] restricts them. A clone of fields not restricted borrows
    /// both lists, and allocates nothing.
    prunes: bool,
}

impl<'a> Fields<'a> {
    pub fn new(
        program: &'a Program<'a>,
        occluders: &'a Occluders,
        evals: Option<&'a std::cell::Cell<u64>>,
    ) -> Self {
        Self::with(
            program,
            Arc::new(Compilations::new(program)),
            occluders,
            evals,
        )
    }

    /// [`Fields::new`] with the program compiled already: one compilation serves every tile of
    /// a pass, each tile with its own counter.
    pub fn with(
        program: &'a Program<'a>,
        compiled: Arc<Compilations<'a>>,
        occluders: &'a Occluders,
        evals: Option<&'a std::cell::Cell<u64>>,
    ) -> Self {
        Self {
            program,
            compiled,
            occluders,
            evals,
            scene: Cow::Borrowed(&occluders.scene),
            implicit: Cow::Borrowed(&occluders.implicit),
            prunes: true,
        }
    }

    /// These fields with [`Fields::within`] keeping every object: for the tests that hold the
    /// restriction to the whole scene's result.
    pub fn unpruned(self) -> Self {
        Self {
            prunes: false,
            ..self
        }
    }

    /// These fields restricted to the objects that can be nearest somewhere in the ball of
    /// radius `reach` about `c`, where an estimator evaluates them (a tangent sphere). Each
    /// object's field is 1-Lipschitz (docs/scene-format.md), so one whose value at c exceeds
    /// the nearest's by more than 2 · reach exceeds it everywhere in the ball: the union there
    /// is the minimum of the others, the same value bit for bit (min returns one of its
    /// arguments), and the derivative with it. The margin of 1e-4 (reach + |c|) covers f32's
    /// rounding of the fields at c, some 1e-6 of the coordinates' size. The object `own` (the
    /// shaded relief's, whose implicit part takes its base) is always kept. It costs one
    /// evaluation of each object at c, which is not counted: the count is the estimator's
    /// (the sweep's cost, which the GPU's twin shares), and this is the CPU's shortcut.
    pub fn within(&self, c: Vec3, reach: f32, own: Option<usize>) -> Fields<'a> {
        if !self.prunes {
            return self.clone();
        }
        let at: Vec<f32> = (0..self.program.top.len())
            .map(|i| self.compiled.f32.top(i, c))
            .collect();
        let limit = |set: &[usize]| {
            let nearest = set.iter().map(|&i| at[i]).fold(f32::INFINITY, f32::min);
            nearest + 2.0 * reach + 1e-4 * (reach + c.length())
        };
        let keep = |set: &[usize]| -> Cow<'a, [usize]> {
            let limit = limit(set);
            // A NaN is kept, as it is not known to be farther.
            Cow::Owned(
                set.iter()
                    .copied()
                    .filter(|&i| own == Some(i) || at[i] <= limit || at[i].is_nan())
                    .collect(),
            )
        };
        Fields {
            scene: keep(&self.scene),
            implicit: keep(&self.implicit),
            ..self.clone()
        }
    }

    pub(crate) fn count(&self, n: u64) {
        if let Some(c) = self.evals {
            c.set(c.get() + n);
        }
    }

    pub fn f32(&self, p: Vec3) -> f32 {
        self.count(1);
        self.distance(p)
    }

    pub fn f64(&self, p: DVec3) -> f64 {
        self.count(1);
        self.distance(p)
    }

    /// The union of the objects kept, in scene order as `Program::distance` takes them,
    /// uncounted.
    pub(crate) fn distance<V: Evaluated>(&self, p: V) -> V::S {
        let compiled = V::compiled(&self.compiled);
        let mut d = V::S::lit(f64::INFINITY);
        for &i in self.scene.iter() {
            d = d.min(compiled.top(i, p));
        }
        d
    }

    /// The distance to the objects the volumetric estimator steps by Taylor; the object at
    /// index `own` (the shaded point's, when its relief is a factor) by its base surface.
    pub fn implicit_f32(&self, p: Vec3, own: Option<usize>) -> f32 {
        self.count(1);
        self.implicit(p, own)
    }

    fn implicit<V: Evaluated>(&self, p: V, own: Option<usize>) -> V::S {
        if self.implicit.is_empty() {
            return V::S::lit(NO_SURFACE);
        }
        let compiled = V::compiled(&self.compiled);
        let mut d = V::S::lit(f64::INFINITY);
        for &i in self.implicit.iter() {
            d = d.min(if own == Some(i) {
                self.program.base_distance(self.program.top[i], p)
            } else {
                compiled.top(i, p)
            });
        }
        d
    }

    /// The implicit part on a packet of dual numbers (`cpu::ao_volumetric`'s pipes), uncounted:
    /// the pipes count what they took.
    pub fn implicit_lanes(
        &self,
        p: LanesVec<Dual, PIPE_LANES>,
        own: Option<usize>,
    ) -> crate::lanes::Lanes<Dual, PIPE_LANES> {
        self.implicit(p, own)
    }

    /// [`Fields::implicit_f32`] and its derivative along `a`, on dual numbers: one evaluation.
    pub fn implicit_dual(&self, p: Vec3, a: Vec3, own: Option<usize>) -> (f32, f32) {
        self.count(1);
        let d = self.implicit(crate::dual::DualVec::along(p, a), own);
        (d.v, d.d)
    }

    /// The free part of a pipe's chord that the height-field factors leave.
    pub fn height_fields_free(&self, q: Vec3, axis: Vec3, h: f32, delta: f32) -> (f32, f32) {
        let (free, evals) =
            ao_heightfield::height_fields_free(&self.occluders.height_fields, q, axis, h, delta);
        self.count(evals);
        free
    }

    pub(crate) fn has_height_fields(&self) -> bool {
        !self.occluders.height_fields.is_empty()
    }

    /// The tangent-space relief at x, when x lies on a displaced object and reliefs are on.
    pub fn relief_at(&self, x: Vec3, step: f32) -> Option<ao_relief::Relief<'a>> {
        if !self.occluders.relief {
            return None;
        }
        self.count(ao_relief::RELIEF_SETUP_EVALS);
        ao_relief::relief_at(self.program, x, step)
    }

    /// The free part of a pipe's chord that the relief leaves, counted.
    pub fn relief_free(
        &self,
        relief: &ao_relief::Relief,
        q: Vec3,
        axis: Vec3,
        h: f32,
        delta: f32,
    ) -> (f32, f32) {
        // A base distance and a height a point: one point along the base normal, three for the
        // Taylor step.
        let along = axis.dot(relief.base_normal).abs() >= ao_heightfield::UP_PARALLEL;
        self.count(if along { 2 } else { 6 });
        relief.free(q, axis, h, delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contract::{AoMethod, AoParams, StepPolicy};

    /// [`Fields::within`] changes no estimate: on every shipped scene that parses without
    /// assets, at each hit pixel of a 32×24 image, the volumetric estimator (the scene's
    /// settings), the exact reference (8 × 8 chords) and the ray-traced one (16 rays) give
    /// bitwise the unrestricted fields' AO and bent normal. Also checks that the restriction
    /// drops objects somewhere, so that the test cannot pass on one that keeps everything.
    #[test]
    fn restricted_fields_change_no_estimate() {
        let mut scenes = 0;
        let mut dropped = 0usize;
        for (path, scene) in crate::cpu::shipped_scenes(32, 24) {
            scenes += 1;
            let scene = scene.camera_relative();
            let gbuffer = crate::cpu::raymarch_pass(&scene, &StepPolicy::for_scene(&scene));
            let program = Program::new(&scene.objects);
            let base = AoParams::for_scene(&scene);
            let occluders = Occluders::split(&scene.objects, base.relief_occlusion);
            let fields = Fields::new(&program, &occluders, None);
            let whole = fields.clone().unpruned();
            let mut exact = base.clone();
            exact.method = AoMethod::Exact;
            exact.chords = 8;
            let mut raytraced = base.clone();
            raytraced.method = AoMethod::Raytraced;
            raytraced.rays = 16;
            for params in [&base, &exact, &raytraced] {
                for s in gbuffer.iter().filter(|s| s.depth.is_finite()) {
                    let view = s.position.normalize();
                    let jitter = crate::contract::Jitter::NONE;
                    let at = |f: &Fields| {
                        crate::cpu::ao_and_bent_normal_at(
                            f, params, s.position, s.normal, view, jitter,
                        )
                    };
                    let (got, want) = (at(&fields), at(&whole));
                    assert_eq!(got.0.to_bits(), want.0.to_bits(), "{path}");
                    assert_eq!(got.1, want.1, "{path}");
                    let c = s.position + s.normal * (0.5 * params.radius);
                    let near = fields.within(c, 0.5 * params.radius, None);
                    dropped += fields.scene.len() - near.scene.len();
                }
            }
        }
        assert!(scenes >= 12, "{scenes} scenes parsed");
        assert!(dropped > 1000, "{dropped} objects dropped in all");
    }
}
