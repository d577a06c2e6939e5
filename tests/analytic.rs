//! Known-answer tests: the exact values of `../shared/notes/vao-math.md` ("Exact values for
//! tests") against every estimator, and what the estimators should and should not get right.

mod common;

use common::*;
use glam::{DVec3, Vec3};
use sdf_vao::contract::samples::rotation_table;
use sdf_vao::contract::{AoMethod, AoParams, Axis, Membership, Normalization};
use sdf_vao::cpu::{PipeSet, ao_volumetric};

/// The scene with the paper's estimator: Eq. 6 (the notes' exact values), one Taylor step a
/// pipe, the central difference.
fn paper(mut scene: sdf_vao::scene::Scene) -> sdf_vao::scene::Scene {
    scene.ao.free_length = sdf_vao::contract::FreeLength::Volume;
    scene.ao.pipe_model = sdf_vao::contract::PipeModel::Taylor;
    scene.ao.derivative = sdf_vao::contract::Derivative::Central;
    scene
}

/// `exact` against the closed forms: the notes checked those by Monte Carlo to ±0.002, and the
/// 64×64 polar chord grid lands within 0.0007 of them on these cases (measured), so 0.002 is
/// the notes' own accuracy.
const EXACT_TOLERANCE: f64 = 0.002;

#[test]
fn exact_matches_the_ball_lens_volume() {
    // (R, rho, s); the first is the notes' example, V = 0.4365.
    let cases = [
        (1.0, 0.5, 0.3),
        (1.0, 1.0, 0.8),
        (2.0, 0.5, 0.6),
        (1.0, 0.25, 0.2),
    ];
    assert!(
        (ball_exact(1.0, 0.5, 0.3) - 0.4365).abs() < 5e-5,
        "closed form as in the notes"
    );
    for (radius, rho, s) in cases {
        let scene = paper(ball_on_floor(rho, radius));
        let v = ao(
            &scene,
            AoMethod::Exact,
            DVec3::new(s, 0.0, 0.0),
            DVec3::Y,
            8,
        );
        let want = ball_exact(radius, rho, s);
        assert!(
            (v - want).abs() <= EXACT_TOLERANCE,
            "R={radius} rho={rho} s={s}: {v} vs {want}"
        );
    }
}

#[test]
fn exact_matches_the_cavity() {
    // (R, rho): r <= rho gives 1, beyond it (rho / r)^3.
    for (radius, rho) in [(1.5, 1.0), (2.5, 1.0), (4.0, 1.0), (3.0, 0.5)] {
        let scene = paper(cavity(rho, radius));
        let v = ao(
            &scene,
            AoMethod::Exact,
            DVec3::new(0.0, -rho, 0.0),
            DVec3::Y,
            8,
        );
        let want = cavity_exact(radius, rho);
        assert!(
            (v - want).abs() <= EXACT_TOLERANCE,
            "R={radius} rho={rho}: {v} vs {want}"
        );
    }
}

#[test]
fn exact_matches_the_wedge() {
    assert!(
        (wedge_exact(1.0, 0.25) - 0.8438).abs() < 5e-5,
        "closed form as in the notes"
    );
    for (radius, s) in [(1.0, 0.25), (1.0, 0.1), (1.0, 0.4), (2.0, 0.5)] {
        let scene = paper(wedge(radius));
        let v = ao(
            &scene,
            AoMethod::Exact,
            DVec3::new(s, 0.0, 0.0),
            DVec3::Y,
            8,
        );
        let want = wedge_exact(radius, s);
        assert!(
            (v - want).abs() <= EXACT_TOLERANCE,
            "R={radius} s={s}: {v} vs {want}"
        );
    }
}

/// An open plane gives 1 for every method but the analytic normalisation, at several R and a
/// tilted plane too. 1e-6 is the bound; the methods compute sums of equal terms, so
/// only rounding remains.
#[test]
fn plane_gives_one() {
    let tilted = "[[object]]\ntype = \"plane\"\nnormal = [0.3, 1.0, -0.2]\noffset = 0.4\n";
    for objects in [FLOOR, tilted] {
        for radius in [0.05, 1.0, 7.0] {
            let scene = scene(objects, radius);
            let sdf_vao::scene::Shape::Plane { normal, offset } = scene.objects[0].shape else {
                unreachable!("the scene is one plane")
            };
            let normal = normal.get();
            let x = normal * offset + normal.any_orthonormal_vector() * 0.7;
            for method in [
                AoMethod::Volumetric,
                AoMethod::Containment,
                AoMethod::Raytraced,
                AoMethod::Exact,
                AoMethod::NormalMarch,
            ] {
                for axis in [Axis::Normal, Axis::View] {
                    let v = ao_with(&scene, method, x, normal, 32, Normalization::Wis, axis);
                    assert!(
                        (v - 1.0).abs() <= 1e-6,
                        "{method:?} {axis:?} R={radius}: {v}"
                    );
                }
            }
        }
    }
}

