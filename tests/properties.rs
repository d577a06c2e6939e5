//! Properties of the estimators over random scenes, points, normals, R and n (proptest on the
//! CPU; seeded random batches through `ao_at_points` on every GPU backend with an adapter).

mod common;

use glam::DVec3;
use proptest::prelude::*;
use sdf_vao::contract::{AoMethod, AoParams, AoPoint, Axis, FreeLength};
use sdf_vao::numeric::SplitMix64;
use sdf_vao::scene::Scene;
use sdf_vao::scene::{ImageSize, Length, SampleCount};

/// A random scene: a floor and up to four spheres and boxes near the origin.
fn random_scene(rng: &mut SplitMix64, radius: f64, samples: u32) -> Scene {
    let mut objects = String::from(common::FLOOR);
    let count = 1 + (rng.next_u64() % 4) as usize;
    for _ in 0..count {
        let c = DVec3::new(
            rng.next_f64() * 4.0 - 2.0,
            rng.next_f64() * 1.5,
            rng.next_f64() * 4.0 - 2.0,
        );
        let s = 0.1 + rng.next_f64();
        if rng.next_u64() % 2 == 0 {
            objects += &format!(
                "\n[[object]]\ntype = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {s}\n",
                c.x, c.y, c.z
            );
        } else {
            objects += &format!(
                "\n[[object]]\ntype = \"box\"\ncenter = [{}, {}, {}]\nhalf_extents = [{s}, {}, {}]\nrotate = [0.0, {}, 0.0]\n",
                c.x,
                c.y,
                c.z,
                0.5 * s + 0.05,
                s,
                rng.next_f64() * 90.0
            );
        }
    }
    let mut scene = common::scene(&objects, radius);
    scene.ao.samples = SampleCount::new(samples).unwrap();
    scene.ao.rays = 16;
    scene.ao.chords = 8;
    scene
}

fn random_unit(rng: &mut SplitMix64) -> DVec3 {
    loop {
        let v = DVec3::new(
            rng.next_f64() * 2.0 - 1.0,
            rng.next_f64() * 2.0 - 1.0,
            rng.next_f64() * 2.0 - 1.0,
        );
        if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
            return v.normalize();
        }
    }
}

fn random_points(rng: &mut SplitMix64, scene: &Scene, n: usize) -> Vec<AoPoint> {
    (0..n)
        .map(|_| {
            let position = DVec3::new(
                rng.next_f64() * 6.0 - 3.0,
                rng.next_f64() * 2.0 - 0.2,
                rng.next_f64() * 6.0 - 3.0,
            );
            let a = (rng.next_f64() * 16.0) as usize % 16;
            let rot = sdf_vao::contract::samples::rotation_table()[a];
            AoPoint {
                position,
                normal: random_unit(rng),
                view: (position - scene.camera.position).normalize(),
                jitter: sdf_vao::contract::Jitter {
                    rotation: rot,
                    shift: [0.0, 0.0],
                },
            }
        })
        .collect()
}

fn params(scene: &Scene, method: AoMethod, axis: Axis) -> AoParams {
    let mut s = scene.ao.clone();
    s.method = method;
    s.axis = axis;
    // The points are turned by the tile's rotations and take no shifts.
    s.decorrelation = Some(sdf_vao::contract::Decorrelation::Tile4);
    AoParams::new(&s)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    /// V is finite and in [0, 1] for every method, anywhere: on, above or inside surfaces.
    #[test]
    fn ao_is_finite_and_in_the_unit_interval(seed in any::<u64>(), log_r in -3.0f64..2.0, n in 1u32..64) {
        let mut rng = SplitMix64(seed);
        let scene = random_scene(&mut rng, 10f64.powf(log_r), n);
        let points = random_points(&mut rng, &scene, 4);
        for method in AoMethod::POINTWISE {
            for axis in [Axis::Normal, Axis::View] {
                for v in sdf_vao::cpu::ao_at_points(&scene, &params(&scene, method, axis), &points) {
                    prop_assert!(v.is_finite() && (0.0..=1.0).contains(&v), "{method:?} {axis:?}: {v}");
                }
            }
        }
    }

    /// An open plane gives 1 at any position (up to 1e5 from the origin), orientation, offset
    /// and R, for the volumetric estimator (WIS, both axes) and the containment test.
    ///
    /// The containment test is exact (measured 0 over 3000 random planes), so 1e-6. The pipe
    /// estimator's ∂f/∂z is an f32 central difference whose rounding error is about
    /// ulp(|q|) / (2δ), up to 0.6% of the slope at the step's distance floor (1e-5 |q|); a pipe
    /// through the disk's centre has h ≈ r, so that error moves its z* into the chord and V
    /// comes out near 1 - e/2. Measured worst over 3000 random planes (R 1e-2…1e2, n 1…64):
    /// 3.5e-4 for the normal axis, 9.9e-5 for the view axis; the bound is 1e-3. The analytic
    /// tests (axis-aligned and tilted planes) keep 1e-6.
    #[test]
    fn plane_gives_one_anywhere(seed in any::<u64>(), log_r in -2.0f64..2.0, offset in -1e5f64..1e5) {
        let mut rng = SplitMix64(seed);
        let n = random_unit(&mut rng);
        let along = n.any_orthonormal_vector() * (rng.next_f64() * 2e3 - 1e3);
        let x = n * offset + along;
        let t = n.any_orthonormal_vector();
        let camera = x + n * 2.0 + t * 2.0;
        let up = n.cross(t);
        let text = format!(
            "[camera]\nposition = [{}, {}, {}]\nlook_at = [{}, {}, {}]\nup = [{}, {}, {}]\n[ao]\nradius = {}\n[[object]]\ntype = \"plane\"\nnormal = [{}, {}, {}]\noffset = {offset}\n",
            camera.x, camera.y, camera.z, x.x, x.y, x.z, up.x, up.y, up.z,
            10f64.powf(log_r), n.x, n.y, n.z
        );
        let scene = sdf_vao::scene::parse("plane.toml", &text).expect("valid scene");
        let point = AoPoint { position: x, normal: n, view: (x - camera).normalize(), jitter: sdf_vao::contract::Jitter::NONE };
        for (method, axis, bound) in [
            (AoMethod::Volumetric, Axis::Normal, 1e-3),
            (AoMethod::Volumetric, Axis::View, 1e-3),
            (AoMethod::Containment, Axis::Normal, 1e-6),
        ] {
            let v = sdf_vao::cpu::ao_at_points(&scene, &params(&scene, method, axis), &[point])[0];
            prop_assert!((v - 1.0).abs() <= bound, "{method:?} {axis:?}: {v}");
        }
    }

    /// Adding an occluder never raises the exact V: it can only shorten a chord's free length.
    /// 1e-6 allows for the bisection's tolerance (1e-7 R per crossing).
    #[test]
    fn an_occluder_never_raises_exact_v(seed in any::<u64>(), log_r in -1.0f64..1.0) {
        let mut rng = SplitMix64(seed);
        let radius = 10f64.powf(log_r);
        let base = random_scene(&mut rng, radius, 8);
        let c = DVec3::new(rng.next_f64() * 2.0 - 1.0, rng.next_f64() * radius, rng.next_f64() * 2.0 - 1.0);
        let mut more = base.clone();
        more.objects.push(sdf_vao::scene::Object::plain(sdf_vao::scene::Shape::Sphere {
            center: c,
            radius: Length::new(0.05 + rng.next_f64() * radius).unwrap(),
        }));
        let x = DVec3::new(rng.next_f64() * 2.0 - 1.0, 0.0, rng.next_f64() * 2.0 - 1.0);
        let program_base = sdf_vao::sdf::Program::new(&base.objects);
        let f0 = |p: DVec3| program_base.distance(p);
        let program_more = sdf_vao::sdf::Program::new(&more.objects);
        let f1 = |p: DVec3| program_more.distance(p);
        let v0 = sdf_vao::cpu::ao_exact(&f0, x, DVec3::Y, radius, 16, FreeLength::Volume);
        let v1 = sdf_vao::cpu::ao_exact(&f1, x, DVec3::Y, radius, 16, FreeLength::Volume);
        prop_assert!(v1 <= v0 + 1e-6, "{v1} > {v0}");
    }
}

