//! Height fields: the paper's height-field VAO (z* read from the heights for pipes along the
//! up axis), checked against the exact reference and an independent volume integral.

mod common;

use std::f64::consts::PI;

use glam::DVec3;
use sdf_vao::contract::{AoMethod, AoParams, Axis};
use sdf_vao::heightmap::HeightMap;
use sdf_vao::scene::Scene;
use sdf_vao::scene::{Heightfield, Shape};

/// A scene holding one 4×4 height field of height 1 at the origin, whose map is `samples`
/// (`width` columns along x, `rows` along z).
fn height_field_scene(width: u32, rows: u32, samples: Vec<f32>, radius: f64) -> Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 3.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n[ao]\nradius = {radius}\n\
         [[object]]\ntype = \"heightfield\"\nsize = [4.0, 4.0]\nheight = 1.0\ndepth = 2.0\nnoise = {{ resolution = 2 }}\n"
    );
    let mut scene = sdf_vao::scene::parse("hf.toml", &text).unwrap();
    let Shape::Heightfield(hf) = &scene.objects[0].shape else {
        unreachable!()
    };
    let map = HeightMap {
        width,
        height: rows,
        samples: samples.into(),
    };
    scene.objects[0].shape =
        Shape::Heightfield(Heightfield::new(hf.size, hf.height, hf.depth, map));
    // These cases are the paper's height-field VAO: Eq. 6 and its one-step pipes.
    scene.ao.free_length = sdf_vao::contract::FreeLength::Volume;
    scene.ao.pipe_model = sdf_vao::contract::PipeModel::Taylor;
    scene
}

/// The AO of `method` at `x` (normal `n`) with the pipes through a dense 60×60 disk grid.
fn ao_dense(scene: &Scene, method: AoMethod, axis: Axis, x: DVec3, n: DVec3) -> f64 {
    let mut settings = scene.ao.clone();
    settings.method = method;
    settings.axis = axis;
    // The dense disk's points, taken as they are.
    settings.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
    let mut params = AoParams::new(&settings);
    params.samples.disk = common::dense_disk(60);
    let view = (x - scene.camera.position).normalize().as_vec3();
    sdf_vao::cpu::ao_at(
        scene,
        &params,
        x.as_vec3(),
        n.as_vec3(),
        view,
        sdf_vao::contract::Jitter::NONE,
    ) as f64
}

/// A flat height field is a plane: every estimator and the reference give 1 on it.
#[test]
fn flat_height_field_gives_one() {
    let scene = height_field_scene(3, 3, vec![0.5; 9], 1.0);
    let x = DVec3::new(0.3, 0.5, -0.2);
    for axis in [Axis::Up, Axis::Normal, Axis::View] {
        let v = common::ao_with(
            &scene,
            AoMethod::Volumetric,
            x,
            DVec3::Y,
            16,
            sdf_vao::contract::Normalization::Wis,
            axis,
        );
        assert!((v - 1.0).abs() < 1e-6, "{axis:?}: {v}");
    }
    for method in [AoMethod::Exact, AoMethod::Containment, AoMethod::Raytraced] {
        let v = common::ao(&scene, method, x, DVec3::Y, 16);
        assert!((v - 1.0).abs() < 1e-6, "{method:?}: {v}");
    }
}

/// Heights 0.5 + A sin(2π k u) along x, constant along z, sampled finely.
const A: f64 = 0.4;
const K: f64 = 3.0;
fn sine_height(x: f64) -> f64 {
    // u = x / 4 + 1/2 over the 4-unit rectangle.
    0.5 + A * (2.0 * PI * K * (x / 4.0 + 0.5)).sin()
}

fn sine_scene(radius: f64) -> Scene {
    let width = 2049;
    let samples: Vec<f32> = (0..2)
        .flat_map(|_| {
            (0..width).map(|i| sine_height(-2.0 + 4.0 * i as f64 / (width - 1) as f64) as f32)
        })
        .collect();
    height_field_scene(width, 2, samples, radius)
}

