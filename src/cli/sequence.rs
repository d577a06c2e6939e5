//! `render --time-range T0:T1 --fps F -o frame-%04d.png`: an animation's frames, each the scene
//! at its time, optionally one shard of them (`--shard I/N`), so that machines of a job array
//! each render a balanced share and together write every frame once. With `-o anim.gif` (or
//! .apng, .mp4, .webm) the frames go to one animated file instead (`super::animation`).

use std::path::{Path, PathBuf};

use super::render::{RenderArgs, choose_backend, render_cpu, write_frame};
use super::{Failure, load};
use sdf_vao::output::{self, FileFormat};
use sdf_vao::shard::Shard;

/// The most frames one sequence has.
const MAX_FRAMES: usize = 1_000_000;

/// The frames of [t0, t1) at `fps`: frame k is the scene at t0 + k / fps.
fn frame_count(t0: f64, t1: f64, fps: f64) -> Result<usize, Failure> {
    let n = ((t1 - t0) * fps - 1e-9).ceil().max(1.0);
    if n > MAX_FRAMES as f64 {
        return Err(Failure::input(format!(
            "{t0}:{t1} at {fps} fps is {n} frames, more than {MAX_FRAMES}"
        )));
    }
    Ok(n as usize)
}

/// `pattern` with its one `%d` or `%0Nd` replaced by frame `k`.
pub(crate) fn frame_path(pattern: &Path, k: usize) -> Result<PathBuf, String> {
    let text = pattern.to_string_lossy();
    let bad = || {
        format!(
            "-o `{text}` needs one frame number, %d or %0Nd (e.g. frame-%04d.png), for --time-range, or an animation's extension: .gif, .apng, .mp4 or .webm"
        )
    };
    let start = text.find('%').ok_or_else(bad)?;
    let rest = &text[start + 1..];
    let digits = rest.find('d').ok_or_else(bad)?;
    let width: usize = match &rest[..digits] {
        "" => 0,
        w if w.starts_with('0') && w.chars().all(|c| c.is_ascii_digit()) => {
            w.parse().map_err(|_| bad())?
        }
        _ => return Err(bad()),
    };
    let tail = &rest[digits + 1..];
    if tail.contains('%') || width > 12 {
        return Err(bad());
    }
    Ok(PathBuf::from(format!(
        "{}{k:0width$}{tail}",
        &text[..start]
    )))
}

pub(crate) fn render_sequence(
    args: &RenderArgs,
    (t0, t1): (f64, f64),
    fps: f64,
    shard: Option<Shard>,
) -> Result<(), Failure> {
    let base = load(&args.scene)?;
    let pattern = args.output.clone().ok_or_else(|| {
        Failure::input("--time-range needs -o with a frame number, e.g. -o frame-%04d.png")
    })?;
    let frames = frame_count(t0, t1, fps)?;
    if let Some(format) = sdf_vao::animation::AnimationFormat::from_path(&pattern) {
        if shard.is_some_and(|s| s != Shard::WHOLE) {
            return Err(Failure::input(format!(
                "--shard writes PNG frames, one animated file takes them all: give -o frame-%04d.png, then join the shards' frames with `sdf-vao join-frames 'frame-%04d.png' --fps {fps} -o {}`",
                pattern.display()
            )));
        }
        return render_animation(args, &base, (t0, frames, fps), format, &pattern);
    }
    let first = frame_path(&pattern, 0).map_err(Failure::input)?;
    let format = FileFormat::from_path(&first).map_err(Failure::input)?;
    output::check_writable(&first)
        .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", first.display())))?;
    let shard = shard.unwrap_or(Shard::WHOLE);
    // Every frame costs about the same: the balanced split deals them out in turn.
    let mine = shard.pick(&vec![1.0; frames]);
    let (mut gpu, _) = open_backend(args, &base, t0)?;
    let name = args.scene.display().to_string();
    for (done, &k) in mine.iter().enumerate() {
        let frame = render_at(args, &base, t0 + k as f64 / fps, gpu.as_mut(), &name)?;
        let path = frame_path(&pattern, k).map_err(Failure::input)?;
        write_frame(&frame, args, format, &path)?;
        if !args.quiet {
            eprintln!(
                "frame {k} ({}/{} of shard {shard}): {}",
                done + 1,
                mine.len(),
                path.display()
            );
        }
    }
    if !args.quiet {
        eprintln!(
            "wrote {} of the {frames} frames of {t0}:{t1} s at {fps} fps",
            mine.len()
        );
    }
    Ok(())
}

