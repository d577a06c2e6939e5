//! The generated shaders against a hand-written single-pass shader of the showcase
//! (`benches/handwritten/showcase.wgsl`), side by side in one run: per AO method, the project's
//! frame (the sum of its passes) over the hand-written frame, and how far their images are
//! apart. `cargo bench --bench handwritten` (800×600 by default; `SDF_VAO_BENCH_SIZE=WxH`,
//! `SDF_VAO_BENCH_FRAMES=K`, `WGPU_BACKEND=vulkan|gl`). Prints a markdown table.

mod common;
#[path = "handwritten/runner.rs"]
mod runner;

use runner::{HandAo, Handwritten, mean_difference, project_pixels};
use sdf_vao::gpu::GpuRenderer;

/// A row of the table: its label, the hand-written AO it is compared with, and how the
/// project's settings differ from that AO's `project_scene`.
type Row = (&'static str, HandAo, fn(&mut sdf_vao::scene::Scene));

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let Some(common::Bench {
        width: w,
        height: h,
        frames,
        scene,
        context,
    }) = common::Bench::from_env(3)
    else {
        return;
    };
    println!(
        "showcase {w}x{h}, {} ({:?}), the project: the mean of two medians of {frames} frames, the hand-written: the median of their 2 × {frames}, alternated, {}\n",
        context.info.name,
        context.info.backend,
        if context.timestamps {
            "GPU timestamps"
        } else {
            "wall clock"
        }
    );
    let mut renderer = GpuRenderer::new(context);
    println!(
        "| project | project ms (one fused pass where it can) | project ms, passes apart | hand-written | hand-written ms | project / hand-written | passes apart / hand-written | mean image difference (1/255) |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    let rows: [Row; 5] = [
        ("none", HandAo::None, |_| {}),
        ("normal_march", HandAo::NormalMarch, |_| {}),
        (
            "volumetric n = 8, one set, no filter",
            HandAo::Volumetric,
            |_| {},
        ),
        ("volumetric n = 8, tile4 + box4", HandAo::Volumetric, |s| {
            s.ao.decorrelation = Some(sdf_vao::contract::Decorrelation::Tile4);
            s.ao.denoise = Some(sdf_vao::contract::Denoise::Box4);
        }),
        (
            "volumetric n = 8, analytic derivative",
            HandAo::Volumetric,
            |s| s.ao.derivative = sdf_vao::contract::Derivative::Analytic,
        ),
    ];
    for (label, ao, tweak) in rows {
        let mut project = ao.project_scene(&scene);
        tweak(&mut project);
        let hand = Handwritten::new(&renderer.context, w, h, ao);
        // The first frame of each compiles the driver's shaders; neither is timed.
        hand.draw(&renderer.context);
        let (mut fused, mut apart, mut theirs) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..2 {
            for (fuse, times) in [(true, &mut fused), (false, &mut apart)] {
                renderer.fuse = fuse;
                let (t, _) =
                    pollster::block_on(renderer.time_passes("showcase.toml", &project, frames))
                        .expect("renders");
                times.push(t.total());
            }
            for _ in 0..frames {
                theirs.push(hand.draw(&renderer.context));
            }
        }
        renderer.fuse = true;
        let frame =
            pollster::block_on(renderer.render("showcase.toml", &project)).expect("renders");
        hand.draw(&renderer.context);
        let diff = mean_difference(&project_pixels(&frame), &hand.pixels(&renderer.context));
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (p, a, q) = (mean(&fused), mean(&apart), median(theirs));
        let hand_label = match ao {
            HandAo::None => "none",
            HandAo::NormalMarch => "normal march",
            HandAo::Volumetric => "volumetric, 8 Taylor pipes",
        };
        println!(
            "| {label} | {p:.1} | {a:.1} | {hand_label} | {q:.1} | {:.2} | {:.2} | {diff:.2} |",
            p / q,
            a / q
        );
    }
}
