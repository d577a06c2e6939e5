//! How far a ray can still meet a surface: the scene's bounded objects lie in one sphere, and
//! each of its planes' surface in a slab, below which all is solid. Both backends stop primary
//! and hard shadow rays at that reach (`cpu::raymarch::ray_reach`, `ray_reach` in
//! `wgsl/raymarch.wgsl`) instead of marching on to t_max = 100 L: a sky ray, or the shadow ray
//! of a sunlit floor, leaves the sphere in a few steps and then only recedes.
//!
//! A march stops as a hit where f < ε(t) = max(min_eps, t · pixel_cone / 2), which a field
//! that is a bound (f ≥ distance / K, K the largest divisor of its bounds, 1 / newton_floor)
//! reads up to K ε(t) away from its surface: the sphere and the slabs are grown by twice that,
//! 2K ε(t) ≤ `margin[0]` + `margin[1]` · t.

use glam::{DVec3, Vec3};

use crate::scene::{LocalBox, Object, Scene, Shape};

/// The most planes a reach holds: the uniform block's `reach_planes`. A scene with more
/// marches to t_max.
pub const MAX_REACH_PLANES: usize = 4;

/// Where the surfaces of a scene can be (camera-relative, as the renderers evaluate it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reach {
    /// A sphere holding every bounded object, grown by the margin at its far side from the
    /// camera; radius 0 where the scene has none.
    pub center: Vec3,
    pub radius: f32,
    /// Each plane's unit normal, out of its solid, and the offset below which all is solid
    /// (n · p < offset: the plane's relief taken off). The first `plane_count`.
    pub planes: [[f32; 4]; MAX_REACH_PLANES],
    /// Each plane's offset above which its surface never is (its relief and rounding added).
    pub tops: [f32; MAX_REACH_PLANES],
    pub plane_count: u32,
    /// The margin of the slabs at distance t along a ray: `margin[0] + margin[1] · t`.
    pub margin: [f32; 2],
}

impl Reach {
    /// The reach of `scene` (camera-relative) for the hit epsilon `min_eps`, the pixel
    /// footprint `pixel_cone` and the bounds' largest divisor `k` (1 for a distance field);
    /// `None` where an object is neither bounded nor a plain plane (a union holding a plane, a
    /// hollowed or repeated plane), or the scene has more than [`MAX_REACH_PLANES`] planes.
    pub fn of(scene: &Scene, min_eps: f64, pixel_cone: f64, k: f64) -> Option<Reach> {
        let mut hull: Option<LocalBox> = None;
        let mut slabs = Vec::new();
        for o in &scene.objects {
            match o.box_in_parent() {
                Some(b) => hull = Some(hull.map_or(b, |h| h.hull(b))),
                None => slabs.push(slab_of(o)?),
            }
        }
        if slabs.len() > MAX_REACH_PLANES {
            return None;
        }
        let margin = [2.0 * k * min_eps, k * pixel_cone];
        let (center, radius) = match hull {
            None => (DVec3::ZERO, 0.0),
            Some(b) => {
                let (center, radius) = (b.center(), b.half().length());
                // No primary ray meets the sphere farther than its far side from the camera
                // (the origin); shadow rays test against min_eps alone.
                let far = center.length() + radius;
                (center, radius + (margin[0]).max(margin[1] * far))
            }
        };
        let mut planes = [[0.0; 4]; MAX_REACH_PLANES];
        let mut tops = [0.0; MAX_REACH_PLANES];
        for (i, (n, lo, hi)) in slabs.iter().enumerate() {
            planes[i] = [n.x as f32, n.y as f32, n.z as f32, *lo as f32];
            tops[i] = *hi as f32;
        }
        Some(Reach {
            center: center.as_vec3(),
            radius: radius as f32,
            planes,
            tops,
            plane_count: slabs.len() as u32,
            margin: margin.map(|m| m as f32),
        })
    }
}

/// An unbounded object's plane in its parent's frame: its unit normal n and the offsets
/// between which its surface lies (solid below the first); `None` for anything else unbounded.
fn slab_of(o: &Object) -> Option<(DVec3, f64, f64)> {
    let Shape::Plane { normal, offset } = &o.shape else {
        return None;
    };
    if o.shell.is_some() || o.repeat.is_some() {
        return None;
    }
    let t = &o.transform;
    // The rows of the inverse rotation are the columns of the rotation; the local distance
    // s (n · p_local − offset) vanishes where (R n) · (p − T) = s · offset.
    let [c0, c1, c2] = t.inverse_rotation_rows;
    let n = normal.get();
    let n = (c0 * n.x + c1 * n.y + c2 * n.z).normalize();
    let s = t.scale.get();
    let at = s * offset + n.dot(t.translate);
    // The relief moves the surface by at most its amplitude either way, the rounding raises
    // it, each in the local frame or the parent's: by the larger.
    let relief = o.displace.as_ref().map_or(0.0, |d| d.amplitude.get());
    let round = o.round.map_or(0.0, |r| r.get());
    let reach = s.max(1.0);
    Some((n, at - reach * relief, at + reach * (relief + round)))
}
