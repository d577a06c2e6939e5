//! The sun's shadow rays against an f64 reference that traces each with a tight step, on the
//! scenes whose fields are bounds (displaced objects, height fields), where a shadow ray that
//! starts a few ε off the surface can stop on the surface it left.

mod common;

use glam::{DVec3, Vec3};
use sdf_vao::cpu::StepPolicy;
use sdf_vao::cpu::raymarch::{camera_ray, raymarch, sun_visibility, surface_point};
use sdf_vao::sdf::Program;

/// The sun's visibility from surface point `x` (normal `n`), traced in f64 with hits at
/// 1e-7 L and 200,000 steps. It leaves the surface as the renderer does (out along n, 4e-5 L
/// at a time, until the field reads 2e-5 L), so that the two differ only in the trace: its
/// hit threshold, its step budget and its precision.
fn reference_visibility(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    n: DVec3,
    to_sun: DVec3,
    scale: f64,
) -> f32 {
    let (eps, offset, t_max) = (1e-7 * scale, 4e-5 * scale, 100.0 * scale);
    let mut origin = x + n * offset;
    for _ in 0..16 {
        if f(origin) >= 0.5 * offset {
            break;
        }
        origin += n * offset;
    }
    let mut t = 0.0;
    for _ in 0..200_000 {
        let d = f(origin + to_sun * t);
        if d < eps {
            return 0.0;
        }
        t += d;
        if t > t_max {
            break;
        }
    }
    1.0
}

/// What the renderer's shadow rays get wrong against the reference over the sunlit pixels
/// (N·L > 0) of a scene.
#[derive(Debug, Default)]
struct Disagreement {
    sunlit: usize,
    /// Shadowed where the reference sees the sun, and the reverse.
    false_shadow: usize,
    false_light: usize,
    /// Pixels whose shaded colour the wrong visibility moves by more than 8/255 in a channel.
    visible: usize,
}

/// The shaded pixel (8-bit sRGB) at p with the sun's visibility `v`, its AO the scene's.
fn shaded(
    scene: &sdf_vao::Scene,
    program: &Program,
    p: Vec3,
    n: Vec3,
    view: Vec3,
    v: f32,
) -> [u8; 3] {
    let params = sdf_vao::spec::AoParams::new(&scene.ao);
    let ao = sdf_vao::cpu::ao_at(scene, &params, p, n, view, [1.0, 0.0]);
    let albedo = program.material(p).1;
    let c = sdf_vao::cpu::shade::shade(albedo, n, ao, &scene.lighting, v, n);
    c.map(|x| (sdf_vao::output::srgb_encode(x) * 255.0 + 0.5) as u8)
}

fn shadow_disagreements(scene: &sdf_vao::Scene, w: u32, h: u32) -> Disagreement {
    let mut scene = scene.camera_relative();
    scene.image = sdf_vao::scene::ImageSize::new(w, h).unwrap();
    let policy = StepPolicy::for_scene(&scene);
    let program = Program::new(&scene.objects);
    let f32_field = |p: Vec3| program.distance(p);
    let f64_field = |p: DVec3| program.distance(p);
    let to_sun = scene
        .lighting
        .sun
        .as_ref()
        .expect("a sunlit scene")
        .direction
        .get();
    let mut out = Disagreement::default();
    for y in 0..h {
        for x in 0..w {
            let (o, dir) = camera_ray(&scene.camera, w, h, x, y);
            let Some(t) = raymarch(&f32_field, o, dir, &policy) else {
                continue;
            };
            let (p, n) = surface_point(&f32_field, o + dir * t, dir, &policy);
            if n.as_dvec3().dot(to_sun) <= 0.0 {
                continue;
            }
            out.sunlit += 1;
            let cheap = sun_visibility(&f32_field, p, n, to_sun.as_vec3(), &policy);
            let exact = reference_visibility(
                &f64_field,
                p.as_dvec3(),
                n.as_dvec3(),
                to_sun,
                scene.camera.scale(),
            );
            if cheap == exact {
                continue;
            }
            if cheap < exact {
                out.false_shadow += 1;
            } else {
                out.false_light += 1;
            }
            let (a, b) = (
                shaded(&scene, &program, p, n, -dir, cheap),
                shaded(&scene, &program, p, n, -dir, exact),
            );
            if a.iter().zip(&b).any(|(a, b)| a.abs_diff(*b) > 8) {
                out.visible += 1;
            }
        }
    }
    out
}

/// The stones and the terrain at 640×480: the sunlit pixels whose shaded colour the renderer's
/// shadow moves by more than 8/255 from the f64 reference's, at most 0.5% (the picture-quality
/// issue's target). Before the shadow ray cleared the bound and had four budgets of steps they
/// were 1.008% and 11.52%; now 0.005% and 0.169% (docs/shadows.md).
#[test]
fn shadow_rays_on_bound_fields_agree_with_the_f64_reference() {
    for (name, most) in [("stones.toml", 0.005), ("terrain.toml", 0.005)] {
        let scene = common::shipped(name);
        let d = shadow_disagreements(&scene, 640, 480);
        let share = d.visible as f64 / d.sunlit as f64;
        eprintln!(
            "{name}: {d:?}: {:.3}% of the sunlit pixels off by > 8/255",
            100.0 * share
        );
        assert!(share <= most, "{name}: {d:?}");
    }
}