/// The frame of `base` at time `t`, with the flags' settings, on the GPU where there is one.
fn render_at(
    args: &RenderArgs,
    base: &sdf_vao::scene::Scene,
    t: f64,
    gpu: Option<&mut sdf_vao::gpu::GpuRenderer>,
    name: &str,
) -> Result<sdf_vao::Frame, Failure> {
    let mut scene = base.at_time(t);
    args.apply(&mut scene)?;
    Ok(match gpu {
        Some(r) => pollster::block_on(r.render(name, &scene)).map_err(super::gpu_failure)?,
        None => render_cpu(&scene, true),
    })
}

/// The backend for the frames of `base` from `t0`, after their memory is checked (one frame
/// at a time), and the frames' size.
fn open_backend(
    args: &RenderArgs,
    base: &sdf_vao::scene::Scene,
    t0: f64,
) -> Result<(Option<sdf_vao::gpu::GpuRenderer>, (u32, u32)), Failure> {
    let mut scene = base.at_time(t0);
    args.apply(&mut scene)?;
    let gpu = choose_backend(args, &scene)?;
    let per_pixel = match gpu {
        Some(_) => super::budget::GPU_BYTES_PER_PIXEL,
        None => super::budget::CPU_BYTES_PER_PIXEL,
    };
    let size = (scene.image.width(), scene.image.height());
    super::budget::check_memory(size.0 as u64 * size.1 as u64, per_pixel, args.force)?;
    Ok((gpu, size))
}

/// The `frames` frames from `t0` at `fps`, rendered in turn into one animated file.
fn render_animation(
    args: &RenderArgs,
    base: &sdf_vao::scene::Scene,
    (t0, frames, fps): (f64, usize, f64),
    format: sdf_vao::animation::AnimationFormat,
    out: &Path,
) -> Result<(), Failure> {
    if args.debug.is_some() || args.bit_depth != 8 {
        return Err(Failure::input(
            "an animated file holds 8-bit pictures: --debug and --bit-depth 16 write PNG frames (-o frame-%04d.png)",
        ));
    }
    super::animation::check_encoder(format, out)?;
    output::check_writable(out)
        .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", out.display())))?;
    // The encoders hold one frame at a time (ffmpeg its own buffers): a frame's budget.
    let (mut gpu, size) = open_backend(args, base, t0)?;
    let channel = if args.ao_only {
        output::Channel::AoOnly
    } else {
        output::Channel::Color
    };
    let name = args.scene.display().to_string();
    let start = std::time::Instant::now();
    let mut animation =
        super::animation::Animation::create(out, format, size, frames, fps, args.quiet)?;
    for k in 0..frames {
        let frame = render_at(args, base, t0 + k as f64 / fps, gpu.as_mut(), &name)?;
        animation.frame(&output::rgb8(&frame, channel))?;
    }
    animation.finish()?;
    if !args.quiet {
        eprintln!(
            "wrote {} ({frames} frames, {}x{}, {fps} fps, {:.2} s)",
            out.display(),
            size.0,
            size.1,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_numbers_fill_the_pattern() {
        let p = |s: &str, k| frame_path(Path::new(s), k);
        assert_eq!(p("out/f-%04d.png", 7), Ok(PathBuf::from("out/f-0007.png")));
        assert_eq!(p("f%d.exr", 12), Ok(PathBuf::from("f12.exr")));
        assert!(p("f.png", 0).is_err() && p("f-%4d.png", 0).is_err());
        assert!(p("%d-%d.png", 0).is_err() && p("f-%s.png", 0).is_err());
        assert_eq!(frame_count(0.0, 2.0, 24.0).ok(), Some(48));
        assert_eq!(frame_count(0.0, 0.01, 24.0).ok(), Some(1));
    }
}
