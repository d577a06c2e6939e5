//! Shading: the CPU twin of `wgsl/shade.wgsl`.

use glam::Vec3;

use crate::scene::Lighting;

/// Outgoing radiance of a diffuse surface: `albedo · sky · AO`, or with an environment map
/// `albedo · irradiance(N) / π · AO` (N the bent normal when asked for), plus the sun's
/// `albedo · sun · max(N·L, 0) · visibility`.
pub fn shade(
    albedo: [f32; 3],
    normal: Vec3,
    ao: f32,
    lighting: &Lighting,
    sun_visibility: f32,
    bent_normal: Vec3,
) -> [f32; 3] {
    let a = Vec3::from(albedo);
    let sky = match &lighting.environment {
        Some(env) => {
            let n = if lighting.bent_normal && bent_normal.length_squared() > 0.0 {
                bent_normal.normalize()
            } else {
                normal
            };
            Vec3::from(env.irradiance(n))
        }
        None => Vec3::from(lighting.sky),
    };
    let mut c = a * sky * ao;
    if let Some(sun) = &lighting.sun {
        let cos = normal.dot(sun.direction.get().as_vec3()).max(0.0);
        c += a * Vec3::from(sun.color) * (cos * sun_visibility);
    }
    c.to_array()
}

/// The radiance behind a ray that hits nothing: the environment along it, or the sky.
pub fn background(lighting: &Lighting, dir: Vec3) -> [f32; 3] {
    match &lighting.environment {
        Some(env) => env.radiance(dir),
        None => lighting.sky,
    }
}
