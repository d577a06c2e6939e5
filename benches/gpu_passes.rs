//! Per-pass GPU times of the showcase: AO none, volumetric and containment at n = 1…32, the
//! volumetric AO pass with the paper's Taylor pipes at n = 8, and at n = 8 each pattern and
//! filter against one sample set for all without a filter at depth 2 (the default until
//! issue 29).
//! `cargo bench --bench gpu_passes` (800×600 by default; `SDF_VAO_BENCH_SIZE=1920x1080`,
//! `SDF_VAO_BENCH_FRAMES=K`, `WGPU_BACKEND=vulkan|gl`). Prints a markdown table.

mod common;

use sdf_vao::contract::AoMethod;
use sdf_vao::gpu::GpuRenderer;

fn main() {
    let Some(common::Bench {
        width: w,
        height: h,
        frames,
        mut scene,
        context,
    }) = common::Bench::from_env(5)
    else {
        return;
    };
    println!(
        "showcase {w}x{h}, {} ({:?}), median of {frames} frames, {}\n",
        context.info.name,
        context.info.backend,
        if context.timestamps {
            "GPU timestamps"
        } else {
            "wall clock per pass"
        }
    );
    let mut renderer = GpuRenderer::new(context);
    // Each pass timed on its own: no fused frame.
    renderer.fuse = false;
    println!(
        "| method | n | raymarch ms | ao ms | denoise ms | shade ms | total ms | ao / raymarch |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut ao_ms = std::collections::HashMap::new();
    let mut variants = vec![(AoMethod::None, 1)];
    for method in [AoMethod::Volumetric, AoMethod::Containment] {
        for n in [1, 4, 8, 16, 32] {
            variants.push((method, n));
        }
    }
    for (method, n) in variants {
        scene.ao.method = method;
        scene.ao.samples = sdf_vao::scene::SampleCount::new(n).expect("n is in 1..=32");
        let (t, _) = pollster::block_on(renderer.time_passes("showcase.toml", &scene, frames))
            .expect("renders");
        ao_ms.insert((method, n), t.ao);
        println!(
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            method.name(),
            if method == AoMethod::None {
                "-".into()
            } else {
                n.to_string()
            },
            t.raymarch,
            t.ao,
            t.denoise,
            t.shade,
            t.total(),
            t.ao / t.raymarch
        );
    }
    // The default pipes are certified (subdivided where a surface is near); the paper's
    // estimator takes one Taylor step a pipe.
    scene.ao.method = AoMethod::Volumetric;
    scene.ao.samples = sdf_vao::scene::SampleCount::new(8).expect("n is in 1..=32");
    scene
        .ao
        .set_pipe_model(sdf_vao::contract::PipeModel::Taylor);
    let (taylor, _) =
        pollster::block_on(renderer.time_passes("showcase.toml", &scene, frames)).expect("renders");
    println!(
        "\n| n | volumetric / containment (AO pass) | volumetric with Taylor pipes / containment |\n| --- | --- | --- |"
    );
    for n in [1, 4, 8, 16, 32] {
        let v = ao_ms[&(AoMethod::Volumetric, n)];
        let c = ao_ms[&(AoMethod::Containment, n)];
        let paper = if n == 8 {
            format!("{:.2}", taylor.ao / c)
        } else {
            "-".into()
        };
        println!("| {n} | {:.2} | {paper} |", v / c);
    }
    // The pattern and the filter: the AO pass and its filter at n = 8 over the AO pass of one
    // sample set for every pixel and no filter.
    use sdf_vao::contract::{Decorrelation, Denoise};
    scene
        .ao
        .set_pipe_model(sdf_vao::scene::AoSettings::default().pipe_model);
    println!(
        "\n| n = 8 | ao ms | denoise ms | (ao + denoise) / ao of the first row |\n| --- | --- | --- | --- |"
    );
    // The first row is the default before issue 29: one set, no filter, certified pipes to
    // depth 2; the second that of issue 29 (depth 3); the rest the default model (issue 31).
    use sdf_vao::contract::PipeModel;
    let default_model = sdf_vao::scene::AoSettings::default().pipe_model;
    let mut shared_ao = None;
    for (decorrelation, denoise, model, steps) in [
        (
            Decorrelation::None,
            Denoise::None,
            PipeModel::Certified,
            Some(2),
        ),
        (
            Decorrelation::None,
            Denoise::None,
            PipeModel::Certified,
            Some(3),
        ),
        (Decorrelation::None, Denoise::None, default_model, None),
        (Decorrelation::PerPixel, Denoise::None, default_model, None),
        (
            Decorrelation::PerPixel,
            Denoise::EdgeAware,
            default_model,
            None,
        ),
        (Decorrelation::Tile4, Denoise::Box4, default_model, None),
    ] {
        scene.ao.decorrelation = Some(decorrelation);
        scene.ao.denoise = Some(denoise);
        scene.ao.set_pipe_model(model);
        scene.ao.pipe_steps = steps;
        let (t, _) = pollster::block_on(renderer.time_passes("showcase.toml", &scene, frames))
            .expect("renders");
        let base = *shared_ao.get_or_insert(t.ao);
        println!(
            "| {decorrelation}, {denoise}, {model} {} | {:.2} | {:.2} | {:.2} |",
            scene.ao.pipe_steps(),
            t.ao,
            t.denoise,
            (t.ao + t.denoise) / base
        );
    }
}
