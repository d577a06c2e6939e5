//! What a render will take, checked against what the machine has before the work starts.
//!
//! The per-pixel figures are measured (README, "Memory grows with the image"; the slope of peak
//! resident memory from 512² to 1024² on the CPU and 1024² to 2048² on the GPU, cornell): the
//! CPU's G-buffer, AO texels, view rays, filter and shade buffers and the frame take 156 bytes
//! a pixel, estimated 175; the GPU path (the G-buffer, the AO target, the edge-aware filter's
//! two, the accumulation's history, their texels read back one staging buffer at a time, and
//! the frame) 206 without accumulation and 222 with it on both lavapipe and llvmpipe GL,
//! estimated 240, all of it host memory on a software adapter.

use super::Failure;

/// Bytes a pixel of a CPU render.
pub(crate) const CPU_BYTES_PER_PIXEL: u64 = 175;
/// Bytes a pixel of a GPU render.
pub(crate) const GPU_BYTES_PER_PIXEL: u64 = 240;

/// The memory this process may use: `SDF_VAO_MEMORY_LIMIT` (bytes) where set, else Linux's
/// `MemAvailable`; `None` where neither says.
pub(crate) fn available_memory() -> Option<(u64, &'static str)> {
    if let Some(limit) = std::env::var("SDF_VAO_MEMORY_LIMIT")
        .ok()
        .and_then(|v| v.trim().parse::<u64>().ok())
    {
        return Some((limit, "SDF_VAO_MEMORY_LIMIT"));
    }
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib = meminfo
        .lines()
        .find_map(|l| l.strip_prefix("MemAvailable:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse::<u64>()
        .ok()?;
    Some((kib * 1024, "available memory"))
}

/// Refuses (exit 2) a render of `pixels` at `per_pixel` bytes that does not fit the memory
/// available, naming the estimate and the limit, unless `force`.
pub(crate) fn check_memory(pixels: u64, per_pixel: u64, force: bool) -> Result<(), Failure> {
    let need = pixels.saturating_mul(per_pixel);
    match available_memory() {
        Some((limit, what)) if need > limit && !force => Err(Failure::input(format!(
            "this render needs about {} ({pixels} pixels at {per_pixel} bytes), more than the {} of {what}; --force renders anyway",
            size(need),
            size(limit)
        ))),
        _ => Ok(()),
    }
}

fn size(bytes: u64) -> String {
    match bytes {
        b if b >= 1_000_000_000 => format!("{:.1} GB", b as f64 / 1e9),
        b => format!("{:.1} MB", b as f64 / 1e6),
    }
}
