//! `sdf-vao info`: the GPU adapters wgpu finds.

use super::Failure;

pub(crate) fn info() -> Result<(), Failure> {
    let backends = sdf_vao::gpu::backends_from_env();
    let adapters = pollster::block_on(sdf_vao::gpu::list_adapters(backends));
    if adapters.is_empty() {
        println!(
            "no GPU adapters found (backends {backends:?}); --backend auto renders on the CPU"
        );
    }
    for a in adapters {
        println!(
            "{:?}: {} ({:?}, driver {} {})",
            a.backend, a.name, a.device_type, a.driver, a.driver_info
        );
    }
    Ok(())
}
