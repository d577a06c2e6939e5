//! The extremes of `docs/numerics.md`, one test per row, on the CPU and on every GPU backend
//! with an adapter (lavapipe Vulkan and llvmpipe GL in CI). GPU results are held to the CPU
//! mirror with the GPU issue's tolerance: 2/255 on at least 99.5% of the values.

mod common;

use glam::DVec3;
use sdf_vao::contract::samples::SampleSet;
use sdf_vao::contract::{AoMethod, AoParams, AoPoint, Axis, Membership, Normalization};
use sdf_vao::gpu::GpuRenderer;
use sdf_vao::scene::Scene;
use sdf_vao::scene::{ImageSize, Length, SampleCount};

/// 2/255: one 8-bit step either way, the GPU issue's per-pixel tolerance.
const GPU_TOLERANCE: f32 = 2.0 / 255.0;

fn gpus() -> Vec<(&'static str, GpuRenderer)> {
    common::gpu_renderers("the GPU half of the numerics tests")
}

fn params(scene: &Scene, method: AoMethod) -> AoParams {
    let mut s = scene.ao.clone();
    s.method = method;
    s.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
    AoParams::new(&s)
}

fn point(scene: &Scene, position: DVec3, normal: DVec3) -> AoPoint {
    AoPoint {
        position,
        normal,
        view: (position - scene.camera.position).normalize(),
        jitter: sdf_vao::contract::Jitter::NONE,
    }
}

/// The CPU's values, checked against every GPU backend's; returns the CPU's.
fn cpu_and_gpus(scene: &Scene, params: &AoParams, points: &[AoPoint]) -> Vec<f32> {
    let cpu = sdf_vao::cpu::ao_at_points(scene, params, points);
    for v in &cpu {
        assert!(v.is_finite() && (0.0..=1.0).contains(v), "CPU value {v}");
    }
    for (name, mut r) in gpus() {
        let gpu = pollster::block_on(r.ao_at_points("numerics", scene, params, points))
            .expect("GPU probe");
        let off = cpu
            .iter()
            .zip(&gpu)
            .filter(|(c, g)| (*c - *g).abs() > GPU_TOLERANCE || !g.is_finite())
            .count();
        assert!(
            off as f64 <= 0.005 * cpu.len() as f64,
            "{name}: {off} of {} off\ncpu {cpu:?}\ngpu {gpu:?}",
            cpu.len()
        );
    }
    cpu
}

/// Pipes parallel to a surface, and the 0/0 of f = 0 and ∂f/∂z = 0 together: a pipe lying in
/// the wall of the wedge. It counts as free, on every backend, with no division.
#[test]
fn parallel_pipes_and_zero_over_zero() {
    let scene = common::wedge(1.0);
    let mut p = params(&scene, AoMethod::Volumetric);
    // One pipe at disk point (-0.5, 0): its centre is at x = 0.25 - 0.5 * 0.5 = 0, in the wall.
    p.samples = SampleSet::from_parts(vec![[-0.5, 0.0]], vec![0.5], vec![[0.0; 3]]);
    p.containment_radii = vec![0.5];
    let v = cpu_and_gpus(
        &scene,
        &p,
        &[point(&scene, DVec3::new(0.25, 0.0, 0.0), DVec3::Y)],
    );
    assert_eq!(v, vec![1.0]);
    // Pipes along the view axis, parallel to an open plane: all free.
    let plane = common::scene(common::FLOOR, 1.0);
    let mut p = params(&plane, AoMethod::Volumetric);
    p.axis = Axis::View;
    let mut x = point(&plane, DVec3::new(0.3, 0.0, 0.2), DVec3::Y);
    x.view = DVec3::X;
    let v = cpu_and_gpus(&plane, &p, &[x]);
    assert!((v[0] - 1.0).abs() <= 1e-6, "{v:?}");
}

