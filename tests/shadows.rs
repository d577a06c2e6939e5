//! The sun's shadow rays against an f64 reference that traces each with a tight step, on the
//! scenes whose fields are bounds (displaced objects, height fields), where a shadow ray that
//! starts a few ε off the surface can stop on the surface it left.

mod common;

use glam::{DVec3, Vec3};
use sdf_vao::contract::StepPolicy;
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
    scene: &sdf_vao::scene::Scene,
    program: &Program,
    p: Vec3,
    n: Vec3,
    view: Vec3,
    v: f32,
) -> [u8; 3] {
    let mut params = sdf_vao::contract::AoParams::new(&scene.ao);
    params.decorrelation = sdf_vao::contract::Decorrelation::None;
    let ao = sdf_vao::cpu::ao_at(scene, &params, p, n, view, sdf_vao::contract::Jitter::NONE);
    let albedo = program.material(p).1;
    let c = sdf_vao::cpu::shade::shade(albedo, n, ao, &scene.lighting, v, n);
    c.map(|x| (sdf_vao::output::srgb_encode(x) * 255.0 + 0.5) as u8)
}

fn shadow_disagreements(scene: &sdf_vao::scene::Scene, w: u32, h: u32) -> Disagreement {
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
/// were 1.008% and 11.52%; then 0.005% and 0.169%; with the triplanar stones and the terrain
/// at 1025 samples a side, 0.011% and 0.103% (docs/shadows.md).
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

/// The hits' projection onto bound surfaces never lands deeper inside than a shadow ray's
/// origin gets out of (its 4 ε offset and its clearing steps, 4 ε each): from deeper, a sunlit
/// point reads as shadowed. Newton steps along a fixed normal jumped far past the surface
/// where the bound is nearly flat (|∇f| down to 0.07 between bumps) or its slope changes: on
/// the stones at 320×240, 205 of 76 800 hits lay deeper than 4 ε, the deepest at 902 ε, which
/// showed as dark specks on the sunlit stones. With |∇f| floored at the bound's smallest slope
/// and regula falsi after a crossing: deepest 2.0 ε (stones) and 18.6 ε (terrain).
#[test]
fn hits_project_onto_bound_surfaces() {
    for name in ["stones.toml", "terrain.toml"] {
        let mut scene = common::shipped(name).camera_relative();
        let (w, h) = (320, 240);
        scene.image = sdf_vao::scene::ImageSize::new(w, h).unwrap();
        let policy = StepPolicy::for_scene(&scene);
        let program = Program::new(&scene.objects);
        let field = |p: Vec3| program.distance(p);
        let mut deepest = 0.0f64;
        for y in 0..h {
            for x in 0..w {
                let (o, dir) = camera_ray(&scene.camera, w, h, x, y);
                let Some(t) = raymarch(&field, o, dir, &policy) else {
                    continue;
                };
                let (p, _) = surface_point(&field, o + dir * t, dir, &policy);
                let depth = -program.distance(p.as_dvec3()) / f64::from(policy.min_eps);
                deepest = deepest.max(depth);
            }
        }
        let escape = 4.0 * f64::from(1 + sdf_vao::contract::SHADOW_CLEAR_STEPS);
        eprintln!("{name}: the deepest hit lies {deepest:.1} eps inside (escape: {escape} eps)");
        assert!(deepest <= escape, "{name}");
    }
}

/// The share of the sun's disk (angular radius θ about `to_sun`) visible from `x`: the mean of
/// `rings` × `4 rings` hard shadow rays traced by `reference_visibility`, stratified over the
/// disk in equal solid angles (cos α uniform in [cos θ, 1], the azimuth uniform).
fn disk_average(
    f: &impl Fn(DVec3) -> f64,
    x: DVec3,
    n: DVec3,
    to_sun: DVec3,
    theta: f64,
    scale: f64,
    rings: u32,
) -> f64 {
    let (u, v) = sdf_vao::numeric::tangent_frame(to_sun);
    let mut sum = 0.0;
    for i in 0..rings {
        let cos_a = 1.0 - (1.0 - theta.cos()) * (f64::from(i) + 0.5) / f64::from(rings);
        let sin_a = (1.0 - cos_a * cos_a).sqrt();
        for j in 0..4 * rings {
            // Each ring turned by half a step from the last: no spokes.
            let phi = std::f64::consts::TAU * (f64::from(j) + 0.5 * f64::from(i % 2))
                / f64::from(4 * rings);
            let dir = to_sun * cos_a + (u * phi.cos() + v * phi.sin()) * sin_a;
            sum += f64::from(reference_visibility(f, x, n, dir, scale));
        }
    }
    sum / f64::from(4 * rings * rings)
}

/// Where, moving outward along a transect of `values` (sampled every `step`), the values
/// first reach `level` after `from`: linear interpolation between samples.
fn crossing(values: &[f64], step: f64, from: usize, level: f64) -> f64 {
    for i in from..values.len() - 1 {
        let (a, b) = (values[i], values[i + 1]);
        if (a - level) * (b - level) <= 0.0 && a != b {
            return step * (i as f64 + (level - a) / (b - a));
        }
    }
    panic!("the transect never reaches {level}");
}

/// The soft shadow (iq's closest approach, `sun_penumbra`) of a ball over a floor under a sun
/// 8° across, against the average of 1024 hard shadow rays over the sun's disk, on the floor
/// around the shadow: the mean |Δ| of the shadow factor over the penumbra (where the reference
/// is in (0.01, 0.99)) is at most 0.02, and the penumbra's width (0.1 to 0.9) on a transect
/// through the shadow is within 20% of the reference's on both sides (the targets).
/// Measured: 340 penumbra points, mean |Δ| 0.0113, largest 0.028; widths 0.0737 against
/// 0.0732 and 0.1125 against 0.1121 (docs/shadows.md).
#[test]
fn soft_shadow_matches_the_sun_disk_average() {
    let scene =
        sdf_vao::scene::parse("penumbra.toml", include_str!("regress/penumbra.toml")).unwrap();
    let policy = StepPolicy::for_scene(&scene);
    let program = Program::new(&scene.objects);
    let f32_field = |p: Vec3| program.distance(p);
    let f64_field = |p: DVec3| program.distance(p);
    let sun = scene.lighting.sun.as_ref().unwrap();
    let to_sun = sun.direction.get();
    let theta = (0.5 * sun.angle).to_radians();
    let (tan, scale) = (sun.tan_radius() as f32, scene.camera.scale());
    let up = DVec3::Y;
    let estimate = |x: DVec3| {
        let v = sdf_vao::cpu::raymarch::sun_penumbra(
            &f32_field,
            x.as_vec3(),
            up.as_vec3(),
            to_sun.as_vec3(),
            tan,
            &policy,
        );
        f64::from(v)
    };
    let reference = |x: DVec3| disk_average(&f64_field, x, up, to_sun, theta, scale, 16);
    // The ball's centre (0, 0.7, 0) cast along the sun onto the floor.
    let centre = DVec3::new(0.0, 0.7, 0.0) - to_sun * (0.7 / to_sun.y);
    let (mut sum, mut count, mut worst) = (0.0, 0, 0.0f64);
    for i in 0..41 {
        for j in 0..41 {
            let x = centre + DVec3::new(f64::from(i) - 20.0, 0.0, f64::from(j) - 20.0) * 0.03;
            let r = reference(x);
            if r > 0.01 && r < 0.99 {
                let d = (estimate(x) - r).abs();
                sum += d;
                count += 1;
                worst = worst.max(d);
            }
        }
    }
    let mean = sum / f64::from(count);
    // Along x through the shadow's centre, out to both sides.
    let step = 0.002;
    let transect = |g: &dyn Fn(DVec3) -> f64, side: f64| -> Vec<f64> {
        (0..400)
            .map(|k| g(centre + DVec3::X * (side * step * f64::from(k))))
            .collect()
    };
    let mut widths = Vec::new();
    for side in [1.0, -1.0] {
        let (e, r) = (transect(&estimate, side), transect(&reference, side));
        let width = |v: &[f64]| crossing(v, step, 0, 0.9) - crossing(v, step, 0, 0.1);
        widths.push((width(&e), width(&r)));
    }
    eprintln!(
        "penumbra: {count} points, mean |Δ| {mean:.4}, largest {worst:.3}; widths (estimate, \
         reference) {widths:.4?}"
    );
    assert!(count > 50, "the grid crosses the penumbra");
    assert!(mean <= 0.02, "mean |Δ| {mean}");
    for (e, r) in widths {
        assert!((e / r - 1.0).abs() <= 0.2, "width {e} against {r}");
    }
}
