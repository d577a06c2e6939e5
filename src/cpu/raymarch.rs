//! Sphere tracing of primary and shadow rays, in f32: the CPU twin of `wgsl/raymarch.wgsl`.
//!
//! Step and epsilon policy (documented in `docs/scene-format.md`): the scene's length scale is
//! the camera's framing distance L = |look_at - position|. A ray stops as a hit when
//! f < max(1e-5 L, t · pixel_cone / 2), i.e. when the surface is closer than half a pixel's
//! footprint; it is a miss past t_max = 100 L or after 256 steps with f still above 10 ε, or
//! once it is past the scene's reach ([`ray_reach`]), beyond which no surface lies.
//! The hit is then projected onto the surface along the normal (x ← x - f(x) N), so that AO
//! is evaluated at the surface and not half a pixel above it.

use glam::Vec3;

use crate::contract::StepPolicy;
use crate::contract::policy::{BOUND_PROJECTION_STEPS, BOUND_SLOPE, SHADOW_CLEAR_STEPS};
use crate::lanes::{Lanes, LanesVec};
use crate::numeric::Vector;
use crate::scene::Camera;

/// How far along `origin + t dir` (`dir` a unit vector) the march can stop on a surface: to
/// where the ray leaves the sphere around the bounded objects, or each plane's slab with its
/// margin (`contract::Reach`), whichever is farther; t_max where the policy has no reach. The
/// GPU's twin is `ray_reach` in `wgsl/raymarch.wgsl`.
pub fn ray_reach(origin: Vec3, dir: Vec3, policy: &StepPolicy) -> f32 {
    let Some(reach) = &policy.reach else {
        return policy.t_max;
    };
    let oc = origin - reach.center;
    let b = oc.dot(dir);
    let c = oc.dot(oc) - reach.radius * reach.radius;
    let disc = b * b - c;
    let mut far = if disc > 0.0 {
        (disc.sqrt() - b).max(0.0)
    } else {
        0.0
    };
    let [m0, m1] = reach.margin;
    for (p, top) in reach
        .planes
        .iter()
        .zip(reach.tops)
        .take(reach.plane_count as usize)
    {
        let n = Vec3::new(p[0], p[1], p[2]);
        let (h, along) = (n.dot(origin), n.dot(dir));
        far = far.max(if -along > m1 {
            // Toward the solid: all is solid once n · x is below the slab and its margin.
            (h - p[3] + m0) / (-along - m1)
        } else if along > m1 {
            // Away from it: nothing is left once above the slab and its margin.
            (top - h + m0) / (along - m1)
        } else {
            // Along it: the margin may keep pace with the ray.
            policy.t_max
        });
    }
    far.min(policy.t_max)
}

/// Distance along the ray to the first surface, or `None` for a miss: [`RayMarch`] fed one
/// point at a time.
pub fn raymarch(
    f: &impl Fn(Vec3) -> f32,
    origin: Vec3,
    dir: Vec3,
    policy: &StepPolicy,
) -> Option<f32> {
    let mut march = RayMarch::new(origin, dir, policy);
    loop {
        if let Some(hit) = march.advance(f(march.point()), policy) {
            return hit;
        }
    }
}

/// One ray's sphere trace as a state machine, so that a scalar loop ([`raymarch`]) and a
/// packet of rays (`cpu::packets`) take the same steps: [`RayMarch::point`] is where to
/// evaluate the field next, and [`RayMarch::advance`] takes its value there.
#[derive(Clone, Copy, Debug)]
pub struct RayMarch {
    origin: Vec3,
    dir: Vec3,
    t: f32,
    t_far: f32,
    steps: u32,
}

impl RayMarch {
    pub fn new(origin: Vec3, dir: Vec3, policy: &StepPolicy) -> Self {
        debug_assert!(policy.max_steps > 0, "a march takes at least one step");
        Self {
            origin,
            dir,
            t: 0.0,
            t_far: ray_reach(origin, dir, policy),
            steps: 0,
        }
    }

    pub fn point(&self) -> Vec3 {
        self.origin + self.dir * self.t
    }

    /// Takes the field `d` at [`RayMarch::point`]: `Some` once the march has ended, with the
    /// hit's distance or `None` for a miss.
    pub fn advance(&mut self, d: f32, policy: &StepPolicy) -> Option<Option<f32>> {
        ray_step(&mut self.t, self.t_far, &mut self.steps, d, policy)
    }
}

/// A primary ray's step on the field `d` at its point: t and the steps taken updated, `Some`
/// once the march has ended, with the hit's distance or `None` for a miss.
#[inline(always)]
fn ray_step(
    t: &mut f32,
    t_far: f32,
    steps: &mut u32,
    d: f32,
    policy: &StepPolicy,
) -> Option<Option<f32>> {
    if d < policy.eps(*t) {
        return Some(Some(*t));
    }
    *t += d;
    if *t > t_far {
        return Some(None);
    }
    *steps += 1;
    (*steps == policy.max_steps).then(|| (d < 10.0 * policy.eps(*t)).then_some(*t))
}