/// Disk samples on the rim have h = 0 and add nothing; a set of rim samples only has no chord
/// at all, and WIS then returns 1 (no evidence of occlusion) while Eq. 8 returns 0.
#[test]
fn rim_samples() {
    let scene = common::ball_on_floor(0.5, 1.0);
    let mut p = params(&scene, AoMethod::Volumetric);
    p.samples = SampleSet::from_parts(
        vec![[1.0, 0.0], [0.0, -1.0], [0.0, 1.0 - 1e-7], [0.6, 0.8]],
        vec![0.5; 4],
        vec![[0.0; 3]; 4],
    );
    p.containment_radii = vec![0.5; 4];
    let x = point(&scene, DVec3::new(0.3, 0.0, 0.0), DVec3::Y);
    let v = cpu_and_gpus(&scene, &p, &[x]);
    assert_eq!(v, vec![1.0], "all four are on the rim to f32 precision");
    // Eq. 8 divides by n instead: only the near-rim sample (0, 1 - 1e-7) has a chord, of
    // half-length h = r √(1 - y²) in f32, so V = 3 (2h) / (2 R n).
    p.normalization = Normalization::Analytic;
    let y = 1.0f32 - 1e-7;
    let h = 0.5 * (1.0 - y * y).sqrt();
    let want = 3.0 * 2.0 * h / (2.0 * 1.0 * 4.0);
    let v = cpu_and_gpus(&scene, &p, &[x]);
    assert!((v[0] - want).abs() <= 1e-6, "{v:?} vs {want}");
    // Containment with the same points: finite, in [0, 1] (checked inside).
    cpu_and_gpus(&scene, &params(&scene, AoMethod::Containment), &[x]);
}

/// R from 1e-6 to 1e4 of the framing distance L, on an open floor: V stays within 0.005 of 1.
/// Measured worst: 0.9969 at R = 1e-6 L, n = 8, where the tangent sphere is about seven f32
/// ulps across; before the derivative step got its distance floor, R = 1e-4 L gave 0.9914.
#[test]
fn radius_extremes() {
    let base = common::ball_on_floor(0.5, 1.0);
    let l = base.camera.scale();
    for rel in [1e-6, 1e-5, 1e-4, 1e-2, 1.0, 1e2, 1e4] {
        let mut scene = base.clone();
        scene.ao.radius = Length::new(rel * l).unwrap();
        let xs: Vec<AoPoint> = [3.0, -2.5, 4.0]
            .iter()
            .map(|&x| point(&scene, DVec3::new(x, 0.0, 1.0), DVec3::Y))
            .collect();
        for method in [AoMethod::Volumetric, AoMethod::Containment] {
            // R = 1e4 L: the ball occupies a fraction 1e-14 of the tangent sphere.
            let v = cpu_and_gpus(&scene, &params(&scene, method), &xs);
            for x in v {
                assert!((x - 1.0).abs() <= 0.005, "{method:?} R = {rel} L: {x}");
            }
        }
    }
}

/// n = 1 and n = 1024 next to the ball and in the open.
#[test]
fn sample_count_extremes() {
    let mut scene = common::ball_on_floor(0.5, 1.0);
    let xs: Vec<AoPoint> = [0.05, 0.3, 0.6, 2.0]
        .iter()
        .map(|&x| point(&scene, DVec3::new(x, 0.0, 0.1), DVec3::Y))
        .collect();
    for n in [1, 1024] {
        scene.ao.samples = SampleCount::new(n).unwrap();
        for method in [AoMethod::Volumetric, AoMethod::Containment] {
            cpu_and_gpus(&scene, &params(&scene, method), &xs);
        }
    }
}

fn render_all(scene: &Scene) -> Vec<(String, sdf_vao::Frame)> {
    let mut out = vec![("cpu".to_string(), sdf_vao::cpu::render(scene, &|_| {}))];
    for (name, mut r) in gpus() {
        out.push((
            name.to_string(),
            pollster::block_on(r.render("numerics", scene)).expect("renders"),
        ));
    }
    out
}

/// Fraction of pixels whose AO differs by more than 2/255, and the number of non-finite values.
fn ao_difference(a: &sdf_vao::Frame, b: &sdf_vao::Frame) -> f64 {
    let off =
        a.ao.iter()
            .zip(&b.ao)
            .filter(|(x, y)| (*x - *y).abs() > GPU_TOLERANCE)
            .count();
    off as f64 / a.ao.len() as f64
}

fn assert_finite(name: &str, f: &sdf_vao::Frame) {
    assert_eq!(f.non_finite.total(), 0, "{name}: {:?}", f.non_finite);
    assert!(f.ao.iter().all(|v| v.is_finite()), "{name}: non-finite AO");
    assert!(
        f.color.iter().flatten().all(|v| v.is_finite()),
        "{name}: non-finite colour"
    );
}

fn shipped(name: &str) -> Scene {
    common::shipped(name)
}

