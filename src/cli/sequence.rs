//! `render --time-range T0:T1 --fps F -o frame-%04d.png`: an animation's frames, each the scene
//! at its time, optionally one shard of them (`--shard I/N`), so that machines of a job array
//! each render a balanced share and together write every frame once.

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
fn frame_path(pattern: &Path, k: usize) -> Result<PathBuf, String> {
    let text = pattern.to_string_lossy();
    let bad = || {
        format!(
            "-o `{text}` needs one frame number, %d or %0Nd (e.g. frame-%04d.png), for --time-range"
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
    let first = frame_path(&pattern, 0).map_err(Failure::input)?;
    let format = FileFormat::from_path(&first).map_err(Failure::input)?;
    output::check_writable(&first)
        .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", first.display())))?;
    let shard = shard.unwrap_or(Shard::WHOLE);
    // Every frame costs about the same: the balanced split deals them out in turn.
    let mine = shard.pick(&vec![1.0; frames]);
    let mut scene = base.at_time(t0);
    args.apply(&mut scene)?;
    let mut gpu = choose_backend(args, &scene)?;
    let per_pixel = match gpu {
        Some(_) => super::budget::GPU_BYTES_PER_PIXEL,
        None => super::budget::CPU_BYTES_PER_PIXEL,
    };
    let pixels = scene.image.width() as u64 * scene.image.height() as u64;
    super::budget::check_memory(pixels, per_pixel, args.force)?;
    let name = args.scene.display().to_string();
    for (done, &k) in mine.iter().enumerate() {
        let mut scene = base.at_time(t0 + k as f64 / fps);
        args.apply(&mut scene)?;
        let frame = match gpu.as_mut() {
            Some(r) => pollster::block_on(r.render(&name, &scene)).map_err(super::gpu_failure)?,
            None => render_cpu(&scene, true),
        };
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