/// The free fraction of the tangent sphere at the surface point above `x0`, integrated
/// independently of every estimator: a 120³ midpoint grid over the sphere's bounding cube,
/// counting the points inside the sphere that lie above the true sine surface.
fn sine_volume_integral(x0: f64, radius: f64) -> f64 {
    let r = radius / 2.0;
    let slope = A * 2.0 * PI * K / 4.0 * (2.0 * PI * K * (x0 / 4.0 + 0.5)).cos();
    let n = DVec3::new(-slope, 1.0, 0.0).normalize();
    let c = DVec3::new(x0, sine_height(x0), 0.0) + n * r;
    let side = 120;
    let (mut inside, mut free) = (0u64, 0u64);
    for k in 0..side {
        for j in 0..side {
            for i in 0..side {
                let t = |m: usize| -r + (2.0 * m as f64 + 1.0) * r / side as f64;
                let p = c + DVec3::new(t(i), t(j), t(k));
                if (p - c).length_squared() <= r * r {
                    inside += 1;
                    if p.y >= sine_height(p.x) {
                        free += 1;
                    }
                }
            }
        }
    }
    free as f64 / inside as f64
}

/// On the sine field, pipes along the up axis read every crossing exactly (a vertical line
/// crosses a height field once), so with a dense disk the estimator matches the volume
/// integral to the grid's resolution: 0.004 covers the 120³ grid's count error (measured
/// against 200³: within 0.001) plus the dense disk's 60×60 cells (0.002, analytic.rs). The
/// exact reference (f64, bracketed chord roots) agrees to the notes' 0.002 plus the grid's.
#[test]
fn sine_height_field_matches_an_independent_integral() {
    let radius = 1.5;
    let scene = sine_scene(radius);
    // The period is 4/3: a valley floor at x = -1, its flanks, and a crest at x = -1/3.
    for x0 in [-1.0, -0.9, -0.75, -0.6, -1.0 / 3.0] {
        let y0 = sine_height(x0);
        let slope = A * 2.0 * PI * K / 4.0 * (2.0 * PI * K * (x0 / 4.0 + 0.5)).cos();
        let n = DVec3::new(-slope, 1.0, 0.0).normalize();
        let x = DVec3::new(x0, y0, 0.0);
        let integral = sine_volume_integral(x0, radius);
        let up = ao_dense(&scene, AoMethod::Volumetric, Axis::Up, x, n);
        let exact = common::ao(&scene, AoMethod::Exact, x, n, 16);
        eprintln!("x0 {x0}: integral {integral:.4} up {up:.4} exact {exact:.4}");
        assert!(
            (up - integral).abs() < 0.004,
            "x0 = {x0}: pipes {up} vs {integral}"
        );
        assert!(
            (exact - integral).abs() < 0.004,
            "x0 = {x0}: exact {exact} vs {integral}"
        );
    }
}

/// The estimator's direct read is a separate factor of the product: a ball on a flat height
/// field darkens it as it darkens a plane (analytic case 2 of the notes).
#[test]
fn ball_on_flat_height_field_is_the_lens_case() {
    let mut scene = height_field_scene(3, 3, vec![0.0; 9], 1.0);
    let ball = sdf_vao::scene::parse(
        "b.toml",
        "[camera]\nposition = [0.0, 3.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\ntype = \"sphere\"\ncenter = [0.0, 0.5, 0.0]\nradius = 0.5\n",
    )
    .unwrap();
    scene.objects.extend(ball.objects);
    let x = DVec3::new(0.3, 0.0, 0.0);
    let exact = common::ball_exact(1.0, 0.5, 0.3);
    let reference = common::ao(&scene, AoMethod::Exact, x, DVec3::Y, 16);
    assert!((reference - exact).abs() < 0.002, "{reference} vs {exact}");
    // Pipes along the up axis are the normal axis here: the sphere's factor has the notes'
    // lens bias (0.316 for the normal axis with a dense disk), the height field adds nothing.
    let up = ao_dense(&scene, AoMethod::Volumetric, Axis::Up, x, DVec3::Y);
    let normal = ao_dense(&scene, AoMethod::Volumetric, Axis::Normal, x, DVec3::Y);
    assert!((up - normal).abs() < 1e-6, "{up} {normal}");
    assert!((up - 0.316).abs() < 0.003, "{up}");
}

