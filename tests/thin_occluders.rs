//! Thin and floating occluders, where a pipe crosses the surface more than once: the known
//! answers of docs/thin-occluders.md for both definitions of a pipe's free length, `exact` and
//! `raytraced` against them, and every pipe model held to its definition.

mod common;

use common::columns::{self, Occluder};
use common::*;
use glam::DVec3;
use sdf_vao::contract::{AoMethod, FreeLength};
use sdf_vao::scene::Scene;

/// One analytic case: occluders over the floor y = 0, shaded at the origin with N = +y.
struct Case {
    name: &'static str,
    occluders: Vec<Occluder>,
    radius: f64,
}

fn ball(center: [f64; 3], radius: f64) -> Occluder {
    Occluder::Ball { center, radius }
}

/// The analytic cases of the issue: resting balls (the lens), floating balls wholly and partly
/// inside S, thin slabs with S's centre inside and outside them, the wedge, a room corner and
/// the open plane.
fn cases() -> Vec<Case> {
    let case = |name, occluders, radius| Case {
        name,
        occluders,
        radius,
    };
    vec![
        case(
            "resting ball ρ=0.5 s=0.3",
            vec![ball([-0.3, 0.5, 0.0], 0.5)],
            1.0,
        ),
        case(
            "resting ball ρ=1 s=0.8",
            vec![ball([-0.8, 1.0, 0.0], 1.0)],
            1.0,
        ),
        case(
            "resting ball ρ=0.25 s=0.2",
            vec![ball([-0.2, 0.25, 0.0], 0.25)],
            1.0,
        ),
        case(
            "floating ball inside S",
            vec![ball([0.0, 0.55, 0.0], 0.15)],
            1.0,
        ),
        case(
            "floating ball partly in S",
            vec![ball([0.0, 0.85, 0.0], 0.3)],
            1.0,
        ),
        case(
            "floating ball off axis",
            vec![ball([0.2, 0.6, 0.1], 0.2)],
            1.0,
        ),
        case(
            "slab round S's centre",
            vec![Occluder::Slab {
                bottom: 0.45,
                top: 0.55,
            }],
            1.0,
        ),
        case(
            "slab above S's centre",
            vec![Occluder::Slab {
                bottom: 0.7,
                top: 0.8,
            }],
            1.0,
        ),
        case(
            "slab below S's centre, R=1.5",
            vec![Occluder::Slab {
                bottom: 0.45,
                top: 0.55,
            }],
            1.5,
        ),
        case(
            "wedge s=0.25",
            vec![Occluder::Wall { axis: 0, at: -0.25 }],
            1.0,
        ),
        case(
            "room corner",
            vec![
                Occluder::Wall { axis: 0, at: -0.2 },
                Occluder::Wall { axis: 2, at: -0.3 },
            ],
            1.0,
        ),
        case("open plane", vec![], 1.0),
    ]
}

/// The thin cases of issue 31 at R = 1.2 (S: y in [0, 1.2] about (0, 0.6, 0)), where a pipe
/// crosses more than two surfaces or runs beside a thin one: three stacked slats 2 cm thick (six
/// crossings on a central pipe), a sheet 4 mm thick (a third of 1% of R), a hollow ball with a
/// 3 cm wall wholly inside S (four crossings), a floating vertical fin beside the point (its
/// sides parallel to the pipes), a 1 cm plate tilted 45°, a 2 cm dome over the point, and a ball
/// 1 cm above the floor.
fn thin_cases() -> Vec<Case> {
    let board = |y: f64| Occluder::Box {
        center: [0.0, y, 0.0],
        half: [0.3, 0.01, 0.4],
        tilt: 0.0,
    };
    let case = |name, occluders| Case {
        name,
        occluders,
        radius: 1.2,
    };
    vec![
        case("three slats", vec![board(0.36), board(0.6), board(0.84)]),
        case(
            "sheet 4 mm",
            vec![Occluder::Slab {
                bottom: 0.62,
                top: 0.624,
            }],
        ),
        case(
            "hollow ball in S",
            vec![Occluder::Shell {
                center: [0.05, 0.62, 0.0],
                inner: 0.22,
                outer: 0.25,
            }],
        ),
        case(
            "fin beside the point",
            vec![Occluder::Box {
                center: [0.16, 0.6, 0.0],
                half: [0.01, 0.35, 0.3],
                tilt: 0.0,
            }],
        ),
        case(
            "plate tilted 45°",
            vec![Occluder::Box {
                center: [0.1, 0.65, 0.0],
                half: [0.4, 0.005, 0.4],
                tilt: 45.0,
            }],
        ),
        case(
            "dome over the point",
            vec![Occluder::Shell {
                center: [0.0, 0.0, 0.0],
                inner: 0.89,
                outer: 0.91,
            }],
        ),
        case(
            "ball 1 cm over the floor",
            vec![ball([0.3, 0.21, 0.0], 0.2)],
        ),
    ]
}