/// Every membership of the containment test and the ray-traced reference gives 1 on a plane.
#[test]
fn plane_gives_one_for_every_membership() {
    for membership in [
        Membership::Step,
        Membership::Linear,
        Membership::Sqrt,
        Membership::Cubic,
        Membership::Exponential { tau: 3.0 },
    ] {
        let mut scene = scene(FLOOR, 1.0);
        scene.ao.membership = membership;
        for method in [AoMethod::Containment, AoMethod::Raytraced] {
            let v = ao(&scene, method, DVec3::new(0.2, 0.0, -0.4), DVec3::Y, 16);
            assert!((v - 1.0).abs() <= 1e-6, "{method:?} {membership:?}: {v}");
        }
    }
}

/// The analytic normalisation (Eq. 8) is 1 only in expectation: on a plane each pipe adds
/// (3/2)√(1 - ρ²), of mean 1 and standard deviation σ = (3/2)·√(1/2 - 4/9) = 0.354. A sum of n
/// such terms lies within 3σ/√n of 1 for any sample set that is no worse than random.
#[test]
fn plane_analytic_normalisation_within_sampling_error() {
    let sigma = 1.5 * (0.5f64 - 4.0 / 9.0).sqrt();
    let scene = scene(FLOOR, 1.0);
    for n in [1, 4, 8, 32, 128, 1024] {
        let v = ao_with(
            &scene,
            AoMethod::Volumetric,
            DVec3::ZERO,
            DVec3::Y,
            n,
            Normalization::Analytic,
            Axis::Normal,
        );
        let bound = 3.0 * sigma / (n as f64).sqrt();
        // V is clamped to [0, 1], so only a shortfall can show.
        assert!(v <= 1.0 && 1.0 - v <= bound, "n={n}: {v} (bound {bound})");
    }
}

/// Error of the pipe estimator on the wedge, averaged over the 16 interleaving rotations and 7
/// distances from the wall.
fn wedge_mean_error(n: u32) -> (f64, f64) {
    let scene = wedge(1.0);
    let program = sdf_vao::sdf::Program::new(&scene.objects);
    let f = |p: Vec3| program.distance(p);
    let mut settings = scene.ao.clone();
    settings.samples = sdf_vao::scene::SampleCount::new(n).expect("test sample count in range");
    let params = AoParams::new(&settings);
    let (mut sum, mut worst, mut count) = (0.0, 0.0f64, 0);
    for s in [0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4] {
        for rotation in rotation_table() {
            let pipes = PipeSet::new(&params, &params.samples.disk, rotation);
            let x = Vec3::new(s as f32, 0.0, 0.0);
            let v = ao_volumetric(&f, x, Vec3::Y, Vec3::Y, 1.0, &pipes) as f64;
            let e = (v - wedge_exact(1.0, s)).abs();
            sum += e;
            worst = worst.max(e);
            count += 1;
        }
    }
    (sum / count as f64, worst)
}

/// On the wedge the linear model is exact, so only disk sampling errs. At n = 32 with the
/// probe's orientation (no rotation) the three distances are within 0.03 (the bound;
/// measured 0.002–0.006); averaged over every rotation and 7 distances the mean error is
/// within 0.03 too (measured 0.019), and it falls as n grows (measured 0.048, 0.025, 0.019,
/// 0.013, 0.010 for n = 8…128).
#[test]
fn volumetric_on_wedge_converges() {
    let scene = wedge(1.0);
    for s in [0.1, 0.25, 0.4] {
        let v = ao(
            &scene,
            AoMethod::Volumetric,
            DVec3::new(s, 0.0, 0.0),
            DVec3::Y,
            32,
        );
        assert!((v - wedge_exact(1.0, s)).abs() <= 0.03, "s={s}: {v}");
    }
    let errors: Vec<f64> = [8, 16, 32, 64, 128]
        .iter()
        .map(|&n| wedge_mean_error(n).0)
        .collect();
    assert!(errors[2] <= 0.03, "mean error at n=32: {errors:?}");
    for pair in errors.windows(2) {
        assert!(
            pair[1] < pair[0],
            "error must shrink as n grows: {errors:?}"
        );
    }
}