/// The GPU reads the same heights: its AO matches the CPU mirror on the terrain scene
/// (checked with the others in tests/gpu.rs) and at points, through the probe pass.
#[test]
fn gpu_height_field_factor_matches_cpu() {
    let mut renderers = common::gpu_renderers("height fields");
    if renderers.is_empty() {
        return;
    }
    let scene = sine_scene(1.0);
    let mut settings = scene.ao.clone();
    settings.axis = Axis::Up;
    settings.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
    let params = AoParams::new(&settings);
    let points: Vec<sdf_vao::contract::AoPoint> = (0..32)
        .map(|i| {
            let x0 = -1.5 + 3.0 * i as f64 / 31.0;
            let slope = A * 2.0 * PI * K / 4.0 * (2.0 * PI * K * (x0 / 4.0 + 0.5)).cos();
            sdf_vao::contract::AoPoint {
                position: DVec3::new(x0, sine_height(x0), 0.1),
                normal: DVec3::new(-slope, 1.0, 0.0).normalize(),
                view: DVec3::new(0.0, -0.6, -0.8),
                jitter: sdf_vao::contract::Jitter::NONE,
            }
        })
        .collect();
    let cpu = sdf_vao::cpu::ao_at_points(&scene, &params, &points);
    for (backend, r) in renderers.iter_mut() {
        let gpu = pollster::block_on(r.ao_at_points("sine", &scene, &params, &points)).unwrap();
        for (i, (g, c)) in gpu.iter().zip(&cpu).enumerate() {
            // 2/255, the GPU issue's tolerance.
            assert!(
                (g - c).abs() <= 2.0 / 255.0,
                "{backend} point {i}: {g} vs {c}"
            );
        }
    }
}

/// A scene text with a displaced floor (and optionally a displaced ball), relief on or off.
fn displaced(map: &str, amplitude: f64, ball: bool, relief: bool) -> Scene {
    let ball = if ball {
        format!(
            "[[object]]\ntype = \"sphere\"\ncenter = [0.0, 0.4, 0.0]\nradius = 0.4\ndisplace = {{ {map}, amplitude = {amplitude}, tile = 0.5 }}\n"
        )
    } else {
        String::new()
    };
    let text = format!(
        "[camera]\nposition = [0.0, 1.5, 2.0]\nlook_at = [0.0, 0.2, 0.0]\n[image]\nwidth = 64\nheight = 48\n\
         [ao]\nradius = 0.4\nsamples = 16\ndecorrelation = \"none\"\ndenoise = \"none\"\nrelief_occlusion = {relief}\n\
         [[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\ndisplace = {{ {map}, amplitude = {amplitude}, tile = 1.0 }}\n{ball}"
    );
    sdf_vao::scene::parse("displaced.toml", &text).unwrap()
}

/// A flat displacement map (noise of resolution 2 at one seed is two samples; a constant map
/// via a 1-octave noise would not be flat, so the map is replaced) raises the floor uniformly:
/// it stays an open plane, and every estimator gives 1 on it, relief factor on or off.
#[test]
fn uniform_displacement_is_still_a_plane() {
    for relief in [true, false] {
        let mut scene = displaced("noise = { resolution = 2 }", 0.1, false, relief);
        if let Some(dp) = scene.objects[0].displace.as_mut() {
            *dp = sdf_vao::scene::Displace::new(
                HeightMap {
                    width: 2,
                    height: 2,
                    samples: vec![0.5; 4].into(),
                },
                dp.amplitude,
                dp.tile,
                dp.projection,
            );
        }
        let frame = sdf_vao::cpu::render(&scene, &|_| {});
        let worst = (0..frame.ao.len())
            .filter(|&i| frame.hit(i))
            .map(|i| (frame.ao[i] - 1.0).abs())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "relief {relief}: {worst}");
    }
}

