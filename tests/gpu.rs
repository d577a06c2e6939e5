//! The GPU renderer against the CPU mirror, on every wgpu backend this machine has (lavapipe
//! through Vulkan and Mesa's llvmpipe through GL in CI). With `SDF_VAO_REQUIRE_GPU=1` a missing
//! adapter fails; otherwise the tests say what they skipped.

mod common;

use sdf_vao::contract::AoMethod;
use sdf_vao::gpu::GpuRenderer;
use sdf_vao::scene::Scene;

/// A renderer per backend that has an adapter.
fn renderers() -> Vec<(&'static str, GpuRenderer)> {
    let out = common::gpu_renderers("the GPU tests");
    for (name, r) in &out {
        eprintln!(
            "GPU tests on {name}: {} ({:?})",
            r.context.info.name, r.context.info.device_type
        );
    }
    out
}

fn shipped_scenes() -> Vec<(String, Scene)> {
    common::shipped_scenes()
}

/// How a GPU frame compares with the CPU mirror's.
#[derive(Debug)]
struct Agreement {
    /// Pixels where both hit at the same depth (within 1e-3 relative).
    same_surface: usize,
    /// Of those, pixels whose AO differs by more than 2/255.
    ao_off: usize,
    /// Pixels where hit/miss or depth disagree (silhouettes).
    silhouette: usize,
    max_ao_diff: f32,
}

fn agreement(gpu: &sdf_vao::Frame, cpu: &sdf_vao::Frame) -> Agreement {
    let mut a = Agreement {
        same_surface: 0,
        ao_off: 0,
        silhouette: 0,
        max_ao_diff: 0.0,
    };
    for i in 0..cpu.ao.len() {
        let (dg, dc) = (gpu.depth[i], cpu.depth[i]);
        let same = match (gpu.hit(i), cpu.hit(i)) {
            (true, true) => (dg - dc).abs() <= 1e-3 * dc.max(1.0),
            (false, false) => true,
            _ => false,
        };
        if !same {
            a.silhouette += 1;
            continue;
        }
        if gpu.hit(i) {
            a.same_surface += 1;
            let d = (gpu.ao[i] - cpu.ao[i]).abs();
            a.max_ao_diff = a.max_ao_diff.max(d);
            if d > 2.0 / 255.0 {
                a.ao_off += 1;
            }
        }
    }
    a
}

/// The largest AO difference between the backends at one pixel where both hit the same
/// surface, per method with `n` samples: twice the largest measured over every shipped scene at
/// 160×120 on lavapipe and llvmpipe (2026-12-17), except where a cause sets it.
fn max_ao_bound(method: AoMethod, n: u32) -> Option<f32> {
    match method {
        // Neither backend computes an AO: both write 1.
        AoMethod::None => Some(0.0),
        // Measured 0.0095 (hall) on distance fields. On the triplanar relief (stones) one pixel
        // of 19 200 is off by 0.038 with the dual-number slope and none with central
        // differences: the dual slopes differ in f32 rounding, and a Taylor step −f/f' where f'
        // is near 0 moves one pipe's free part, which weighs about 1/n.
        AoMethod::Volumetric => Some(1.0 / n as f32 + 2.0 / 255.0),
        // Measured 0.0013 (table).
        AoMethod::NormalMarch => Some(0.003),
        // A kernel point within f32 rounding of the depth buffer's depth is hidden on one backend
        // only: 1/n before the filter, whose weights sum to 1, and at most that after it
        // (measured: 0.0132, stones on GL, through the edge-aware filter), with the 2/255 above.
        AoMethod::Crytek => Some(1.0 / n as f32 + 2.0 / 255.0),
        // Measured 0.076 (pillars): a depth sample at a silhouette of the depth buffer.
        AoMethod::ZBuffer => Some(0.15),
        // A sample point within f32 rounding of the surface is inside on one backend and outside
        // on the other: 1/n each (measured: one, 1/16 on showcase_env), with the 2/255 above.
        AoMethod::Containment => Some(1.0 / n as f32 + 2.0 / 255.0),
        // A ray that grazes an edge goes on to another hit or none: measured 0.95 (stones) at
        // one pixel. Only the count of pixels off bounds it.
        AoMethod::Raytraced | AoMethod::Exact => None,
    }
}