/// [`RayMarch`]es in the lanes of a packet, structure of arrays: a lane's points and steps are
/// its march's, bitwise, and the packet's points are one vector expression.
#[derive(Clone, Debug)]
pub struct RayLanes<const N: usize> {
    origin: LanesVec<f32, N>,
    dir: LanesVec<f32, N>,
    t: Lanes<f32, N>,
    t_far: [f32; N],
    steps: [u32; N],
}

impl<const N: usize> Default for RayLanes<N> {
    fn default() -> Self {
        Self {
            origin: LanesVec::lit(glam::DVec3::ZERO),
            dir: LanesVec::lit(glam::DVec3::ZERO),
            t: Lanes::splat(0.0),
            t_far: [0.0; N],
            steps: [0; N],
        }
    }
}

impl<const N: usize> RayLanes<N> {
    /// Lane `lane` takes the march `m` where it stands.
    pub fn set(&mut self, lane: usize, m: &RayMarch) {
        self.origin.set_lane(lane, m.origin);
        self.dir.set_lane(lane, m.dir);
        self.t.0[lane] = m.t;
        self.t_far[lane] = m.t_far;
        self.steps[lane] = m.steps;
    }

    /// Each lane's [`RayMarch::point`].
    pub fn points(&self) -> LanesVec<f32, N> {
        self.origin + self.dir * self.t
    }

    /// [`RayMarch::advance`] of lane `lane`.
    pub fn advance(&mut self, lane: usize, d: f32, policy: &StepPolicy) -> Option<Option<f32>> {
        let t_far = self.t_far[lane];
        ray_step(&mut self.t.0[lane], t_far, &mut self.steps[lane], d, policy)
    }
}

/// The unit normal ∇f/|∇f| at `p` by the tetrahedral gradient (four taps), and `p` projected
/// onto the surface. Where the gradient vanishes (a symmetric crease, a medial axis) the normal
/// faces the viewer, against the ray direction `dir`.
pub fn surface_point(
    f: &impl Fn(Vec3) -> f32,
    p: Vec3,
    dir: Vec3,
    policy: &StepPolicy,
) -> (Vec3, Vec3) {
    let g = crate::sdf::tetrahedral_gradient(f, p, policy.normal_step);
    project_to_surface(f, p, dir, g, f(p), policy)
}

/// The rest of [`surface_point`], given the gradient `g` and the field `f0` at `p`: the normal,
/// and the projection, which on a bound takes further evaluations of `f`.
pub fn project_to_surface(
    f: &impl Fn(Vec3) -> f32,
    p: Vec3,
    dir: Vec3,
    g: Vec3,
    f0: f32,
    policy: &StepPolicy,
) -> (Vec3, Vec3) {
    let len = g.length();
    let normal = if len > 0.0 && len.is_finite() {
        g / len
    } else {
        -dir
    };
    let slope = if policy.newton_floor > 0.0 {
        projection_slope(len, policy.newton_floor)
    } else {
        1.0
    };
    if slope == 1.0 {
        return (p - normal * f0, normal);
    }
    // A bound stops the march up to eps / |∇f| short of the surface: Newton steps along the
    // same normal bring the point onto it. Where the slope changes along the way a step can
    // cross the surface; from then on the steps stay between the last points on either side
    // (regula falsi), so the point never lands deeper than the step that crossed.
    let mut same = (0.0f32, f0);
    let mut other: Option<(f32, f32)> = None;
    let mut s = f0 / slope;
    for _ in 0..BOUND_PROJECTION_STEPS {
        let fs = f(p - normal * s);
        if (fs < 0.0) == (same.1 < 0.0) {
            same = (s, fs);
        } else {
            other = Some((s, fs));
        }
        s = match other {
            Some(o) => same.0 + (o.0 - same.0) * same.1 / (same.1 - o.1),
            None => s + fs / slope,
        };
    }
    (p - normal * s, normal)
}

/// |∇f| as the surface projection divides by it in a scene whose field is a bound by
/// construction: a Newton step `f / |∇f|` where the gradient is clearly shorter than 1 (a
/// displaced surface's is down to 1 / (1 + amplitude · slope)), so that the point lands on the
/// surface rather than a fraction of the way; 1 where it is 1 up to the difference's rounding.
/// Never below `floor` ([`StepPolicy::newton_floor`]): where the bound is nearly flat (between
/// bumps of a relief) a step f / |∇f| would jump far past the surface. Other scenes project by
/// f alone: at the kinks of CSG bounds the central difference's gradient is short too, and a
/// Newton step there would overshoot the edge.
pub fn projection_slope(len: f32, floor: f32) -> f32 {
    if len > 0.0 && len < BOUND_SLOPE {
        len.max(floor)
    } else {
        1.0
    }
}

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
    ShadowMarch::new(x, n, to_sun, Shadow::Hard, policy).run(f, policy)
}