/// The displaced distance is a bound: it changes by no more than the distance between two
/// points (1-Lipschitz), at 20 000 random pairs around a displaced floor and ball.
#[test]
fn displaced_distance_is_a_bound() {
    let scene = displaced(
        "noise = { octaves = 4, frequency = 6.0, seed = 3, resolution = 129 }",
        0.12,
        true,
        true,
    );
    let mut rng = sdf_vao::numeric::SplitMix64(5);
    let mut r = || rng.next_f64();
    for _ in 0..20_000 {
        let p = DVec3::new(r() * 2.0 - 1.0, r() * 0.9 - 0.05, r() * 2.0 - 1.0);
        let q = p + DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 0.05;
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |x: DVec3| program.distance(x);
        // 1e-9: f64 rounding of the bilinear interpolation.
        assert!((f(p) - f(q)).abs() <= (p - q).length() + 1e-9, "{p} {q}");
    }
}

/// The box triplanar displacement blends in holds the object: every point of a grid around a
/// rounded union of a ball and a turned capsule, and around a turned torus, where the field is
/// inside lies in the object's box.
#[test]
fn the_solid_lies_in_its_box() {
    let camera = "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n";
    let text = format!(
        "{camera}[[object]]\ntype = \"union\"\nround = 0.05\nchildren = [\n\
         {{ type = \"sphere\", center = [0.3, 0.0, 0.0], radius = 0.2 }},\n\
         {{ type = \"capsule\", a = [-0.3, 0.0, 0.0], b = [0.0, 0.3, 0.1], radius = 0.1, rotate = [20.0, 0.0, 0.0] }},\n]\n\
         [[object]]\ntype = \"torus\"\ncenter = [0.0, 0.5, 0.0]\nmajor_radius = 0.3\nminor_radius = 0.05\nrotate = [30.0, 10.0, 0.0]\n"
    );
    let o = sdf_vao::scene::parse("box.toml", &text).unwrap().objects;
    let program = sdf_vao::sdf::Program::new(&o);
    for (i, object) in o.iter().enumerate() {
        let b = object.box_in_parent().unwrap();
        let id = program.top[i];
        let mut inside = 0;
        for x in 0..40 {
            for y in 0..40 {
                for z in 0..40 {
                    let p = DVec3::new(x as f64, y as f64, z as f64) / 39.0 * 2.0 - 1.0;
                    if program.function_distance(id, p) < 0.0 {
                        inside += 1;
                        assert!(p.cmpge(b.lo - 1e-9).all() && p.cmple(b.hi + 1e-9).all());
                    }
                }
            }
        }
        assert!(inside > 20, "object {i}: {inside} grid points inside");
    }
}

/// A displaced box, by `projection` (`""` for the default).
fn displaced_box(projection: &str) -> Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n\
         [[object]]\ntype = \"round_box\"\ncenter = [0.0, 0.0, 0.0]\nhalf_extents = [0.4, 0.15, 0.3]\n\
         radius = 0.05\nrotate = [10.0, 30.0, 0.0]\n\
         displace = {{ noise = {{ octaves = 3, frequency = 4.0, seed = 2, resolution = 129 }}, \
         amplitude = 0.08, tile = 0.5{projection} }}\n"
    );
    sdf_vao::scene::parse("box.toml", &text).unwrap()
}

/// Triplanar displacement does not stretch: on a box's side face (local normal x) the height
/// varies along the face's vertical (y) about as much as along its width (z), where the
/// planar projection is constant along y. RMS of the height's differences over a 40×40 grid
/// of the face, step 0.005.
#[test]
fn triplanar_displacement_does_not_stretch_the_sides() {
    let rms = |scene: &Scene| {
        let dp = scene.objects[0].displace.as_ref().unwrap();
        let h = |y: f64, z: f64| sdf_vao::sdf::relief_height(dp, DVec3::new(0.4, y, z));
        let (mut along_y, mut along_z) = (0.0, 0.0);
        for i in 0..40 {
            for j in 0..40 {
                let (y, z) = (-0.1 + 0.2 * i as f64 / 39.0, -0.25 + 0.5 * j as f64 / 39.0);
                along_y += (h(y + 0.005, z) - h(y, z)).powi(2);
                along_z += (h(y, z + 0.005) - h(y, z)).powi(2);
            }
        }
        (along_y / 1600.0).sqrt() / (along_z / 1600.0).sqrt()
    };
    let triplanar = rms(&displaced_box(""));
    let planar = rms(&displaced_box(", projection = \"planar\""));
    eprintln!("side face RMS ratio y/z: triplanar {triplanar:.3}, planar {planar:.3}");
    assert_eq!(planar, 0.0, "planar is constant along y on the side");
    assert!((0.5..2.0).contains(&triplanar), "{triplanar}");
}

