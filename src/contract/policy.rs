//! The raymarcher's step and epsilon policy, which both backends follow (documented in
//! `docs/scene-format.md`): the scene's length scale is the camera's framing distance
//! L = |look_at - position|. A ray stops as a hit when f < max(1e-5 L, t · pixel_cone / 2), i.e.
//! when the surface is closer than half a pixel's footprint; it is a miss past t_max = 100 L or
//! after 256 steps with f still above 10 ε.

use super::Reach;
use crate::scene::Camera;

/// The step and epsilon policy of one render, derived from the camera and image height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPolicy {
    pub max_steps: u32,
    pub t_max: f32,
    /// The smallest hit epsilon, 1e-5 L.
    pub min_eps: f32,
    /// Footprint of one pixel per unit of distance: 2 tan(fov_y / 2) / height.
    pub pixel_cone: f32,
    /// Step of the normal's tetrahedral taps (`sdf::tetrahedral_gradient`), 1e-4 L.
    pub normal_step: f32,
    /// Where the field is a bound by construction (the scene has displacement or height
    /// fields), the smallest slope its bounds divide by, `min 1 / (1 + amplitude · L)` and
    /// `1 / sqrt(1 + L²)`: the surface projection then takes Newton steps `f / |∇f|`, with
    /// |∇f| no smaller than this (a Newton step goes no further than f times the largest
    /// divisor). 0 where the field is not a bound: steps of f.
    pub newton_floor: f32,
    /// The most steps of a shadow ray: `max_steps`, times [`SHADOW_STEPS_PER_STEP`] where the
    /// field is a bound.
    pub shadow_steps: u32,
    /// Where a ray can still meet a surface ([`Reach`]): primary and hard shadow rays stop
    /// there rather than at t_max. `None`: they march to t_max.
    pub reach: Option<Reach>,
}

/// The most steps a shadow ray's origin takes out along the normal, 4 ε each, until the field
/// reads 2 ε: on a bound it reads as little as k · 4 ε at 4 ε, k the bound's Lipschitz factor,
/// and a ray started there would stop on the surface it leaves (`cpu::raymarch::sun_visibility`).
pub const SHADOW_CLEAR_STEPS: u32 = 16;

/// Extra steps of the surface projection where the field is a bound (Newton, then regula
/// falsi once a step crosses the surface).
pub const BOUND_PROJECTION_STEPS: u32 = 2;

/// Below this |∇f| the field is a bound, not a distance.
pub const BOUND_SLOPE: f32 = 0.9;

/// A shadow ray's step budget on a bound, in primary rays' budgets ([`StepPolicy::shadow_steps`]):
/// a low sun's rays graze the surfaces they pass, and on the terrain at dawn 1.9% of the sunlit
/// pixels' rays ran out of 256 steps (counted as lit) where an f64 trace finds the sun hidden
/// (`tests/shadows.rs`). A distance field keeps one budget: with four, the showcase's frame on
/// lavapipe went from 157 to 192 ms in one run (noisy), and none of its pixels changed.
pub const SHADOW_STEPS_PER_STEP: u32 = 4;

/// The smallest slope |∇f| of the scene's bounds (a displacement's 1 / (1 + amplitude ·
/// slope), a height field's 1 / √(1 + Lipschitz²)), 1 where its field is a distance. Below 1 the
/// field is a bound by construction: the surface projection takes Newton steps
/// ([`StepPolicy::newton_floor`]) and the shadow rays a longer budget.
pub fn bound_floor(scene: &crate::scene::Scene) -> f64 {
    fn floor(o: &crate::scene::Object) -> f64 {
        let own = o.displace.as_ref().map_or(1.0, |d| d.inv_bound());
        own.min(match &o.shape {
            crate::scene::Shape::Heightfield(hf) => 1.0 / (1.0 + hf.lipschitz.powi(2)).sqrt(),
            crate::scene::Shape::Csg { children, .. } => {
                children.iter().map(floor).fold(1.0, f64::min)
            }
            _ => 1.0,
        })
    }
    scene.objects.iter().map(floor).fold(1.0, f64::min)
}

impl StepPolicy {
    pub fn new(camera: &Camera, height: u32) -> Self {
        let scale = camera.scale() as f32;
        let max_steps = 256;
        Self {
            max_steps,
            t_max: 100.0 * scale,
            min_eps: 1e-5 * scale,
            pixel_cone: (2.0 * (0.5 * camera.fov_y).to_radians().tan() / height as f64) as f32,
            normal_step: 1e-4 * scale,
            newton_floor: 0.0,
            shadow_steps: max_steps,
            reach: None,
        }
    }

    /// The policy for `scene` (camera-relative, as the renderers evaluate it):
    /// [`StepPolicy::new`], with the scene's reach, and Newton projection and longer shadow
    /// rays where the scene's field is a bound by construction.
    pub fn for_scene(scene: &crate::scene::Scene) -> Self {
        let base = Self::new(&scene.camera, scene.image.height());
        let smallest = bound_floor(scene);
        let bound = smallest < 1.0;
        Self {
            newton_floor: if bound { smallest as f32 } else { 0.0 },
            shadow_steps: if bound {
                SHADOW_STEPS_PER_STEP * base.max_steps
            } else {
                base.max_steps
            },
            reach: Reach::of(
                scene,
                f64::from(base.min_eps),
                f64::from(base.pixel_cone),
                1.0 / smallest,
            ),
            ..base
        }
    }

    /// The hit epsilon at distance t.
    pub fn eps(&self, t: f32) -> f32 {
        self.min_eps.max(0.5 * self.pixel_cone * t)
    }
}
