//! `sdf-vao render`: one scene file to PNG or EXR, on the GPU or the CPU, with its flags
//! overriding the scene's `[ao]`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use super::{
    Backend, Failure, PipeArgs, load, open_gpu, option, parse_bit_depth, parse_on_off,
    parse_radius, parse_samples, parse_size, parse_sun_angle, parse_time,
};
use sdf_vao::contract::{
    AoMethod, Axis, Decorrelation, Denoise, Derivative, Normalization, SampleSetKind,
};
use sdf_vao::output::{self, BitDepth, Channel, FileFormat};
use sdf_vao::scene::{ImageSize, Length, SampleCount, Scene};

#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    pub(crate) scene: PathBuf,
    /// Output file (.png or .exr); default: the scene's name with .png, here.
    #[arg(short, long)]
    pub(crate) output: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// AO method, overriding the scene's [ao] method.
    #[arg(long, value_parser = option::<AoMethod>(&AoMethod::NAMES))]
    method: Option<AoMethod>,
    /// Sample count n, overriding the scene.
    #[arg(long, value_parser = parse_samples, allow_negative_numbers = true)]
    samples: Option<SampleCount>,
    /// AO radius R in scene units, overriding the scene.
    #[arg(long, value_parser = parse_radius, allow_negative_numbers = true)]
    radius: Option<Length>,
    /// The sun's angular diameter in degrees (0..=20; 0: hard shadows), overriding the scene's
    /// sun.angle; the scene needs a sun.
    #[arg(long, value_parser = parse_sun_angle, allow_negative_numbers = true)]
    sun_angle: Option<f64>,
    /// Image size WxH, overriding the scene, e.g. 800x600.
    #[arg(long, value_parser = parse_size)]
    size: Option<ImageSize>,
    /// Newton steps refining each pipe's Taylor z* (volumetric), 0..=8.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=sdf_vao::contract::MAX_NEWTON_STEPS as i64))]
    newton_steps: Option<u32>,
    /// How the volumetric estimator takes ∂f/∂z.
    #[arg(long, value_parser = option::<Derivative>(&Derivative::NAMES))]
    derivative: Option<Derivative>,
    /// The disk points of the volumetric and containment estimators.
    #[arg(long, value_parser = option::<SampleSetKind>(&SampleSetKind::NAMES))]
    sample_set: Option<SampleSetKind>,
    /// How the volumetric estimator normalises the pipes' free lengths.
    #[arg(long, value_parser = option::<Normalization>(&Normalization::NAMES))]
    normalization: Option<Normalization>,
    /// The direction of the volumetric estimator's pipes.
    #[arg(long, value_parser = option::<Axis>(&Axis::NAMES))]
    axis: Option<Axis>,
    /// How each pixel's samples are turned and shifted: none (one set for all), tile4 (the
    /// paper's interleaved sampling) or per_pixel.
    #[arg(long, value_parser = option::<Decorrelation>(&Decorrelation::NAMES))]
    decorrelation: Option<Decorrelation>,
    /// The filter of the AO term: none, box4 (the paper's) or edge_aware.
    #[arg(long, value_parser = option::<Denoise>(&Denoise::NAMES))]
    denoise: Option<Denoise>,
    /// Average K frames, each with the next frame index of the per-pixel pattern (1..=1024).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=sdf_vao::contract::MAX_ACCUMULATE as i64))]
    accumulate: Option<u32>,
    /// Displaced objects' relief as its own height-field factor, on or off.
    #[arg(long, value_parser = parse_on_off)]
    relief_occlusion: Option<bool>,
    /// Chords a side of the exact reference's grid (8..=1024; the GPU's f32 twin takes at most 16).
    #[arg(long, value_parser = |s: &str| sdf_vao::scene::ChordCount::new(s.trim().parse().map_err(|_| format!("`{s}` is not a whole number"))?))]
    chords: Option<sdf_vao::scene::ChordCount>,
    /// Render animated scenes at this time, in seconds (default 0).
    #[arg(long, value_parser = parse_time, allow_hyphen_values = true)]
    time: Option<f64>,
    /// Render the frames of T0:T1 seconds (T1 excluded) at --fps, each to -o with its number
    /// (%04d), e.g. -o frame-%04d.png; or all of them to one animated -o anim.gif, .apng,
    /// .mp4 or .webm (the last two through ffmpeg).
    #[arg(long, value_parser = super::parse_time_range, allow_hyphen_values = true, conflicts_with = "time")]
    time_range: Option<(f64, f64)>,
    /// Frames a second of --time-range.
    #[arg(long, default_value_t = 24.0, value_parser = super::parse_fps, requires = "time_range")]
    fps: f64,
    /// With --time-range: render shard I of N of the frames (I from 0); `env` takes it from
    /// SDF_VAO_SHARD, a Slurm array or a Kubernetes indexed Job.
    #[arg(long, value_parser = super::parse_shard, requires = "time_range")]
    shard: Option<sdf_vao::shard::Shard>,
    /// Write the AO term as grey instead of the shaded image.
    #[arg(long)]
    pub(crate) ao_only: bool,
    /// Bits per PNG channel.
    #[arg(long, default_value_t = 8, value_parser = parse_bit_depth)]
    pub(crate) bit_depth: u8,
    /// No progress bar or notices.
    #[arg(short, long)]
    pub(crate) quiet: bool,
    /// Render even where the memory estimate is over what the machine has free.
    #[arg(long)]
    pub(crate) force: bool,
    /// Print milliseconds per pass, the median of --frames frames.
    #[arg(long)]
    timings: bool,
    /// Count the NaN and infinite values every pass produced, print them, and exit 1 if any.
    #[arg(long)]
    check_finite: bool,
    /// Frames to time with --timings.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    frames: u32,
    #[command(flatten)]
    pipes: PipeArgs,
    /// `n-map`: write a heat map of the pipes the target-error mode took per pixel (magma, 0
    /// to --samples) instead of the image.
    #[arg(long, value_enum)]
    pub(crate) debug: Option<DebugArg>,
}

