//! The raymarcher's step and epsilon policy, which both backends follow (documented in
//! `docs/scene-format.md`): the scene's length scale is the camera's framing distance
//! L = |look_at - position|. A ray stops as a hit when f < max(1e-5 L, t · pixel_cone / 2), i.e.
//! when the surface is closer than half a pixel's footprint; it is a miss past t_max = 100 L or
//! after 256 steps with f still above 10 ε.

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
    /// Step of the central differences for the normal, 1e-4 L.
    pub normal_step: f32,
    /// Whether the field is a bound by construction (the scene has displacement or height
    /// fields): the surface projection then takes Newton steps `f / |∇f|`.
    pub newton_projection: bool,
}

impl StepPolicy {
    pub fn new(camera: &Camera, height: u32) -> Self {
        let scale = camera.scale() as f32;
        Self {
            max_steps: 256,
            t_max: 100.0 * scale,
            min_eps: 1e-5 * scale,
            pixel_cone: (2.0 * (0.5 * camera.fov_y).to_radians().tan() / height as f64) as f32,
            normal_step: 1e-4 * scale,
            newton_projection: false,
        }
    }

    /// The policy for `scene`: [`StepPolicy::new`], with Newton projection where the scene's
    /// field is a bound by construction.
    pub fn for_scene(scene: &crate::scene::Scene) -> Self {
        fn bound(o: &crate::scene::Object) -> bool {
            o.displace.is_some()
                || match &o.shape {
                    crate::scene::Shape::Heightfield(_) => true,
                    crate::scene::Shape::Csg { children, .. } => children.iter().any(bound),
                    _ => false,
                }
        }
        Self {
            newton_projection: scene.objects.iter().any(bound),
            ..Self::new(&scene.camera, scene.image.height())
        }
    }

    /// The hit epsilon at distance t.
    pub fn eps(&self, t: f32) -> f32 {
        self.min_eps.max(0.5 * self.pixel_cone * t)
    }
}