fn ao_off_fraction(a: &sdf_vao::Frame, b: &sdf_vao::Frame) -> f64 {
    a.ao.iter()
        .zip(&b.ao)
        .filter(|(x, y)| (*x - *y).abs() > 2.0 / 255.0)
        .count() as f64
        / a.ao.len() as f64
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: None, ..ProptestConfig::default() })]

    /// Translating the whole scene, camera included, by up to 1e5 changes the AO image by at
    /// most 2/255 on 99.5% of the pixels (the GPU issue's bound; measured: identical).
    #[test]
    fn translation_leaves_the_image(x in -1e5f64..1e5, y in -1e5f64..1e5, z in -1e5f64..1e5) {
        let mut scene = common::ball_on_floor(0.5, 1.0);
        scene.image = ImageSize::new(32, 24).unwrap();
        let home = sdf_vao::cpu::render(&scene, &|_| {});
        let moved = sdf_vao::cpu::render(&scene.translated(DVec3::new(x, y, z)), &|_| {});
        prop_assert!(ao_off_fraction(&home, &moved) <= 0.005);
    }

    /// Scaling the whole scene together with R by 1e-3…1e3 leaves the AO image, to the same
    /// bound: every step and epsilon scales with L or R.
    #[test]
    fn scaling_with_r_leaves_the_image(log_s in -3.0f64..3.0) {
        let mut scene = common::ball_on_floor(0.5, 1.0);
        scene.image = ImageSize::new(32, 24).unwrap();
        let home = sdf_vao::cpu::render(&scene, &|_| {});
        let scaled = sdf_vao::cpu::render(&scene.scaled(10f64.powf(log_s)), &|_| {});
        prop_assert!(ao_off_fraction(&home, &scaled) <= 0.005);
    }
}

/// The first two properties on the GPU: seeded random batches of points through the probe, held
/// to the CPU mirror (2/255 on 99.5% of the values) and to [0, 1].
#[test]
fn gpu_properties_on_random_batches() {
    for (name, mut r) in common::gpu_renderers("the GPU properties") {
        let mut rng = SplitMix64(2026);
        for _ in 0..6 {
            let radius = 10f64.powf(rng.next_f64() * 3.0 - 2.0);
            let n = 1 + (rng.next_u64() % 32) as u32;
            let scene = random_scene(&mut rng, radius, n);
            let points = random_points(&mut rng, &scene, 256);
            for method in [AoMethod::Volumetric, AoMethod::Containment] {
                for axis in [Axis::Normal, Axis::View] {
                    let p = params(&scene, method, axis);
                    let cpu = sdf_vao::cpu::ao_at_points(&scene, &p, &points);
                    let gpu = pollster::block_on(r.ao_at_points("random", &scene, &p, &points))
                        .expect("probe");
                    assert!(
                        gpu.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)),
                        "{name}"
                    );
                    let off = cpu
                        .iter()
                        .zip(&gpu)
                        .filter(|(c, g)| (*c - *g).abs() > 2.0 / 255.0)
                        .count();
                    assert!(
                        off as f64 <= 0.005 * cpu.len() as f64,
                        "{name} {method:?} {axis:?}: {off} of 256 off"
                    );
                }
            }
        }
    }
}