/// On a curved occluder the one-step Taylor crossing is biased, and more samples do not remove
/// it (notes: "What the estimators should and should not get right"). With a dense 60×60 disk
/// grid the notes measured 0.316 (exact 0.4365) and 0.487 (exact 0.512); we reproduce both to
/// 0.002 (measured 0.3155 and 0.4873). The bias is held at its measured size, from below and
/// above, so that a change to the estimator that moves it is seen.
#[test]
fn volumetric_bias_on_the_ball_is_the_methods_own() {
    for (rho, s, dense_want, bias_lo, bias_hi) in [
        // (rho, s, notes' dense value, bias bounds around the measured 0.121 and 0.025)
        (0.5, 0.3, 0.316, 0.11, 0.13),
        (1.0, 0.8, 0.487, 0.015, 0.035),
    ] {
        let scene = paper(ball_on_floor(rho, 1.0));
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |p: Vec3| program.distance(p);
        let disk = dense_disk(60);
        let params = AoParams::new(&scene.ao);
        let pipes = PipeSet::new(&params, &disk, [1.0, 0.0]);
        let x = Vec3::new(s as f32, 0.0, 0.0);
        let dense = ao_volumetric(&f, x, Vec3::Y, Vec3::Y, 1.0, &pipes) as f64;
        assert!(
            (dense - dense_want).abs() <= 0.002,
            "rho={rho}: dense {dense}"
        );
        let bias = ball_exact(1.0, rho, s) - dense;
        assert!(
            (bias_lo..=bias_hi).contains(&bias),
            "rho={rho}: bias {bias}"
        );
        // n = 32 Poisson-disk points stay near the dense value: within the spread the wedge
        // test measured for sampling at n = 32 (worst 0.063 over rotations and distances).
        let v32 = ao(
            &scene,
            AoMethod::Volumetric,
            DVec3::new(s, 0.0, 0.0),
            DVec3::Y,
            32,
        );
        assert!(
            (v32 - dense).abs() <= 0.063,
            "rho={rho}: n=32 {v32} vs dense {dense}"
        );
    }
}

/// The containment test under the single-crossing assumption estimates the ray-traced
/// obscurance with the same membership. On the wedge (planar, single crossing) the two agree
/// to within the containment test's own standard deviation √(O(1-O)/n) ≤ 1/(2√n), times 3.
#[test]
fn containment_estimates_raytraced_on_the_wedge() {
    for membership in [Membership::Step, Membership::Linear, Membership::Cubic] {
        let mut scene = wedge(1.0);
        scene.ao.membership = membership;
        let x = DVec3::new(0.2, 0.0, 0.0);
        let n = 256;
        let c = ao(&scene, AoMethod::Containment, x, DVec3::Y, n);
        let r = ao(&scene, AoMethod::Raytraced, x, DVec3::Y, n);
        assert!(
            (c - r).abs() <= 3.0 / (2.0 * (n as f64).sqrt()),
            "{membership:?}: {c} vs {r}"
        );
    }
}

/// Every estimator stays in [0, 1] at points around a busy scene.
#[test]
fn ao_in_unit_interval() {
    let scene = ball_on_floor(0.5, 1.5);
    for method in AoMethod::POINTWISE {
        for s in [0.0, 0.05, 0.3, 1.0] {
            let v = ao(&scene, method, DVec3::new(s, 0.0, 0.1), DVec3::Y, 8);
            assert!((0.0..=1.0).contains(&v), "{method:?} at {s}: {v}");
        }
    }
}

/// What Newton refinement of z* does to the lens bias, measured with the dense 60×60 grid and
/// held as measured (notes: "measure how Newton refinement of z* changes it"). Refinement
/// starts only where |∂f/∂z| ≥ NEWTON_MIN_SLOPE at the pipe's centre. With the normal axis
/// every pipe centre near the ρ = 0.5 ball sits at the height of its centre, where the slope is
/// flat, so nothing is refined: 0.3155 for every k (exact 0.4365). On ρ = 1 refinement moves
/// away from the exact 0.512 (0.4873 → 0.4364, 0.4459, 0.4339 for k = 1, 2, 4) and on ρ = 0.25
/// it is mixed (0.8189 → 0.7856, 0.8261, 0.8432; exact 0.886). The bias comes from the one-
/// crossing model and from deciding the free side by the slope at the pipe's centre, not from
/// the accuracy of z*.
#[test]
fn newton_refinement_changes_the_lens_bias() {
    use sdf_vao::contract::Derivative;
    let run = |rho: f64, s: f64, derivative: Derivative, k: u32| {
        let scene = paper(ball_on_floor(rho, 1.0));
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |p: Vec3| program.distance(p);
        let disk = dense_disk(60);
        let mut settings = scene.ao.clone();
        settings.derivative = derivative;
        settings.newton_steps = k;
        let params = AoParams::new(&settings);
        let pipes = PipeSet::new(&params, &disk, [1.0, 0.0]);
        ao_volumetric(
            &f,
            Vec3::new(s as f32, 0.0, 0.0),
            Vec3::Y,
            Vec3::Y,
            1.0,
            &pipes,
        ) as f64
    };
    // 0.005 either side of the measured values: they depend on f32 rounding of the slopes.
    let cases = [
        (0.5, 0.3, Derivative::Central, 4, 0.3155),
        (0.5, 0.3, Derivative::Forward, 4, 0.3151),
        (1.0, 0.8, Derivative::Central, 1, 0.4364),
        (1.0, 0.8, Derivative::Central, 4, 0.4339),
        (0.25, 0.2, Derivative::Central, 1, 0.7856),
        (0.25, 0.2, Derivative::Central, 4, 0.8432),
    ];
    for (rho, s, derivative, k, want) in cases {
        let v = run(rho, s, derivative, k);
        assert!(
            (v - want).abs() <= 0.005,
            "rho={rho} {derivative:?} k={k}: {v} (measured {want})"
        );
    }
}