impl Case {
    /// The case in the scene language, the shaded point moved to the origin.
    fn scene(&self) -> Scene {
        let mut objects = String::from(FLOOR);
        for o in &self.occluders {
            objects.push_str(&match *o {
                Occluder::Ball { center: c, radius } => format!(
                    "[[object]]\ntype = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {radius}\n",
                    c[0], c[1], c[2]
                ),
                Occluder::Slab { bottom, top } => format!(
                    "[[object]]\ntype = \"box\"\ncenter = [0.0, {}, 0.0]\nhalf_extents = [50.0, {}, 50.0]\n",
                    0.5 * (bottom + top),
                    0.5 * (top - bottom)
                ),
                Occluder::Box { center: c, half, tilt } => format!(
                    "[[object]]\ntype = \"box\"\ntranslate = [{}, {}, {}]\nrotate = [0.0, 0.0, {tilt}]\nhalf_extents = [{}, {}, {}]\n",
                    c[0], c[1], c[2], half[0], half[1], half[2]
                ),
                Occluder::Shell {
                    center: c,
                    inner,
                    outer,
                } => format!(
                    "[[object]]\ntype = \"sphere\"\ncenter = [{}, {}, {}]\nradius = {}\nshell = {}\n",
                    c[0],
                    c[1],
                    c[2],
                    0.5 * (inner + outer),
                    0.5 * (outer - inner)
                ),
                Occluder::Wall { axis, at } => {
                    let mut n = [0.0; 3];
                    n[axis] = 1.0;
                    format!(
                        "[[object]]\ntype = \"plane\"\nnormal = [{}, {}, {}]\noffset = {at}\n",
                        n[0], n[1], n[2]
                    )
                }
            });
        }
        scene(&objects, self.radius)
    }

    /// (volume, first hit), by the column integral.
    fn known(&self) -> (f64, f64) {
        columns::known_answers(&self.occluders, self.radius, 600)
    }
}

/// The floor under an unbounded slab solid for y in [a, b], with AO radius R.
fn slab_scene(a: f64, b: f64, radius: f64) -> Scene {
    Case {
        name: "slab",
        occluders: vec![Occluder::Slab { bottom: a, top: b }],
        radius,
    }
    .scene()
}

