//! What the benches share: their settings from the environment, the showcase at that size and
//! a GPU context.

use sdf_vao::gpu::{GpuContext, backends_from_env};
use sdf_vao::scene::ImageSize;

/// One bench's setup: the showcase at `SDF_VAO_BENCH_SIZE` (default 800×600), frames per
/// median from `SDF_VAO_BENCH_FRAMES` (default `frames`), and a context on `WGPU_BACKEND`'s
/// adapter; `None`, having said so, where there is no adapter.
pub struct Bench {
    pub width: u32,
    pub height: u32,
    pub frames: usize,
    pub scene: sdf_vao::scene::Scene,
    pub context: GpuContext,
}

impl Bench {
    pub fn from_env(frames: usize) -> Option<Self> {
        let size = std::env::var("SDF_VAO_BENCH_SIZE").unwrap_or_else(|_| "800x600".into());
        let (width, height) = size
            .split_once('x')
            .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
            .expect("SDF_VAO_BENCH_SIZE is WxH");
        let frames = std::env::var("SDF_VAO_BENCH_FRAMES")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(frames);
        let text = include_str!("../../scenes/showcase.toml");
        let mut scene = sdf_vao::scene::parse("showcase.toml", text).expect("valid");
        scene.image = ImageSize::new(width, height).expect("size in range");
        match pollster::block_on(GpuContext::new(backends_from_env())) {
            Ok(context) => Some(Self {
                width,
                height,
                frames,
                scene,
                context,
            }),
            Err(e) => {
                eprintln!("no GPU adapter, nothing to bench: {e}");
                None
            }
        }
    }
}