/// The screen-space baselines on an open plane seen straight down, where every pixel stores
/// the same depth. Crytek's kernel (a Fibonacci sphere) is symmetric about the pixel's view
/// ray, so half of it lies behind the plane, and by less than R: V = 0.5, the darkening of
/// open surfaces the paper calls unrealistic. Off the image centre the view ray tilts against
/// the plane's normal, and a kernel point near the plane can cross it: one point of 32 either
/// way is the bound (measured: 1/128 after the 4×4 blur). Crytek as Mittring defined it: the
/// 4×4 tile's rotations and its blur. The z-buffer VAO's tangent sphere lies wholly in front of
/// the stored depth: V = 1 to rounding.
#[test]
fn screen_space_baselines_on_a_plane_seen_head_on() {
    let text = "[camera]\nposition = [0.0, 6.0, 0.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\n\
                [image]\nwidth = 48\nheight = 36\n[ao]\nradius = 1.0\nsamples = 32\n\
                decorrelation = \"tile4\"\ndenoise = \"box4\"\n\
                [[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n";
    let mut scene = sdf_vao::scene::parse("head-on.toml", text).unwrap();
    for (method, expected, bound) in [
        (AoMethod::Crytek, 0.5, 1.0 / 32.0),
        // f32 rounding of the pipes' depths at 6 units: a few ulps.
        (AoMethod::ZBuffer, 1.0, 1e-5),
    ] {
        scene.ao.method = method;
        let frame = sdf_vao::cpu::render(&scene, &|_| {});
        assert!(
            frame.depth.iter().all(|d| d.is_finite()),
            "the plane fills the view"
        );
        // Kernel points that project off screen find no occluder: keep R (7.2 pixels here)
        // plus the blur's 2 pixels away from the edges.
        let mut worst = 0.0f32;
        for y in 10..26 {
            for x in 10..38 {
                worst = worst.max((frame.ao[y * 48 + x] - expected).abs());
            }
        }
        assert!(worst <= bound, "{method:?}: {worst}");
        assert_eq!(
            frame.sdf_evals,
            Some(0),
            "{method:?} reads only the depth buffer"
        );
    }
}

/// The z-buffer VAO sees occlusion by what the camera sees: on the ball-on-floor scene it
/// darkens like the implicit estimator, a little more, since everything behind the visible
/// surface counts as solid.
#[test]
fn zbuffer_vao_darkens_the_contact_like_the_implicit_estimator() {
    let mut scene = common::shipped("sphere_on_plane.toml");
    scene.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
    let mean = |method| {
        let mut s = scene.clone();
        s.ao.method = method;
        s.ao.denoise = Some(sdf_vao::contract::Denoise::None);
        let f = sdf_vao::cpu::render(&s, &|_| {});
        let hits: Vec<f32> = (0..f.ao.len())
            .filter(|&i| f.hit(i))
            .map(|i| f.ao[i])
            .collect();
        hits.iter().sum::<f32>() / hits.len() as f32
    };
    let (implicit, zbuffer) = (mean(AoMethod::Volumetric), mean(AoMethod::ZBuffer));
    // Both below 1 (there is occlusion) and within 0.05 of each other: measured 0.968 and
    // 0.942, the z-buffer darker where it counts the hidden space behind the ball as solid.
    assert!(implicit < 0.99 && zbuffer < 0.99, "{implicit} {zbuffer}");
    assert!((implicit - zbuffer).abs() < 0.05, "{implicit} {zbuffer}");
}