/// The column integral against the closed forms it must reproduce: the lens (notes), the caps
/// of a slab, the cubic obscurance under it, and a floating ball's hidden columns. The
/// integral's error with 1000² columns is below 2e-4 on all of them (measured: at most 6e-5).
#[test]
fn column_integral_reproduces_the_closed_forms() {
    let tol = 2e-4;
    let close = |what: &str, got: f64, want: f64| {
        assert!(
            (got - want).abs() <= tol,
            "{what}: {got} vs closed form {want}"
        )
    };
    // Lens: a resting ball (notes' example, V = 0.4365) and floating balls.
    let (v, _) = columns::known_answers(&[ball([-0.3, 0.5, 0.0], 0.5)], 1.0, 1000);
    close("resting ball", v, ball_exact(1.0, 0.5, 0.3));
    for (rho, c) in [(0.15, 0.55), (0.3, 0.85), (0.3, 1.05)] {
        let (v, f) = columns::known_answers(&[ball([0.0, c, 0.0], rho)], 1.0, 1000);
        close(
            "floating ball, volume",
            v,
            1.0 - lens_volume(0.5, rho, c - 0.5) / columns::ball_volume(0.5),
        );
        close(
            "floating ball, first hit",
            f,
            columns::floating_ball_first_hit(1.0, rho, c),
        );
    }
    for (a, b, radius) in [(0.5, 0.6, 1.0), (0.7, 0.8, 1.0), (1.1, 1.2, 2.0)] {
        let (v, f) = columns::known_answers(&[Occluder::Slab { bottom: a, top: b }], radius, 1000);
        close("slab, volume", v, columns::slab_volume(radius, a, b));
        close("slab, first hit", f, columns::slab_first_hit(radius, a));
        // The first hit under a slab is the cubic obscurance, in closed form both.
        close(
            "slab, obscurance",
            columns::slab_obscurance_cubic(radius, a),
            f,
        );
    }
    let (v, _) = columns::known_answers(&[Occluder::Wall { axis: 0, at: -0.25 }], 1.0, 1000);
    close("wedge", v, wedge_exact(1.0, 0.25));
}

/// `exact` (f64, 64×64 chords) for each definition against the column integral, on every case,
/// to the chord grid's own accuracy.
#[test]
fn exact_matches_the_known_answers_for_both_definitions() {
    let mut report = String::new();
    let mut worst = [0.0f64; 2];
    for case in cases() {
        let (volume, first_hit) = case.known();
        for (k, (definition, want)) in [
            (FreeLength::Volume, volume),
            (FreeLength::FirstHit, first_hit),
        ]
        .into_iter()
        .enumerate()
        {
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let v = ao(&scene, AoMethod::Exact, DVec3::ZERO, DVec3::Y, 8);
            worst[k] = worst[k].max((v - want).abs());
            report.push_str(&format!(
                "{} {definition:?}: exact {v:.5}, known {want:.5}\n",
                case.name
            ));
        }
    }
    // Volume: the notes' accuracy, 0.002 (measured here: at most 4e-4). First hit: the hidden
    // length jumps at an occluder's silhouette, so the grid errs by O(1/64) more: measured at
    // most 0.0025 (the floating ball inside S), held at 0.003.
    assert!(
        worst[0] <= 0.002 && worst[1] <= 0.003,
        "worst {worst:?}\n{report}"
    );
}

/// Under a horizontal slab whose lower face is at or above S's centre (so that every chord
/// starts below it) the first-hit volume is ray-traced obscurance with the cubic membership,
/// exactly (the closed forms agree, above). `raytraced` with its 256 rays lands
/// within 0.003 of it (measured: at most 0.0011), and the first-hit `exact` within 0.002.
#[test]
fn first_hit_equals_raytraced_obscurance_under_a_slab() {
    for (a, b, radius) in [
        (0.5, 0.6, 1.0),
        (0.7, 0.8, 1.0),
        (1.1, 1.2, 2.0),
        (0.6, 0.9, 1.0),
    ] {
        let mut scene = slab_scene(a, b, radius);
        scene.ao.free_length = FreeLength::FirstHit;
        let want = columns::slab_first_hit(radius, a);
        let traced = ao(&scene, AoMethod::Raytraced, DVec3::ZERO, DVec3::Y, 8);
        let exact = ao(&scene, AoMethod::Exact, DVec3::ZERO, DVec3::Y, 8);
        assert!(
            (traced - want).abs() <= 0.003,
            "a={a} R={radius}: raytraced {traced} vs {want}"
        );
        assert!(
            (exact - want).abs() <= 0.002,
            "a={a} R={radius}: first-hit exact {exact} vs {want}"
        );
    }
}

/// The volumetric estimator with the scene's settings through a dense 60×60 grid of the disk:
/// its bias, without the sampling error of n points.
fn dense_volumetric(scene: &Scene) -> f64 {
    dense_volumetric_on(scene, 60).0
}