/// The sun's light reaching `x` (normal `n`), as a share: [`sun_penumbra`] for a sun with an
/// angle, else [`sun_visibility`] (0 or 1); 0 without a shadow ray where the sun is behind the
/// surface (n · L ≤ 0), where the shading's max(n · L, 0) takes none of it. The GPU's twin is
/// codegen's `sun_light`.
pub fn sun_light(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    n: Vec3,
    sun: &crate::scene::Sun,
    policy: &StepPolicy,
) -> f32 {
    match ShadowMarch::toward(x, n, sun, policy) {
        Some(march) => march.run(f, policy),
        None => 0.0,
    }
}

/// The share of the sun's disk visible from `x` (normal `n`) along `to_sun`, the sun's angular
/// radius θ given by `tan_radius` = tan θ > 0: iq's soft shadow from the closest approach.
///
/// The ray leaves the surface as [`sun_visibility`]'s does. At each step the field d at
/// distance t puts an occluder's edge at about d / t from the ray; r = min d / (t tan θ) is the
/// closest, in disk radii (negative once the ray runs inside an occluder), and the result is
/// the share of a disk that a straight edge at r from its centre leaves ([`disk_visible`]).
/// The ray steps through occluders by |d|, and by at least a quarter of the penumbra's width
/// t tan θ, until r reaches −1 (the disk hidden) or the march ends.
pub fn sun_penumbra(
    f: &impl Fn(Vec3) -> f32,
    x: Vec3,
    n: Vec3,
    to_sun: Vec3,
    tan_radius: f32,
    policy: &StepPolicy,
) -> f32 {
    let soft = Shadow::Soft { tan_radius, r: 1.0 };
    ShadowMarch::new(x, n, to_sun, soft, policy).run(f, policy)
}

/// What a shadow ray measures.
#[derive(Clone, Copy, Debug)]
pub enum Shadow {
    /// Whether anything blocks it ([`sun_visibility`]).
    Hard,
    /// The closest approach r so far, in the disk's radii ([`sun_penumbra`]).
    Soft { tan_radius: f32, r: f32 },
}

/// The march of a shadow ray from `x` as a state machine, as [`RayMarch`] is: its origin
/// clears the surface first (see [`sun_visibility`]), then each distance t along the ray with
/// the field d there decides the next step. At most `shadow_steps` steps, and no further than
/// the reach (hard) or t_max (soft: an occluder near the ray just past the reach's sphere still
/// softens the shadow, d / (t tan θ) < 1 there). The clearing and the march share one budget
/// and one evaluation, as in each of the GPU's twins (one loop each there: a shared one,
/// inlined twice, slowed every pipeline's compilation).
#[derive(Clone, Copy, Debug)]
pub struct ShadowMarch {
    origin: Vec3,
    n: Vec3,
    to_sun: Vec3,
    t: f32,
    t_far: f32,
    /// Iterations taken, and those of them that moved the origin.
    iterations: u32,
    cleared: u32,
    shadow: Shadow,
}

impl ShadowMarch {
    pub fn new(x: Vec3, n: Vec3, to_sun: Vec3, shadow: Shadow, policy: &StepPolicy) -> Self {
        let t_far = match shadow {
            // The origin clears the surface by at most SHADOW_CLEAR_STEPS offsets along n:
            // the reach from x, longer by as much, holds from there.
            Shadow::Hard => {
                ray_reach(x, to_sun, policy) + SHADOW_CLEAR_STEPS as f32 * 4.0 * policy.min_eps
            }
            Shadow::Soft { .. } => policy.t_max,
        };
        Self {
            origin: x + n * (4.0 * policy.min_eps),
            n,
            to_sun,
            t: 0.0,
            t_far,
            iterations: 0,
            cleared: 0,
            shadow,
        }
    }

    /// The march of [`sun_light`]: `None` where the sun is behind the surface.
    pub fn toward(x: Vec3, n: Vec3, sun: &crate::scene::Sun, policy: &StepPolicy) -> Option<Self> {
        let (to_sun, shadow) = Self::sun(sun);
        Self::facing(x, n, to_sun, shadow, policy)
    }

    /// The direction to the sun and the shadow it casts, for [`ShadowMarch::facing`].
    pub fn sun(sun: &crate::scene::Sun) -> (Vec3, Shadow) {
        let shadow = if sun.angle > 0.0 {
            Shadow::Soft {
                tan_radius: sun.tan_radius() as f32,
                r: 1.0,
            }
        } else {
            Shadow::Hard
        };
        (sun.direction.get().as_vec3(), shadow)
    }

