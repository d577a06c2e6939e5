//! Shading: the CPU twin of `wgsl/shade.wgsl`.

use glam::Vec3;

use crate::scene::Lighting;

/// Outgoing radiance of a diffuse surface: `albedo · sky · AO`, plus the sun's
/// `albedo · sun · max(N·L, 0) · visibility`.
pub fn shade(
    albedo: [f32; 3],
    normal: Vec3,
    ao: f32,
    lighting: &Lighting,
    sun_visibility: f32,
) -> [f32; 3] {
    let a = Vec3::from(albedo);
    let mut c = a * Vec3::from(lighting.sky) * ao;
    if let Some(sun) = &lighting.sun {
        let cos = normal.dot(sun.direction.get().as_vec3()).max(0.0);
        c += a * Vec3::from(sun.color) * (cos * sun_visibility);
    }
    c.to_array()
}