/// The volumetric estimator through a dense `side`×`side` grid of the disk, and its mean
/// evaluations a pipe.
fn dense_volumetric_on(scene: &Scene, side: usize) -> (f64, f64) {
    let params = sdf_vao::contract::AoParams::for_scene(scene);
    let program = sdf_vao::sdf::Program::new(&scene.objects);
    let occluders = sdf_vao::cpu::Occluders::split(&scene.objects, false);
    let fields = sdf_vao::cpu::Fields::new(&program, &occluders, None);
    let count = std::cell::Cell::new(0u64);
    let f = |p: glam::Vec3| {
        count.set(count.get() + 1);
        fields.implicit_f32(p, None)
    };
    let dual = |p: glam::Vec3, a: glam::Vec3| {
        count.set(count.get() + 1);
        fields.implicit_dual(p, a, None)
    };
    let disk = dense_disk(side);
    let mut pipes = sdf_vao::cpu::PipeSet::new(&params, &disk, [1.0, 0.0]);
    pipes.analytic = Some(&dual);
    let y = glam::Vec3::Y;
    let v = sdf_vao::cpu::ao_volumetric(
        &f,
        glam::Vec3::ZERO,
        y,
        y,
        scene.ao.radius.get() as f32,
        &pipes,
    ) as f64;
    (v, count.get() as f64 / disk.len() as f64)
}