impl RenderArgs {
    /// The frames asked for by `--time-range`, or None for one picture.
    pub(crate) fn sequence(&self) -> Option<Sequence> {
        self.time_range.map(|range| (range, self.fps, self.shard))
    }

    /// The flags that override the scene: its image size and its `[ao]` settings.
    pub(crate) fn apply(&self, scene: &mut Scene) -> Result<(), Failure> {
        if let Some(size) = self.size {
            scene.image = size;
        }
        if let Some(angle) = self.sun_angle {
            match scene.lighting.sun.as_mut() {
                Some(sun) => sun.angle = angle,
                None => {
                    return Err(Failure::input(
                        "--sun-angle sets the sun's angle, and the scene has no [lighting] sun",
                    ));
                }
            }
        }
        let mut o = sdf_vao::scene::AoOverrides {
            method: self.method,
            samples: self.samples,
            radius: self.radius,
            chords: self.chords,
            newton_steps: self.newton_steps,
            derivative: self.derivative,
            normalization: self.normalization,
            axis: self.axis,
            decorrelation: self.decorrelation,
            denoise: self.denoise,
            accumulate: self.accumulate,
            relief_occlusion: self.relief_occlusion,
            sample_set: self.sample_set,
            ..Default::default()
        };
        self.pipes.overrides(&mut o);
        let ao = &mut scene.ao;
        if self.debug.is_some() {
            let method = o.method.unwrap_or(ao.method);
            if method != AoMethod::Volumetric {
                return Err(Failure::input(format!(
                    "--debug n-map maps the volumetric estimator's pipes; the method is {}",
                    method.name()
                )));
            }
            // The map shows each pixel's own count: the contract leaves out the filter.
            ao.debug_pipes = true;
        }
        o.apply(ao).map_err(super::flag_error)
    }
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum DebugArg {
    /// The pipes each pixel took, as a share of the cap.
    NMap,
}

/// An animation's frames (`--time-range`): its range, fps and shard.
pub(crate) type Sequence = ((f64, f64), f64, Option<sdf_vao::shard::Shard>);

/// One picture (`render` without `--time-range`; main.rs sends that to `sequence`).
pub(crate) fn render(args: RenderArgs) -> Result<(), Failure> {
    let mut scene = load(&args.scene)?;
    if let Some(t) = args.time {
        scene = scene.at_time(t);
    }
    args.apply(&mut scene)?;
    let out = match args.output.clone() {
        Some(p) => p,
        None => PathBuf::from(format!(
            "{}.png",
            args.scene
                .file_stem()
                .map_or("render".into(), |s| s.to_string_lossy())
        )),
    };
    let format = FileFormat::from_path(&out).map_err(Failure::input)?;
    output::check_writable(&out)
        .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", out.display())))?;
    let scene_name = args.scene.display().to_string();
    let mut gpu = choose_backend(&args, &scene)?;
    let per_pixel = match gpu {
        Some(_) => super::budget::GPU_BYTES_PER_PIXEL,
        None => super::budget::CPU_BYTES_PER_PIXEL,
    };
    let pixels = scene.image.width() as u64 * scene.image.height() as u64;
    super::budget::check_memory(pixels, per_pixel, args.force)?;
    let start = Instant::now();
    let frame = match gpu.as_mut() {
        Some(r) => pollster::block_on(r.render(&scene_name, &scene)).map_err(super::gpu_failure)?,
        None => render_cpu(&scene, args.quiet),
    };
    let elapsed = start.elapsed();
    write_frame(&frame, &args, format, &out)?;
    if !args.quiet {
        let backend = match &gpu {
            Some(r) => format!(
                "gpu: {} ({:?})",
                r.context.info.name, r.context.info.backend
            ),
            None => "cpu".to_string(),
        };
        eprintln!(
            "wrote {} ({}x{}, {}, {backend}, {:.2} s)",
            out.display(),
            frame.width,
            frame.height,
            scene.ao.method.name(),
            elapsed.as_secs_f64()
        );
    }
    if args.check_finite {
        let n = frame.non_finite;
        println!(
            "non-finite values: raymarch {}, ao {}, denoise {}, shade {}",
            n.raymarch, n.ao, n.denoise, n.shade
        );
        if n.total() > 0 {
            return Err(Failure::runtime("the render produced non-finite values"));
        }
    }
    if args.timings {
        print_timings(gpu.as_mut(), &scene_name, &scene, args.frames as usize)?;
    }
    Ok(())
}

/// The renderer `--backend` asks for: the GPU, the CPU, or the GPU where one exists and the
/// method runs on it.
pub(crate) fn choose_backend(
    args: &RenderArgs,
    scene: &Scene,
) -> Result<Option<sdf_vao::gpu::GpuRenderer>, Failure> {
    Ok(match args.backend {
        Backend::Cpu => None,
        Backend::Gpu => {
            if let Some(why) =
                sdf_vao::contract::capability::gpu_refusal(scene.ao.method, scene.ao.chords)
            {
                return Err(Failure::input(gpu_refusal_located(args, scene, why)));
            }
            Some(open_gpu().map_err(|e| Failure::runtime(e.to_string()))?)
        }
        Backend::Auto if !sdf_vao::contract::capability::gpu_supports(scene.ao.method) => {
            notice(
                args,
                &format!(
                    "{} runs on the CPU only (f64 reference)",
                    scene.ao.method.name()
                ),
            );
            None
        }
        Backend::Auto => match open_gpu() {
            Ok(r) => Some(r),
            Err(e) => {
                notice(args, &format!("{e}; rendering on the CPU"));
                None
            }
        },
    })
}

/// The GPU's refusal of the scene's settings, said where they came from: the flag that set the
/// chords or the method, else the scene file's line (its `chords`, or its `method` when the
/// chords are the default), else the refusal alone.
fn gpu_refusal_located(args: &RenderArgs, scene: &Scene, why: String) -> String {
    if let Some(k) = args.chords {
        return format!("--chords {}: {why}; use --backend cpu", k.get());
    }
    if let Some(m) = args.method {
        return format!("--method {}: {why}; use --backend cpu", m.name());
    }
    let why = format!("{why}; use --backend cpu");
    ["ao.chords", "ao.method"]
        .iter()
        .find_map(|key| scene.origin.locate(key, why.clone()))
        .map_or(why, |e| e.to_string())
}

pub(crate) fn notice(args: &RenderArgs, message: &str) {
    if !args.quiet {
        eprintln!("note: {message}");
    }
}

pub(crate) fn print_timings(
    gpu: Option<&mut sdf_vao::gpu::GpuRenderer>,
    scene_name: &str,
    scene: &Scene,
    frames: usize,
) -> Result<(), Failure> {
    match gpu {
        Some(r) => {
            let (t, source) = pollster::block_on(r.time_passes(scene_name, scene, frames))
                .map_err(super::gpu_failure)?;
            let how = match source {
                sdf_vao::gpu::TimingSource::Timestamps => "GPU timestamp queries",
                sdf_vao::gpu::TimingSource::WallClock => {
                    "wall time from submit to completion, pass by pass"
                }
            };
            println!(
                "timings ({}x{}, median of {frames} frames, {how}):",
                scene.image.width(),
                scene.image.height()
            );
            for (name, ms) in t.passes() {
                println!("  {name:<11} {ms:9.3} ms");
            }
            println!("  {:<11} {:9.3} ms", "total", t.total());
        }
        None => {
            let mut all: Vec<f64> = (0..frames)
                .map(|_| {
                    let start = Instant::now();
                    sdf_vao::cpu::render(scene, &|_| {});
                    start.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            all.sort_by(f64::total_cmp);
            println!(
                "timings ({}x{}, median of {frames} frames, CPU wall time; the CPU fuses the passes):",
                scene.image.width(),
                scene.image.height()
            );
            println!("  {:<11} {:9.3} ms", "total", all[all.len() / 2]);
        }
    }
    Ok(())
}

pub(crate) fn render_cpu(scene: &Scene, quiet: bool) -> sdf_vao::Frame {
    // Every accumulated frame's AO pass reports its pixels.
    let total =
        scene.image.width() as u64 * scene.image.height() as u64 * scene.ao.accumulate as u64;
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    // The template is a constant, so it always parses; without it the bar keeps its default.
    if let Ok(style) =
        ProgressStyle::with_template("{spinner} rendering [{bar:40}] {percent}% ({eta} left)")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    let show = !quiet && std::io::stderr().is_terminal();
    let start = Instant::now();
    let shown = std::sync::atomic::AtomicBool::new(false);
    let progress = |n: u64| {
        bar.inc(n);
        // Only renders longer than about a second get a bar.
        if show
            && start.elapsed() > Duration::from_secs(1)
            && !shown.swap(true, std::sync::atomic::Ordering::Relaxed)
        {
            bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    };
    let frame = sdf_vao::cpu::render(scene, &progress);
    bar.finish_and_clear();
    frame
}

pub(crate) fn write_frame(
    frame: &sdf_vao::Frame,
    args: &RenderArgs,
    format: FileFormat,
    out: &Path,
) -> Result<(), Failure> {
    if args.debug.is_some() {
        let bytes = pipes_heat_map(frame).map_err(Failure::runtime)?;
        return output::write_atomic(out, &bytes)
            .map_err(|e| Failure::runtime(format!("cannot write `{}`: {e}", out.display())));
    }
    let channel = if args.ao_only {
        Channel::AoOnly
    } else {
        Channel::Color
    };
    let depth = if args.bit_depth == 16 {
        BitDepth::Sixteen
    } else {
        BitDepth::Eight
    };
    let bytes = output::encode(frame, channel, format, depth).map_err(Failure::runtime)?;
    output::write_atomic(out, &bytes)
        .map_err(|e| Failure::runtime(format!("cannot write `{}`: {e}", out.display())))
}

/// The PNG of `--debug n-map`: each hit pixel's share of the pipes (the AO channel of a
/// `debug_pipes` frame) on FLIP's magma ramp, 0 black to all of them white-yellow; misses black.
pub(crate) fn pipes_heat_map(frame: &sdf_vao::Frame) -> Result<Vec<u8>, String> {
    let lut = sdf_vao::magma::magma();
    let px: Vec<u8> = (0..frame.ao.len())
        .flat_map(|i| {
            if frame.hit(i) {
                let t = frame.ao[i].clamp(0.0, 1.0);
                lut[((t * 255.0 + 0.5) as usize).min(lut.len() - 1)]
            } else {
                [0, 0, 0]
            }
        })
        .collect();
    let img = image::RgbImage::from_raw(frame.width, frame.height, px).ok_or("frame size")?;
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png)
        .map_err(|e| format!("cannot encode the map: {e}"))?;
    Ok(bytes.into_inner())
}