/// Every shipped scene at 160×120, every GPU method: the AO term matches the CPU mirror to
/// 2/255 (one step of an 8-bit image, either way) on at least 99.5% of the pixels where both hit
/// the same surface, silhouettes disagree on at most 1% of the pixels (the bounds), and
/// no pixel is further off than `max_ao_bound`.
#[test]
fn gpu_matches_cpu_mirror_on_every_scene() {
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    let mut failures = Vec::new();
    for (name, scene) in shipped_scenes() {
        // Every method the GPU renders with its default settings (all but `exact`).
        for method in AoMethod::ALL
            .into_iter()
            .filter(|&m| sdf_vao::contract::capability::gpu_supports(m))
        {
            let mut s = scene.clone();
            s.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
            s.ao.method = method;
            // The ray-traced reference with 64 rays: the same estimator, a quarter of the cost.
            s.ao.rays = 64;
            let cpu = sdf_vao::cpu::render(&s, &|_| {});
            for (backend, r) in renderers.iter_mut() {
                let gpu = pollster::block_on(r.render(&name, &s))
                    .unwrap_or_else(|e| panic!("{backend} {name}: {e}"));
                assert_eq!(
                    gpu.non_finite.total(),
                    0,
                    "{backend} {name}: {:?}",
                    gpu.non_finite
                );
                assert_eq!(
                    cpu.non_finite.total(),
                    0,
                    "cpu {name}: {:?}",
                    cpu.non_finite
                );
                let a = agreement(&gpu, &cpu);
                let total = cpu.ao.len();
                let ok = a.ao_off as f64 <= 0.005 * a.same_surface as f64
                    && a.silhouette as f64 <= 0.01 * total as f64
                    && max_ao_bound(method, s.ao.samples.get())
                        .is_none_or(|bound| a.max_ao_diff <= bound);
                eprintln!("{backend:6} {name:22} {:11} {a:?}", method.name());
                if !ok {
                    failures.push(format!("{backend} {name} {}: {a:?}", method.name()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Each pixel's pattern, each filter and accumulation are twins: the per-pixel pattern with the
/// edge-aware filter, the paper's tile with its box, and four frames of the per-pixel pattern
/// accumulated, unfiltered, for every sampled method on three scenes with thin and contact
/// occluders, match the CPU mirror to the bounds of `gpu_matches_cpu_mirror_on_every_scene`.
#[test]
fn patterns_filters_and_accumulation_match_the_cpu_mirror() {
    use sdf_vao::contract::{Decorrelation, Denoise};
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    for name in ["table.toml", "cornell.toml", "shelves.toml"] {
        for method in AoMethod::ALL.into_iter().filter(|m| m.is_sampled()) {
            for (decorrelation, denoise, accumulate) in [
                (Decorrelation::PerPixel, Denoise::EdgeAware, 1),
                (Decorrelation::Tile4, Denoise::Box4, 1),
                (Decorrelation::PerPixel, Denoise::None, 4),
            ] {
                let mut s = common::shipped(name);
                s.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
                s.ao.method = method;
                s.ao.rays = 64;
                s.ao.decorrelation = Some(decorrelation);
                s.ao.denoise = Some(denoise);
                s.ao.accumulate = accumulate;
                let cpu = sdf_vao::cpu::render(&s, &|_| {});
                for (backend, r) in renderers.iter_mut() {
                    let gpu = pollster::block_on(r.render(name, &s)).expect("renders");
                    let a = agreement(&gpu, &cpu);
                    eprintln!(
                        "{backend:6} {name:14} {method} {decorrelation} {denoise} x{accumulate} {a:?}"
                    );
                    assert!(
                        a.ao_off as f64 <= 0.005 * a.same_surface as f64
                            && a.silhouette as f64 <= 0.01 * cpu.ao.len() as f64
                            && max_ao_bound(method, s.ao.samples.get())
                                .is_none_or(|bound| a.max_ao_diff <= bound),
                        "{backend} {name} {method} {decorrelation} {denoise} x{accumulate}: {a:?}"
                    );
                }
            }
        }
    }
}

/// The GPU frame of `scene` on every backend agrees with the CPU mirror to the tolerance of
/// `gpu_matches_cpu_mirror_on_every_scene`.
fn assert_mirrors(renderers: &mut [(&str, GpuRenderer)], name: &str, scene: &Scene, what: &str) {
    let cpu = sdf_vao::cpu::render(scene, &|_| {});
    for (backend, r) in renderers.iter_mut() {
        let gpu = pollster::block_on(r.render(name, scene)).expect("renders");
        let a = agreement(&gpu, &cpu);
        assert!(
            a.ao_off as f64 <= 0.005 * a.same_surface as f64
                && a.silhouette as f64 <= 0.01 * cpu.ao.len() as f64,
            "{backend} {name} {what}: {a:?}"
        );
    }
}

/// The volumetric knobs (Newton steps, forward differences, the dual-number derivative, other
/// sample sets) agree with the CPU mirror to the same tolerance as the defaults.
#[test]
fn volumetric_knobs_match_cpu_mirror() {
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    use sdf_vao::contract::{Derivative, SampleSetKind};
    for name in [
        "sphere_on_plane.toml",
        "csg.toml",
        "showcase.toml",
        "stones.toml",
        "terrain.toml",
    ] {
        let mut scene = common::shipped(name);
        scene.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
        for (k, derivative, set) in [
            (0, Derivative::Forward, SampleSetKind::Poisson),
            (0, Derivative::Central, SampleSetKind::Random),
            (2, Derivative::Central, SampleSetKind::Poisson),
            (2, Derivative::Forward, SampleSetKind::Poisson),
            (2, Derivative::Forward, SampleSetKind::Random),
            (4, Derivative::Central, SampleSetKind::Spiral),
            (0, Derivative::Analytic, SampleSetKind::Poisson),
            (2, Derivative::Analytic, SampleSetKind::Poisson),
        ] {
            scene.ao.newton_steps = k;
            scene.ao.derivative = derivative;
            scene.ao.sample_set = Some(set);
            assert_mirrors(
                &mut renderers,
                name,
                &scene,
                &format!("k={k} {derivative:?} {set:?}"),
            );
        }
    }
}

/// Every pipe model with each definition of a chord's free length agrees with the CPU mirror to
/// the same tolerance as the defaults, on the thin-occluder scenes and two shipped ones.
#[test]
fn pipe_models_match_cpu_mirror() {
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    use sdf_vao::contract::{Derivative, FreeLength, PipeModel};
    for name in [
        "table.toml",
        "shelves.toml",
        "floating.toml",
        "thin_wall.toml",
        "showcase.toml",
        "terrain.toml",
    ] {
        let mut scene = common::shipped(name);
        scene.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
        for (model, steps, definition, derivative) in [
            (
                PipeModel::Taylor,
                None,
                FreeLength::FirstHit,
                Derivative::Analytic,
            ),
            (
                PipeModel::Segments,
                Some(3),
                FreeLength::Volume,
                Derivative::Analytic,
            ),
            (
                PipeModel::Certified,
                Some(2),
                FreeLength::FirstHit,
                Derivative::Analytic,
            ),
            (
                PipeModel::Certified,
                Some(1),
                FreeLength::Volume,
                Derivative::Central,
            ),
            (
                PipeModel::March,
                Some(6),
                FreeLength::FirstHit,
                Derivative::Forward,
            ),
        ] {
            scene.ao.pipe_model = model;
            scene.ao.pipe_steps = steps;
            scene.ao.free_length = definition;
            scene.ao.derivative = derivative;
            assert_mirrors(
                &mut renderers,
                name,
                &scene,
                &format!("{model:?} {steps:?} {definition:?}"),
            );
        }
    }
}

/// The target-error mode takes the same number of pipes on the GPU as on the CPU mirror in at
/// least 99% of the pixels (the bound), and its AO agrees to the usual tolerance.
#[test]
fn target_error_takes_the_same_pipes_on_both_backends() {
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    for name in ["showcase.toml", "table.toml", "cornell.toml"] {
        let mut scene = common::shipped(name);
        scene.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
        scene.ao.samples = sdf_vao::scene::SampleCount::new(32).unwrap();
        scene.ao.target_error = Some(0.01);
        assert_mirrors(&mut renderers, name, &scene, "target error 0.01");
        scene.ao.debug_pipes = true;
        let cpu = sdf_vao::cpu::render(&scene, &|_| {});
        for (backend, r) in renderers.iter_mut() {
            let gpu = pollster::block_on(r.render(name, &scene)).expect("renders");
            let hits: Vec<usize> = (0..cpu.ao.len())
                .filter(|&i| cpu.hit(i) && gpu.hit(i))
                .collect();
            let differ = hits
                .iter()
                .filter(|&&i| (cpu.ao[i] * 32.0).round() != (gpu.ao[i] * 32.0).round())
                .count();
            assert!(
                differ as f64 <= 0.01 * hits.len() as f64,
                "{backend} {name}: {differ} of {} pixels took other pipes",
                hits.len()
            );
        }
    }
}

/// Rendering the same scene twice builds no new pipeline. A frame without a filter is one fused
/// pass, and another method one more; with the passes apart, three (raymarch, ao, shade); the
/// default edge-aware filter adds its iterations' passes; another method builds only its AO
/// pass.
#[test]
fn pipelines_are_cached_by_their_wgsl() {
    use sdf_vao::contract::{Denoise, EDGE_AWARE_ITERATIONS};
    // Without a filter a frame fuses, or runs raymarch, AO and shade apart; the edge-aware
    // filter adds one pass an iteration, and a frame with it never fuses.
    let filtered = 3 + EDGE_AWARE_ITERATIONS as usize;
    for (denoise, fused, apart) in [
        (Denoise::None, 1, 3),
        (Denoise::EdgeAware, filtered, filtered),
    ] {
        for fuse in [true, false] {
            let Some((_, mut r)) = renderers().into_iter().next() else {
                return;
            };
            r.fuse = fuse;
            let name = "sphere_on_plane.toml";
            let mut scene = common::shipped(name);
            scene.image = sdf_vao::scene::ImageSize::new(32, 24).unwrap();
            scene.ao.denoise = Some(denoise);
            pollster::block_on(r.render(name, &scene)).unwrap();
            let built = r.cached_pipelines();
            assert_eq!(
                built,
                if fuse { fused } else { apart },
                "{denoise:?}, fuse {fuse}"
            );
            pollster::block_on(r.render(name, &scene)).unwrap();
            assert_eq!(r.cached_pipelines(), built);
            // Another method: another AO pass (or fused pass), the same filter and shading.
            scene.ao.method = AoMethod::Containment;
            pollster::block_on(r.render(name, &scene)).unwrap();
            assert_eq!(r.cached_pipelines(), built + 1, "{denoise:?}, fuse {fuse}");
        }
    }
}

/// The fused frame is the frame of the passes apart: the same per-pixel values reach the same
/// code, so colour, AO and depth agree to f32 rounding between compilations (the bounds of
/// `uniform_positions_match_baked_and_keep_the_pipelines`) on every shipped scene, for every
/// method that fuses.
#[test]
fn the_fused_frame_is_the_frame_of_the_passes() {
    let mut failures = Vec::new();
    for (backend, mut r) in renderers() {
        for (name, scene) in shipped_scenes() {
            for method in [AoMethod::Volumetric, AoMethod::NormalMarch, AoMethod::None] {
                let mut s = scene.clone();
                s.image = sdf_vao::scene::ImageSize::new(80, 60).unwrap();
                s.ao.method = method;
                s.ao.denoise = Some(sdf_vao::contract::Denoise::None);
                r.fuse = true;
                let fused = pollster::block_on(r.render(&name, &s)).unwrap();
                r.fuse = false;
                let apart = pollster::block_on(r.render(&name, &s)).unwrap();
                let a = agreement(&fused, &apart);
                if a.ao_off as f64 > 0.005 * a.same_surface as f64
                    || a.silhouette as f64 > 0.01 * apart.ao.len() as f64
                {
                    failures.push(format!("{backend} {name} {}: {a:?}", method.name()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// With the positions in the `scene_values` uniform (the viewer's shaders), every shipped
/// scene renders as with them baked in as literals, to the CPU-mirror tolerance above (the
/// same f32 numbers reach the same code, but the compiler may fold literals differently);
/// and moving the camera or playing the time builds no new pipeline.
#[test]
fn uniform_positions_match_baked_and_keep_the_pipelines() {
    let mut renderers = renderers();
    let mut failures = Vec::new();
    for (name, scene) in shipped_scenes() {
        let mut s = scene.clone();
        s.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
        for (backend, r) in renderers.iter_mut() {
            r.positions = sdf_vao::codegen::Positions::Baked;
            let baked = pollster::block_on(r.render(&name, &s)).unwrap();
            r.positions = sdf_vao::codegen::Positions::Uniform;
            let uniform = pollster::block_on(r.render(&name, &s)).unwrap();
            let a = agreement(&uniform, &baked);
            if a.ao_off as f64 > 0.005 * a.same_surface as f64
                || a.silhouette as f64 > 0.01 * baked.ao.len() as f64
            {
                failures.push(format!("{backend} {name}: {a:?}"));
            }
            let built = r.cached_pipelines();
            let mut moved = s.at_time(0.75);
            moved.camera.position += glam::DVec3::new(0.4, 0.3, -0.2);
            pollster::block_on(r.render(&name, &moved)).unwrap();
            let mut later = s.at_time(1.5);
            later.camera.position += glam::DVec3::new(-0.3, 0.1, 0.2);
            pollster::block_on(r.render(&name, &later)).unwrap();
            // A spinning object's rotation appears once it leaves the identity at t = 0: at
            // most one more set of pipelines, then none.
            let after_first = r.cached_pipelines();
            assert!(after_first - built <= 4, "{backend} {name}");
            let mut third = s.at_time(2.25);
            third.camera.position += glam::DVec3::new(0.1, -0.1, 0.3);
            pollster::block_on(r.render(&name, &third)).unwrap();
            assert_eq!(r.cached_pipelines(), after_first, "{backend} {name}");
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The GPU's f32 twin of the exact reference (the viewer's), at 16 chords a side, against the
/// CPU's f64 `exact` on the same grid, for both definitions: within 2/255 on 99.5% of the pixels
/// (the tolerance of the estimators above). Eq. 6 is nowhere more than 2e-3 apart (the f32 march
/// with its fixed 16 bisections against f64 to 1e-7 R gave at most 5.4e-4, on csg). The first
/// hit is nowhere more than 0.02 apart: a chord that grazes an occluder, which the f32 march
/// (steps of at least a 32nd of the chord) meets a step later or not at all, changes by the rest
/// of its length, not by a sliver (measured: at most 0.012, on csg).
#[test]
fn gpu_exact_matches_the_cpu_reference() {
    let mut renderers = renderers();
    let mut failures = Vec::new();
    for (name, scene) in shipped_scenes() {
        if ![
            "sphere_on_plane.toml",
            "csg.toml",
            "cornell.toml",
            "stones.toml",
        ]
        .contains(&name.as_str())
        {
            continue;
        }
        for (definition, max_diff) in [
            (sdf_vao::contract::FreeLength::Volume, 2e-3),
            (sdf_vao::contract::FreeLength::FirstHit, 0.02),
        ] {
            let mut s = scene.clone();
            s.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
            s.ao.method = AoMethod::Exact;
            s.ao.denoise = Some(sdf_vao::contract::Denoise::None);
            s.ao.chords = sdf_vao::contract::capability::GPU_EXACT_MAX_CHORDS;
            s.ao.free_length = definition;
            let cpu = sdf_vao::cpu::render(&s, &|_| {});
            for (backend, r) in renderers.iter_mut() {
                let gpu = pollster::block_on(r.render(&name, &s)).unwrap();
                let a = agreement(&gpu, &cpu);
                eprintln!("{backend:6} {name:22} exact {definition:?} {a:?}");
                if a.ao_off as f64 > 0.005 * a.same_surface as f64
                    || a.silhouette as f64 > 0.01 * cpu.ao.len() as f64
                    || a.max_ao_diff > max_diff
                {
                    failures.push(format!("{backend} {name} {definition:?}: {a:?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `exact` at its default 64 chords a side is the CPU's f64 reference: the GPU says so instead of
/// rendering something else.
#[test]
fn exact_is_refused_with_a_reason() {
    let Some((_, mut r)) = renderers().into_iter().next() else {
        return;
    };
    let (name, mut scene) = shipped_scenes().into_iter().next().unwrap();
    scene.ao.method = AoMethod::Exact;
    let err = pollster::block_on(r.render(&name, &scene)).unwrap_err();
    assert!(err.to_string().contains("CPU-only"), "{err}");
}

fn sdf_vao(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    common::run_cli(args, env)
}

/// `render --backend gpu` writes every file kind the CPU backend writes, and the 8-bit images
/// agree with the CPU's within 2/255 per channel (the AO tolerance above; shading is linear
/// in AO and adds only the sun's term, computed from the same G-buffer).
#[test]
fn gpu_backend_writes_the_same_files() {
    if renderers().is_empty() {
        return;
    }
    let dir = common::temp_dir("gpu-cli");
    for (name, extra) in [
        ("c8.png", &[][..]),
        ("c16.png", &["--bit-depth", "16"][..]),
        ("ao.png", &["--ao-only"][..]),
        ("c.exr", &[][..]),
    ] {
        let mut files = Vec::new();
        for backend in ["cpu", "gpu"] {
            let out = dir.join(format!("{backend}-{name}"));
            let mut args = vec![
                "render",
                "scenes/csg.toml",
                "--size",
                "80x60",
                "-q",
                "--backend",
                backend,
                "-o",
            ];
            let out_str = out.to_str().unwrap().to_string();
            args.push(&out_str);
            args.extend_from_slice(extra);
            let o = sdf_vao(&args, &[]);
            assert!(
                o.status.success(),
                "{backend} {name}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            files.push(image::open(&out).expect("decodes"));
        }
        assert_eq!(files[0].color(), files[1].color(), "{name}");
        assert_eq!((files[1].width(), files[1].height()), (80, 60));
        if name.ends_with(".png") && !name.contains("16") {
            let (a, b) = (files[0].to_rgb8(), files[1].to_rgb8());
            let worst = a
                .pixels()
                .zip(b.pixels())
                .flat_map(|(p, q)| (0..3).map(move |i| p.0[i].abs_diff(q.0[i])))
                .max()
                .unwrap();
            assert!(worst <= 2, "{name}: max channel difference {worst}");
        }
    }
    std::fs::remove_dir_all(dir).ok();
}

/// With no adapter for the requested backend, `auto` renders on the CPU after one notice line,
/// and `gpu` fails with a message.
#[test]
fn auto_falls_back_to_the_cpu() {
    let dir = common::temp_dir("auto");
    let out = dir.join("a.png");
    let out = out.to_str().unwrap();
    // There is no Metal on Linux, so this asks wgpu for a backend with no adapter.
    let env = [("WGPU_BACKEND", "metal")];
    let o = sdf_vao(
        &[
            "render",
            "scenes/plane.toml",
            "--size",
            "16x12",
            "--backend",
            "auto",
            "-o",
            out,
        ],
        &env,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(
        stderr.lines().filter(|l| l.starts_with("note:")).count(),
        1,
        "{stderr}"
    );
    assert!(stderr.contains("rendering on the CPU"), "{stderr}");
    let o = sdf_vao(
        &[
            "render",
            "scenes/plane.toml",
            "--size",
            "16x12",
            "--backend",
            "gpu",
            "-o",
            out,
        ],
        &env,
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
    std::fs::remove_dir_all(dir).ok();
}

/// With the viewer's uniform positions, a moved camera and a later time reuse the scene's
/// preparation (no new targets, buffers, bind groups or Lloyd relaxation), and the frame is the
/// one a fresh renderer draws of the moved scene, bit for bit: the per-frame uniforms are all
/// that a frame changes. Another sample count, or another size, is a new preparation.
#[test]
fn a_prepared_scene_is_reused_and_rewrites_its_uniforms() {
    let fresh: Vec<(&str, GpuRenderer)> = renderers();
    for ((backend, mut r), (_, mut f)) in renderers().into_iter().zip(fresh) {
        r.positions = sdf_vao::codegen::Positions::Uniform;
        f.positions = sdf_vao::codegen::Positions::Uniform;
        let name = "showcase.toml";
        let mut scene = common::shipped(name);
        scene.image = sdf_vao::scene::ImageSize::new(64, 48).unwrap();
        pollster::block_on(r.render(name, &scene)).unwrap();
        assert_eq!(r.preparations(), 1, "{backend}");
        // The torus spins: the later time moves its values as well as the camera's.
        let mut moved = scene.at_time(0.75);
        moved.camera.position += glam::DVec3::new(0.4, 0.3, -0.2);
        let reused = pollster::block_on(r.render(name, &moved)).unwrap();
        assert_eq!(r.preparations(), 1, "{backend}: a moved camera rebuilt");
        let first = pollster::block_on(f.render(name, &moved)).unwrap();
        assert_eq!(f.preparations(), 1, "{backend}");
        assert!(
            reused.color == first.color && reused.ao == first.ao && reused.depth == first.depth,
            "{backend}: the reused preparation drew another frame"
        );
        let still = pollster::block_on(r.render(name, &scene)).unwrap();
        assert_ne!(
            still.color, reused.color,
            "{backend}: the scene did not move"
        );
        let n = scene.ao.samples.get() + 3;
        scene.ao.samples = sdf_vao::scene::SampleCount::new(n).unwrap();
        pollster::block_on(r.render(name, &scene)).unwrap();
        assert_eq!(r.preparations(), 2, "{backend}: other samples");
        scene.image = sdf_vao::scene::ImageSize::new(48, 32).unwrap();
        pollster::block_on(r.render(name, &scene)).unwrap();
        assert_eq!(r.preparations(), 3, "{backend}: another size");
    }
}

#[path = "../benches/handwritten/runner.rs"]
mod handwritten;

/// The bench's hand-written showcase shader draws the project's image, for each AO it has, so
/// that its timings are of the same work: at 160×120 the mean difference of the sRGB codes is
/// at most 1.5/255 (measured 0.17, 0.46 and 0.24 on lavapipe: the hand-written shader has no
/// surface projection, a tetrahedral normal and its own step limits, which move silhouette
/// and shadow-edge pixels), and at most 2% of the codes differ by more than 16/255 (measured
/// 0.5%, the silhouettes).
#[test]
fn the_handwritten_showcase_draws_the_projects_image() {
    use handwritten::{HandAo, Handwritten, mean_difference, project_pixels};
    let mut scene = common::shipped("showcase.toml");
    scene.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
    for (backend, mut r) in renderers() {
        for ao in [HandAo::None, HandAo::NormalMarch, HandAo::Volumetric] {
            let frame = pollster::block_on(r.render("showcase.toml", &ao.project_scene(&scene)))
                .expect("renders");
            let hand = Handwritten::new(&r.context, 160, 120, ao);
            hand.draw(&r.context);
            let (ours, theirs) = (project_pixels(&frame), hand.pixels(&r.context));
            let mean = mean_difference(&ours, &theirs);
            let far = ours
                .iter()
                .zip(&theirs)
                .filter(|(a, b)| a.abs_diff(**b) > 16)
                .count();
            eprintln!("{backend} {ao:?}: mean {mean:.2}/255, {far} codes off by more than 16");
            assert!(mean <= 1.5, "{backend} {ao:?}: mean difference {mean}/255");
            assert!(
                far as f64 <= 0.02 * ours.len() as f64,
                "{backend} {ao:?}: {far}"
            );
        }
    }
}