/// The triplanar displaced distance is a bound too, with the blend's share in its Lipschitz
/// constant: 20 000 random pairs around a displaced box. (Measured: the field changes by at
/// most 0.35 of the distance; 0.59 with the planar divisor. The bound is safe, not tight.)
#[test]
fn triplanar_distance_is_a_bound() {
    let scene = displaced_box("");
    let program = sdf_vao::sdf::Program::new(&scene.objects);
    let mut rng = sdf_vao::numeric::SplitMix64(9);
    let mut r = || rng.next_f64();
    let mut worst = 0.0f64;
    for _ in 0..20_000 {
        let p = DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 1.2;
        let q = p + DVec3::new(r() - 0.5, r() - 0.5, r() - 0.5) * 0.02;
        let ratio = (program.distance(p) - program.distance(q)).abs() / (p - q).length();
        // 1e-9: f64 rounding of the bilinear interpolation.
        assert!(ratio <= 1.0 + 1e-9, "{p} {q}: {ratio}");
        worst = worst.max(ratio);
    }
    eprintln!("largest change per length {worst:.3}");
}

/// Displaced surfaces occlude themselves in their crevices: with the relief factor the AO of a
/// rough floor and ball falls below 0.9 in places, as the exact reference's does, while the
/// floor alone undisplaced is open everywhere; and, with the certified pipes at depth 2, the
/// relief factor is at least as close to the reference as stepping the displaced surfaces with
/// those pipes (measured: MAE 0.0432 against 0.0470; 5% is the margin for that ordering, not
/// for either figure). At the default depth 3 the order turns (0.0220 against 0.0202): the
/// deeper subdivision steps the relief itself better than the factor reads it.
#[test]
fn displacement_occludes_its_crevices() {
    let map = "noise = { octaves = 3, frequency = 6.0, seed = 9, resolution = 129 }";
    let mut on = displaced(map, 0.3, true, true);
    let mut off = displaced(map, 0.3, true, false);
    on.ao.pipe_steps = Some(2);
    off.ao.pipe_steps = Some(2);
    let mut exact = on.clone();
    exact.ao.method = AoMethod::Exact;
    exact.ao.chords = 32;
    let render = |s: &Scene| sdf_vao::cpu::render(s, &|_| {});
    let (a, b, e) = (render(&on), render(&off), render(&exact));
    let hits: Vec<usize> = (0..a.ao.len()).filter(|&i| a.hit(i) && e.hit(i)).collect();
    let dark = |f: &sdf_vao::Frame| hits.iter().filter(|&&i| f.ao[i] < 0.9).count();
    assert!(dark(&e) > 20, "the reference sees crevices: {}", dark(&e));
    assert!(dark(&a) > 20, "the relief factor sees them: {}", dark(&a));
    let mae = |f: &sdf_vao::Frame| {
        hits.iter()
            .map(|&i| (f.ao[i] - e.ao[i]).abs() as f64)
            .sum::<f64>()
            / hits.len() as f64
    };
    let (mae_on, mae_off) = (mae(&a), mae(&b));
    eprintln!("relief factor MAE {mae_on:.4}, Taylor on the displaced surface {mae_off:.4}");
    assert!(mae_on <= mae_off * 1.05, "{mae_on} vs {mae_off}");
    let mut flat = on.clone();
    flat.objects.truncate(1);
    flat.objects[0].displace = None;
    let f = render(&flat);
    assert!(f.ao.iter().all(|&v| (v - 1.0).abs() < 1e-5));
}