/// The thin cases' known answers, the column integral, against `exact` (f64, 64×64 chords), an
/// independent check of both and of the cases' scenes (the box's turn, the shell's wall): within
/// 0.002 for both definitions (measured: at most 0.0010, the three slats' first hit).
#[test]
fn exact_matches_the_thin_cases_known_answers() {
    let mut failures = Vec::new();
    for case in thin_cases() {
        let (volume, first_hit) = case.known();
        for (definition, want) in [
            (FreeLength::Volume, volume),
            (FreeLength::FirstHit, first_hit),
        ] {
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let exact = ao(&scene, AoMethod::Exact, DVec3::ZERO, DVec3::Y, 8);
            if (exact - want).abs() > 0.002 {
                failures.push(format!(
                    "{definition:?} {}: exact {exact:.4}, known {want:.4}",
                    case.name
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Issue 31's fidelity target: the default pipes (refined, leaves tied to the scene's thinnest
/// feature) through a dense 120×120 disk, so that the sampling error is out, are within 0.02 of
/// each definition's own `exact` on every thin case and every earlier analytic case. Measured:
/// at most 0.0192 (the three slats' first hit, where the leaves beside the boards' edges see a
/// crossing the pipe passes by); the certified model at depth 2, the default before issue 29,
/// misses the slats by 0.087 and the fin by 0.081, at depth 3 the slats by 0.049.
#[test]
fn the_default_pipes_hold_every_thin_case_within_002() {
    let mut failures = Vec::new();
    for case in thin_cases().iter().chain(&cases()) {
        for definition in FreeLength::ALL {
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let exact = ao(&scene, AoMethod::Exact, DVec3::ZERO, DVec3::Y, 8);
            let (dense, _) = dense_volumetric_on(&scene, 120);
            if (dense - exact).abs() > 0.02 {
                failures.push(format!(
                    "{definition:?} {}: dense {dense:.4}, exact {exact:.4}",
                    case.name
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The refined model's leaf follows the scene's thinnest feature, four times it within R/16 to
/// R/8: the thin cases take the finest leaves, the big balls the coarsest.
#[test]
fn the_leaf_follows_the_thinnest_feature() {
    let half = |case: &Case| sdf_vao::contract::AoParams::for_scene(&case.scene()).pipe_leaf_half;
    let thin = thin_cases();
    let r = 1.2f32;
    // The 4 mm sheet and the 1 cm plate: 4 t is below R/16.
    for case in thin
        .iter()
        .filter(|c| c.name.starts_with("sheet") || c.name.starts_with("plate"))
    {
        assert_eq!(half(case), r / 32.0, "{}", case.name);
    }
    // The 2 cm slats: 4 t = 8 cm, between R/16 = 7.5 cm and R/8.
    assert!((half(&thin[0]) - 0.04).abs() < 1e-6, "{}", half(&thin[0]));
    // The ball 1 cm over the floor is 40 cm across, and a floor has no thickness: R/8.
    let ball = thin
        .iter()
        .find(|c| c.name.starts_with("ball"))
        .expect("the case is listed");
    assert_eq!(half(ball), r / 16.0);
}

/// Every pipe design's error through a dense 120×120 disk on the thin cases, against the
/// column integral, with its evaluations a pipe, and `exact` and `raytraced` (cubic, 256 rays)
/// against it: the table of issue 31's note.
/// `cargo test --release --test thin_occluders -- --ignored --nocapture thin_designs_table`.
#[test]
#[ignore = "a report, not a check"]
fn thin_designs_table() {
    use sdf_vao::contract::PipeModel;
    let designs = [
        (PipeModel::Taylor, 0),
        (PipeModel::Segments, 4),
        (PipeModel::Segments, 8),
        (PipeModel::March, 8),
        (PipeModel::March, 16),
        (PipeModel::March, 32),
        (PipeModel::Certified, 2),
        (PipeModel::Certified, 3),
        (PipeModel::Certified, 4),
        (PipeModel::Refined, 8),
        (PipeModel::Refined, 16),
        (PipeModel::Refined, 24),
        (PipeModel::Refined, 32),
    ];
    for definition in FreeLength::ALL {
        println!("\n{definition:?}, dense 120×120 disk: V − known [evaluations a pipe]\n");
        let names: Vec<String> = designs
            .iter()
            .map(|(m, k)| format!("{} {k}", m.name()))
            .collect();
        println!(
            "| case | known | exact − known | raytraced − known | {} |",
            names.join(" | ")
        );
        println!("| --- | --- | --- | --- |{}", " --- |".repeat(names.len()));
        for case in thin_cases().iter().chain(&cases()) {
            let (volume, first_hit) = case.known();
            let want = if definition == FreeLength::Volume {
                volume
            } else {
                first_hit
            };
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let exact = ao(&scene, AoMethod::Exact, DVec3::ZERO, DVec3::Y, 8);
            let traced = ao(&scene, AoMethod::Raytraced, DVec3::ZERO, DVec3::Y, 8);
            let mut row = format!(
                "| {} | {want:.4} | {:+.4} | {:+.4} |",
                case.name,
                exact - want,
                traced - want
            );
            for &(model, steps) in &designs {
                scene.ao.pipe_model = model;
                scene.ao.pipe_steps = Some(steps);
                let (v, evals) = dense_volumetric_on(&scene, 120);
                row.push_str(&format!(" {:+.4} [{evals:.2}] |", v - want));
            }
            println!("{row}");
        }
    }
}

/// Every pipe model's `probe` value (n = 32, normal axis, WIS, no rotation) on every case for
/// both definitions, with its error against the known answer and `raytraced`: the table of the
/// closing note. `cargo test --release --test thin_occluders -- --ignored --nocapture`.
#[test]
#[ignore = "a report, not a check"]
fn designs_table() {
    let designs = sdf_vao::sweep::MODELS;
    for definition in FreeLength::ALL {
        println!("\n{definition:?} at n = 32: V − known (V − raytraced); known, raytraced\n");
        let names: Vec<String> = designs
            .iter()
            .map(|(m, k)| {
                format!(
                    "{}{}",
                    m.name(),
                    k.map_or(String::new(), |k| format!(" {k}"))
                )
            })
            .collect();
        println!("| case | known | raytraced | {} |", names.join(" | "));
        println!("| --- | --- | --- |{}", " --- |".repeat(names.len()));
        let mut sums = vec![(0.0, 0.0); designs.len()];
        let all = cases();
        for case in &all {
            let (volume, first_hit) = case.known();
            let want = if definition == FreeLength::Volume {
                volume
            } else {
                first_hit
            };
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let traced = ao(&scene, AoMethod::Raytraced, DVec3::ZERO, DVec3::Y, 8);
            let mut row = format!("| {} | {want:.3} | {traced:.3} |", case.name);
            for (k, &(model, steps)) in designs.iter().enumerate() {
                scene.ao.pipe_model = model;
                scene.ao.pipe_steps = steps;
                let v = ao(&scene, AoMethod::Volumetric, DVec3::ZERO, DVec3::Y, 32);
                sums[k].0 += (v - want).abs();
                sums[k].1 += (v - traced).abs();
                row.push_str(&format!(" {:+.3} ({:+.3}) |", v - want, v - traced));
            }
            println!("{row}");
        }
        let n = all.len() as f64;
        let means: Vec<String> = sums
            .iter()
            .map(|(a, b)| format!("{:.3} ({:.3})", a / n, b / n))
            .collect();
        println!("| mean \\|error\\| | | | {} |", means.join(" | "));
    }
}

/// The volumetric estimator with the scene's settings at n = 32 (WIS, normal axis), averaged over
/// the 16 interleaving rotations of its sample set: its value with the sampling error of one
/// set of 32 points averaged out.
fn rotation_averaged(scene: &Scene) -> f64 {
    let mut settings = scene.ao.clone();
    settings.method = AoMethod::Volumetric;
    settings.samples = sdf_vao::scene::SampleCount::new(32).expect("in range");
    settings.axis = sdf_vao::contract::Axis::Normal;
    settings.decorrelation = Some(sdf_vao::contract::Decorrelation::Tile4);
    let params = sdf_vao::contract::AoParams::new(&settings);
    let y = glam::Vec3::Y;
    let view = (-scene.camera.position).normalize().as_vec3();
    let rotations = sdf_vao::contract::samples::rotation_table();
    rotations
        .iter()
        .map(|&rotation| {
            let jitter = sdf_vao::contract::Jitter {
                rotation,
                shift: [0.0, 0.0],
            };
            sdf_vao::cpu::ao_at(scene, &params, glam::Vec3::ZERO, y, view, jitter) as f64
        })
        .sum::<f64>()
        / rotations.len() as f64
}

/// The fidelity target: with either definition, at n = 32 and otherwise default
/// settings (the certified model at depth 3), `probe`'s volumetric (WIS, normal axis, no
/// rotation) is within 0.03 of that definition's known answer, on every case but three, where
/// 32 points miss it by their sampling error, not by the model's: the room corner (measured
/// −0.033, both definitions), the first hit under the slab below S's centre at R = 1.5
/// (−0.070: the chords beyond 0.96 of S's radius start above the slab and are open, and the 32
/// Lloyd-relaxed points, which keep half a cell from the disk's edge, under-sample that ring,
/// whatever their rotation), and the first hit beside the small resting ball (+0.058, where
/// the dense disk is −0.002 and the 16 rotations +0.019). On every case the model's own error
/// is within 0.03 through a dense 60×60 disk (at depth 2 it measured at most 0.0300, the first
/// hit under the floating ball inside S, a curved occluder that the leaves see by their Taylor
/// steps), and, but for the slab's radial case, averaged over the 16 rotations of the 32
/// points. Today's paper estimator is off by up to 0.85 here (`designs_table`).
#[test]
fn the_default_pipes_hold_each_definition_within_003() {
    let sampling_limited = [
        "room corner",
        "slab below S's centre, R=1.5",
        "resting ball ρ=0.25 s=0.2",
    ];
    let mut failures = Vec::new();
    for definition in FreeLength::ALL {
        for case in cases() {
            let (volume, first_hit) = case.known();
            let want = match definition {
                FreeLength::Volume => volume,
                FreeLength::FirstHit => first_hit,
            };
            let mut scene = case.scene();
            scene.ao.free_length = definition;
            let probe = ao(&scene, AoMethod::Volumetric, DVec3::ZERO, DVec3::Y, 32) - want;
            let dense = dense_volumetric(&scene) - want;
            let averaged = rotation_averaged(&scene) - want;
            let limited = sampling_limited.contains(&case.name)
                && (case.name == "room corner" || definition == FreeLength::FirstHit);
            // The resting ball's limit is the probe's alone: the rotations average it out.
            let radial = limited && case.name.starts_with("slab");
            if (!limited && probe.abs() > 0.03)
                || dense.abs() > 0.03
                || (!radial && averaged.abs() > 0.03)
            {
                failures.push(format!(
                    "{definition:?} {}: probe {probe:+.4}, dense {dense:+.4}, averaged {averaged:+.4}",
                    case.name
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The physics target: under horizontal overhangs (the slabs whose lower face is at or above
/// S's centre) the default first-hit estimator at n = 32 is within 0.02 of `raytraced`, the
/// ray-traced obscurance with the cubic membership (measured: at most 0.0092).
#[test]
fn first_hit_pipes_match_raytraced_under_overhangs() {
    for (a, b, radius) in [
        (0.5, 0.6, 1.0),
        (0.7, 0.8, 1.0),
        (1.1, 1.2, 2.0),
        (0.55, 0.58, 1.0),
    ] {
        let scene = slab_scene(a, b, radius);
        assert_eq!(scene.ao.free_length, FreeLength::FirstHit, "the default");
        let v = ao(&scene, AoMethod::Volumetric, DVec3::ZERO, DVec3::Y, 32);
        let traced = ao(&scene, AoMethod::Raytraced, DVec3::ZERO, DVec3::Y, 32);
        assert!(
            (v - traced).abs() <= 0.02,
            "a={a} R={radius}: {v} vs raytraced {traced}"
        );
    }
}

/// The target-error mode takes no pipe where the free ball about the tangent sphere's centre
/// holds the sphere (an open plane: f(c) = r, V = 1). Where a pebble inside the sphere, its
/// surface 0.3 from the centre, leaves the shell 1 − (0.3/0.5)³ = 0.784 outside the free ball,
/// open pipes never stop below that: either one saw the pebble or all 32 were taken. It takes
/// every pipe where it cannot reach E, and never fewer pipes for a smaller E (the same
/// progressive pipes, a later stop).
#[test]
fn target_error_takes_pipes_by_the_estimate() {
    let pipes_at = |scene: &Scene, e: f64| {
        let mut settings = scene.ao.clone();
        settings.samples = sdf_vao::scene::SampleCount::new(32).expect("in range");
        settings.target_error = Some(e);
        settings.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
        let params = sdf_vao::contract::AoParams::new(&settings);
        let at = sdf_vao::contract::AoPoint {
            position: DVec3::ZERO,
            normal: DVec3::Y,
            view: -DVec3::Y,
            jitter: sdf_vao::contract::Jitter::NONE,
        };
        sdf_vao::cpu::volumetric_at_point(scene, &params, &at)
    };
    let open = Case {
        name: "open plane",
        occluders: vec![],
        radius: 1.0,
    };
    let v = pipes_at(&open.scene(), 0.001);
    assert_eq!((v.pipes_taken, v.openness, v.error_estimate), (0, 1.0, 0.0));
    let pebble = Case {
        name: "pebble near the rim",
        occluders: vec![ball([0.35, 0.5, 0.0], 0.05)],
        radius: 1.0,
    }
    .scene();
    for e in [0.5, 0.7] {
        let v = pipes_at(&pebble, e);
        assert!(v.openness < 1.0 || v.pipes_taken == 32, "E {e}: {v:?}");
        if v.openness == 1.0 {
            assert!((v.error_estimate - 0.784).abs() < 1e-5, "{v:?}");
        }
    }
    assert_eq!(pipes_at(&pebble, 0.8).pipes_taken, 0);
    for case in cases() {
        let scene = case.scene();
        let taken: Vec<usize> = [0.05, 0.02, 0.01, 0.005, 1e-4]
            .iter()
            .map(|&e| pipes_at(&scene, e).pipes_taken)
            .collect();
        assert!(
            taken.windows(2).all(|w| w[0] <= w[1]),
            "{}: {taken:?}",
            case.name
        );
        assert!(
            taken
                .iter()
                .all(|&k| k == 0 || ((8..=32).contains(&k) && k % 4 == 0))
        );
        let last = pipes_at(&scene, 1e-4);
        assert!(
            last.pipes_taken == 32 || last.error_estimate <= 1e-4,
            "{}",
            case.name
        );
    }
}
