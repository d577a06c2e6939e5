//! The GPU renderer against the CPU mirror, on every wgpu backend this machine has (lavapipe
//! through Vulkan and Mesa's llvmpipe through GL in CI). With `SDF_VAO_REQUIRE_GPU=1` a missing
//! adapter fails; otherwise the tests say what they skipped.

use sdf_vao::Scene;
use sdf_vao::ao::AoMethod;
use sdf_vao::gpu::{GpuContext, GpuRenderer};

const BACKENDS: [(&str, wgpu::Backends); 2] = [
    ("vulkan", wgpu::Backends::VULKAN),
    ("gl", wgpu::Backends::GL),
];

/// A renderer per backend that has an adapter.
fn renderers() -> Vec<(&'static str, GpuRenderer)> {
    let require = std::env::var("SDF_VAO_REQUIRE_GPU").is_ok_and(|v| v == "1");
    let mut out = Vec::new();
    for (name, backends) in BACKENDS {
        match pollster::block_on(GpuContext::new(backends)) {
            Ok(ctx) => {
                eprintln!(
                    "GPU tests on {name}: {} ({:?})",
                    ctx.info.name, ctx.info.device_type
                );
                out.push((name, GpuRenderer::new(ctx)));
            }
            Err(e) if require => {
                panic!("SDF_VAO_REQUIRE_GPU=1 but the {name} backend has no adapter: {e}")
            }
            Err(e) => eprintln!("skipped the GPU tests on {name}: {e}"),
        }
    }
    out
}

fn shipped_scenes() -> Vec<(String, Scene)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).expect("scenes/") {
        let p = e.expect("entry").path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).expect("readable");
            let name = p.file_name().unwrap().to_string_lossy().to_string();
            out.push((name.clone(), sdf_vao::parse(&name, &text).expect("valid")));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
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

/// Every shipped scene at 160×120, every GPU method: the AO term matches the CPU mirror to
/// 2/255 (one step of an 8-bit image, either way) on at least 99.5% of the pixels where both hit
/// the same surface, and silhouettes disagree on at most 1% of the pixels (the bounds).
#[test]
fn gpu_matches_cpu_mirror_on_every_scene() {
    let mut renderers = renderers();
    if renderers.is_empty() {
        return;
    }
    let mut failures = Vec::new();
    for (name, scene) in shipped_scenes() {
        for method in [
            AoMethod::Volumetric,
            AoMethod::Containment,
            AoMethod::Raytraced,
            AoMethod::None,
        ] {
            let mut s = scene.clone();
            s.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
            s.ao.method = method;
            // The ray-traced reference with 64 rays: the same estimator, a quarter of the cost.
            s.ao.rays = 64;
            let cpu = sdf_vao::cpu::render(&s, &|_| {});
            for (backend, r) in renderers.iter_mut() {
                let gpu = pollster::block_on(r.render(&name, &s))
                    .unwrap_or_else(|e| panic!("{backend} {name}: {e}"));
                let a = agreement(&gpu, &cpu);
                let total = cpu.ao.len();
                let ok = a.ao_off as f64 <= 0.005 * a.same_surface as f64
                    && a.silhouette as f64 <= 0.01 * total as f64;
                eprintln!("{backend:6} {name:22} {:11} {a:?}", method.name());
                if !ok {
                    failures.push(format!("{backend} {name} {}: {a:?}", method.name()));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