/// The showcase moved 1e3, 1e5 and 1e6 from the origin renders as it does at home: renderers
/// work in camera-relative coordinates. Measured: identical on the CPU; before the fix, 79% of
/// the pixels were off by more than 2/255 at 1e5.
#[test]
fn far_from_the_origin() {
    let mut scene = shipped("showcase.toml");
    scene.image = ImageSize::new(64, 48).unwrap();
    let home = render_all(&scene);
    for d in [1e3, 1e5, 1e6] {
        let far = render_all(&scene.translated(DVec3::new(d, 0.5 * d, -d)));
        for ((name, a), (_, b)) in home.iter().zip(&far) {
            assert_finite(name, b);
            let frac = ao_difference(a, b);
            assert!(frac <= 0.005, "{name} at {d}: {frac} of the pixels off");
        }
    }
}

/// A camera skimming a plane: grazing rays run out of steps or distance; every value stays
/// finite, and the GPU agrees with the CPU on the pixels and silhouettes.
#[test]
fn grazing_rays() {
    let text = "[camera]\nposition = [0.0, 0.02, 4.0]\nlook_at = [0.0, 0.0, -4.0]\nfov_y = 30.0\n[image]\nwidth = 96\nheight = 72\n[[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n[[object]]\ntype = \"box\"\ncenter = [0.0, 0.2, -2.0]\nhalf_extents = [0.3, 0.2, 0.3]\n";
    let scene = sdf_vao::scene::parse("grazing.toml", text).unwrap();
    let frames = render_all(&scene);
    let cpu = &frames[0].1;
    for (name, f) in &frames {
        assert_finite(name, f);
        let silhouettes = (0..f.depth.len())
            .filter(|&i| f.hit(i) != cpu.hit(i))
            .count();
        assert!(
            silhouettes as f64 <= 0.01 * f.depth.len() as f64,
            "{name}: {silhouettes}"
        );
        assert!(ao_difference(cpu, f) <= 0.005, "{name}");
    }
}

/// A zero gradient: f = -|y| (two opposite half-spaces) has a surface where the central
/// difference of ∇f is exactly 0, and the camera sits inside the solid. Nothing is non-finite.
#[test]
fn zero_gradient() {
    let text = "[camera]\nposition = [0.0, 0.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[image]\nwidth = 16\nheight = 12\n[[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n[[object]]\ntype = \"plane\"\nnormal = [0.0, -1.0, 0.0]\n";
    let mut scene = sdf_vao::scene::parse("zero.toml", text).unwrap();
    for method in [
        AoMethod::Volumetric,
        AoMethod::Containment,
        AoMethod::Raytraced,
    ] {
        scene.ao.method = method;
        for (name, f) in render_all(&scene) {
            assert_finite(&name, &f);
        }
    }
    let p = params(&scene, AoMethod::Volumetric);
    cpu_and_gpus(&scene, &p, &[point(&scene, DVec3::ZERO, DVec3::Y)]);
}

/// Smooth operations keep the 1-Lipschitz bound that sphere tracing and the exact reference's
/// root bracketing rely on: on random pairs of points in the smooth scenes, |Δf| ≤ |Δp|.
#[test]
fn smooth_operations_stay_lipschitz() {
    let mut rng = sdf_vao::numeric::SplitMix64(11);
    for name in ["csg.toml", "showcase.toml"] {
        let scene = shipped(name);
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |p: DVec3| program.distance(p);
        for _ in 0..20000 {
            let a = DVec3::new(
                rng.next_f64() * 6.0 - 3.0,
                rng.next_f64() * 3.0,
                rng.next_f64() * 6.0 - 3.0,
            );
            let d = DVec3::new(
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
            ) * 0.02;
            let slope = (f(a + d) - f(a)).abs() / d.length();
            assert!(slope <= 1.0 + 1e-9, "{name}: slope {slope} at {a}");
        }
    }
}

/// Scaling a whole scene with R leaves AO unchanged: every step and epsilon scales with L or R.
#[test]
fn scale_invariance() {
    let mut base = shipped("sphere_on_plane.toml");
    base.image = ImageSize::new(64, 48).unwrap();
    let home = render_all(&base);
    for s in [1e-3, 1e3] {
        let scaled = render_all(&base.scaled(s));
        for ((name, a), (_, b)) in home.iter().zip(&scaled) {
            let frac = ao_difference(a, b);
            assert!(
                frac <= 0.005,
                "{name} scaled by {s}: {frac} of the pixels off"
            );
        }
    }
}

