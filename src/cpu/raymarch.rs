//! Sphere tracing of primary and shadow rays, in f32: the CPU twin of `wgsl/raymarch.wgsl`.
//!
//! Step and epsilon policy (documented in `docs/scene-format.md`): the scene's length scale is
//! the camera's framing distance L = |look_at - position|. A ray stops as a hit when
//! f < max(1e-5 L, t · pixel_cone / 2), i.e. when the surface is closer than half a pixel's
//! footprint; it is a miss past t_max = 100 L or after 256 steps with f still above 10 ε.
//! The hit is then projected onto the surface along the normal (x ← x - f(x) N), so that AO
//! is evaluated at the surface and not half a pixel above it.

use glam::Vec3;

use crate::scene::Camera;
use crate::spec::StepPolicy;
use crate::spec::policy::SHADOW_CLEAR_STEPS;

/// Distance along the ray to the first surface, or `None` for a miss.
pub fn raymarch(
    f: &impl Fn(Vec3) -> f32,
    origin: Vec3,
    dir: Vec3,
    policy: &StepPolicy,
) -> Option<f32> {
    let mut t = 0.0f32;
    let mut d = f32::INFINITY;
    for _ in 0..policy.max_steps {
        d = f(origin + dir * t);
        if d < policy.eps(t) {
            return Some(t);
        }
        t += d;
        if t > policy.t_max {
            return None;
        }
    }
    (d < 10.0 * policy.eps(t)).then_some(t)
}

/// The unit normal ∇f/|∇f| at `p` by central differences, and `p` projected onto the surface.
/// Where the gradient vanishes (a symmetric crease, a medial axis) the normal faces the viewer,
/// against the ray direction `dir`.
pub fn surface_point(
    f: &impl Fn(Vec3) -> f32,
    p: Vec3,
    dir: Vec3,
    policy: &StepPolicy,
) -> (Vec3, Vec3) {
    let g = crate::sdf::gradient(f, p, policy.normal_step);
    let len = g.length();
    let normal = if len > 0.0 && len.is_finite() {
        g / len
    } else {
        -dir
    };
    let slope = if policy.newton_projection {
        projection_slope(len)
    } else {
        1.0
    };
    let mut x = p - normal * (f(p) / slope);
    if slope < 1.0 {
        // A bound stops the march up to eps / |∇f| short of the surface: two more Newton steps
        // along the same normal bring the point onto it.
        for _ in 0..BOUND_PROJECTION_STEPS {
            x = x - normal * (f(x) / slope);
        }
    }
    (x, normal)
}

/// Extra Newton steps of the surface projection where the field is a bound.
pub const BOUND_PROJECTION_STEPS: u32 = 2;

/// |∇f| as the surface projection divides by it in a scene whose field is a bound by
/// construction: a Newton step `f / |∇f|` where the gradient is clearly shorter than 1 (a
/// displaced surface's is down to 1 / (1 + amplitude · slope)), so that the point lands on the
/// surface rather than a fraction of the way; 1 where it is 1 up to the difference's rounding.
/// Other scenes project by f alone: at the kinks of CSG bounds the central difference's
/// gradient is short too, and a Newton step there would overshoot the edge.
pub fn projection_slope(len: f32) -> f32 {
    if len > 0.0 && len < BOUND_SLOPE {
        len
    } else {
        1.0
    }
}

/// Below this |∇f| the field is a bound, not a distance.
pub const BOUND_SLOPE: f32 = 0.9;

/// 1 if the sun is visible from surface point `x` (normal `n`) along `to_sun`, else 0.
///
/// The ray starts 4 ε off the surface. On a bound (a displaced surface, a height field) the
/// field there reads as little as k · 4 ε, k the bound's Lipschitz factor, and a ray started
/// there would stop on the surface it leaves: so the origin moves out along n, 4 ε at a time
/// (at most [`SHADOW_CLEAR_STEPS`]), until the field reads 2 ε. On a distance field it reads
/// 4 ε at once, and nothing moves.
pub fn sun_visibility(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    n: Vec3,
    to_sun: Vec3,
    policy: &StepPolicy,
) -> f32 {
    let offset = 4.0 * policy.min_eps;
    let mut origin = x + n * offset;
    let mut t = 0.0f32;
    let mut cleared = 0;
    // The clearing steps and the march share one budget and one evaluation, as on the GPU.
    for i in 0..policy.shadow_steps + SHADOW_CLEAR_STEPS {
        let d = f(origin + to_sun * t);
        if t == 0.0 && d < 0.5 * offset && cleared < SHADOW_CLEAR_STEPS {
            origin += n * offset;
            cleared += 1;
            continue;
        }
        if d < policy.min_eps {
            return 0.0;
        }
        t += d;
        // At most `shadow_steps` steps of the march itself.
        if t > policy.t_max || i + 1 - cleared >= policy.shadow_steps {
            break;
        }
    }
    1.0
}

/// The primary ray through the centre of pixel (x, y), in f32 from the f64 camera.
pub fn camera_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let (right, up, forward) = camera.frame();
    let tan = (0.5 * camera.fov_y).to_radians().tan() as f32;
    let aspect = width as f32 / height as f32;
    let sx = (2.0 * (x as f32 + 0.5) / width as f32 - 1.0) * aspect * tan;
    let sy = (1.0 - 2.0 * (y as f32 + 0.5) / height as f32) * tan;
    let dir = (forward.as_vec3() + right.as_vec3() * sx + up.as_vec3() * sy).normalize();
    (camera.position.as_vec3(), dir)
}