    /// [`ShadowMarch::toward`] with the sun's [`ShadowMarch::sun`] taken once.
    pub fn facing(
        x: Vec3,
        n: Vec3,
        to_sun: Vec3,
        shadow: Shadow,
        policy: &StepPolicy,
    ) -> Option<Self> {
        (n.dot(to_sun) > 0.0).then(|| Self::new(x, n, to_sun, shadow, policy))
    }

    pub fn point(&self) -> Vec3 {
        self.origin + self.to_sun * self.t
    }

    /// The light's share where the march stopped.
    fn light(&self) -> f32 {
        match self.shadow {
            Shadow::Hard => 1.0,
            Shadow::Soft { r, .. } => disk_visible(r),
        }
    }

    /// Takes the field `d` at [`ShadowMarch::point`]: `Some` with the light's share once the
    /// march has ended.
    pub fn advance(&mut self, d: f32, policy: &StepPolicy) -> Option<f32> {
        let offset = 4.0 * policy.min_eps;
        let total = policy.shadow_steps + SHADOW_CLEAR_STEPS;
        let i = self.iterations;
        self.iterations += 1;
        if self.t == 0.0 && d < 0.5 * offset && self.cleared < SHADOW_CLEAR_STEPS {
            self.origin += self.n * offset;
            self.cleared += 1;
            return (self.iterations == total).then(|| self.light());
        }
        let step = match &mut self.shadow {
            Shadow::Hard if d < policy.min_eps => return Some(0.0),
            Shadow::Hard => d,
            Shadow::Soft { tan_radius, r } => {
                let t = self.t;
                if t > 0.0 {
                    *r = r.min(d / (*tan_radius * t));
                }
                if *r <= -1.0 || r.is_nan() {
                    return Some(disk_visible(*r));
                }
                d.abs().max(policy.min_eps.max(0.25 * *tan_radius * t))
            }
        };
        self.t += step;
        let done = self.t > self.t_far
            || i + 1 - self.cleared >= policy.shadow_steps
            || self.iterations == total;
        done.then(|| self.light())
    }

    /// The whole march on a scalar field.
    pub fn run(mut self, f: &impl Fn(Vec3) -> f32, policy: &StepPolicy) -> f32 {
        loop {
            if let Some(light) = self.advance(f(self.point()), policy) {
                return light;
            }
        }
    }
}

/// The share of a disk that a straight edge at signed distance r from its centre (in radii,
/// positive on the open side) leaves visible: `1/2 + (r sqrt(1 − r²) + asin r) / π`, clamped
/// to r in [−1, 1].
pub fn disk_visible(r: f32) -> f32 {
    let c = r.clamp(-1.0, 1.0);
    0.5 + (c * (1.0 - c * c).sqrt() + c.asin()) / std::f32::consts::PI
}

/// The primary ray through the centre of pixel (x, y), in f32 from the f64 camera.
pub fn camera_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    ViewRays::new(camera, width, height).camera_ray(x, y)
}

/// The ray through the centre of pixel (x, y), scaled to reach view depth 1: the point at view
/// depth z on it is `view_ray * z` from the camera. GPU twin: `view_ray` in `wgsl/common.wgsl`.
pub fn view_ray(camera: &Camera, width: u32, height: u32, x: u32, y: u32) -> Vec3 {
    ViewRays::new(camera, width, height).at(x, y)
}

/// The view rays of an image, the camera's frame and the field of view's tangent taken once:
/// [`view_ray`] and [`camera_ray`] for every pixel.
pub struct ViewRays {
    position: Vec3,
    right: Vec3,
    up: Vec3,
    forward: Vec3,
    tan: f32,
    aspect: f32,
    width: u32,
    height: u32,
}

impl ViewRays {
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let (right, up, forward) = camera.frame();
        Self {
            position: camera.position.as_vec3(),
            right: right.as_vec3(),
            up: up.as_vec3(),
            forward: forward.as_vec3(),
            tan: (0.5 * camera.fov_y).to_radians().tan() as f32,
            aspect: width as f32 / height as f32,
            width,
            height,
        }
    }

    /// [`view_ray`] of pixel (x, y).
    pub fn at(&self, x: u32, y: u32) -> Vec3 {
        let (w, h, tan) = (self.width as f32, self.height as f32, self.tan);
        let sx = (2.0 * (x as f32 + 0.5) / w - 1.0) * self.aspect * tan;
        let sy = (1.0 - 2.0 * (y as f32 + 0.5) / h) * tan;
        self.forward + self.right * sx + self.up * sy
    }

    /// [`camera_ray`] of pixel (x, y).
    pub fn camera_ray(&self, x: u32, y: u32) -> (Vec3, Vec3) {
        (self.position, self.at(x, y).normalize())
    }
}