/// The exponential membership has no cut-off: with τ = 1e-3 its rays run to ln(1e6)/τ, and its
/// containment radii reach thousands of R. An open plane still gives 1, through the probe and
/// in full renders of sizes that are not multiples of llvmpipe's 4×4 blocks. (Before the
/// out-of-target lanes returned early, both gave 0.5 here on llvmpipe: see docs/numerics.md.)
#[test]
fn exponential_membership_extremes() {
    for tau in [1e-3, 1e3] {
        let mut scene = common::scene(common::FLOOR, 1.0);
        scene.image = ImageSize::new(13, 7).unwrap();
        scene.ao.membership = Membership::Exponential { tau };
        // The sets as they are: the per-pixel pattern's shift puts a ray as near the horizon as
        // it likes, where 512 steps do not reach τ = 1e-3's cut-off (docs/numerics.md).
        scene.ao.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
        for method in [AoMethod::Containment, AoMethod::Raytraced] {
            scene.ao.method = method;
            for (name, f) in render_all(&scene) {
                assert_finite(&name, &f);
                let worst = f.ao.iter().map(|v| (v - 1.0).abs()).fold(0.0f32, f32::max);
                assert!(worst <= 1e-6, "{name} τ = {tau} {method:?}: {worst}");
            }
        }
        let xs = [point(&scene, DVec3::new(0.4, 0.0, -0.2), DVec3::Y)];
        for method in [AoMethod::Containment, AoMethod::Raytraced] {
            let v = cpu_and_gpus(&scene, &params(&scene, method), &xs);
            assert!((v[0] - 1.0).abs() <= 1e-6, "τ = {tau} {method:?}: {v:?}");
        }
    }
}

/// 1×1, 16384×1 and 1×64 render on every backend, finite and in agreement with the CPU, for
/// the ray-traced reference too (its long loops met llvmpipe's loop budget on partly covered
/// blocks, docs/numerics.md).
#[test]
fn image_size_extremes() {
    let mut scene = shipped("sphere_on_plane.toml");
    for method in [AoMethod::Volumetric, AoMethod::Raytraced] {
        scene.ao.method = method;
        scene.ao.rays = 64;
        for (w, h) in [(1, 1), (16384, 1), (1, 64)] {
            scene.image = ImageSize::new(w, h).unwrap();
            let frames = render_all(&scene);
            for (name, f) in &frames {
                assert_eq!(f.ao.len(), (w * h) as usize);
                assert_finite(name, f);
                let frac = ao_difference(&frames[0].1, f);
                assert!(frac <= 0.005, "{name} {w}x{h} {method:?}: {frac}");
            }
        }
    }
}

/// The dual-number ∂f/∂z is the derivative the differences approximate: on every shipped
/// scene, at points around its objects, it matches an f64 central difference of the same
/// distance function wherever f is smooth there. Kinks (where the difference straddles a
/// min/max switch) are found by comparing the two one-sided differences and skipped.
#[test]
fn dual_derivative_matches_differences_on_every_scene() {
    use sdf_vao::numeric::SplitMix64;
    let mut checked = 0;
    for (name, scene) in common::shipped_scenes() {
        let mut rng = SplitMix64(7);
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |p: DVec3| program.distance(p);
        for _ in 0..400 {
            let p = DVec3::new(
                rng.next_f64() * 6.0 - 3.0,
                rng.next_f64() * 3.0,
                rng.next_f64() * 6.0 - 3.0,
            );
            let a = DVec3::new(
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
                rng.next_f64() - 0.5,
            )
            .normalize();
            let h = 1e-5;
            let (back, fwd) = ((f(p) - f(p - a * h)) / h, (f(p + a * h) - f(p)) / h);
            // A kink or a strongly curved spot within h: no derivative to compare with.
            if (back - fwd).abs() > 1e-3 {
                continue;
            }
            let (v, d) = program.value_and_slope(p.as_vec3(), a.as_vec3());
            // f32 evaluation of a distance up to ~10 units: value to 1e-5, slope (|∇f| ≤ 1)
            // to 1e-3, the one-sided differences' spread.
            assert!(
                (v as f64 - f(p)).abs() < 1e-5 * f(p).abs().max(1.0),
                "{name} {p}"
            );
            assert!(
                (d as f64 - 0.5 * (back + fwd)).abs() < 1e-3,
                "{name} at {p} along {a}: {d} vs {back}/{fwd}"
            );
            checked += 1;
        }
    }
    assert!(checked > 2000, "{checked}");
}
