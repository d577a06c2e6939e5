//! The `sdf-vao` command line: render, check and probe scene files.
//!
//! Exit codes: 0 success; 1 a failure while rendering or writing; 2 bad input (a scene file,
//! a flag, a path that cannot be read).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use sdf_vao::output::{self, BitDepth, Channel, FileFormat};
use sdf_vao::scene::{ImageSize, Length, SampleCount, Scene};
use sdf_vao::spec::AoMethod;

#[derive(Parser)]
#[command(
    name = "sdf-vao",
    version,
    about = "Raymarch SDF scenes and shade them with volumetric ambient occlusion"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to PNG (8 or 16 bit) or EXR.
    Render(RenderArgs),
    /// Validate scene files; print every error and exit 2 if any file is invalid.
    Check {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Print f, ∇f and the AO of every method at one surface point.
    Probe(ProbeArgs),
    /// List the GPU adapters wgpu finds (honours WGPU_BACKEND=vulkan|gl|...).
    Info,
    /// Render a regression suite and compare it with its golden images.
    Regress(RegressArgs),
    /// Measure error against ground truth and time per frame for every AO variant.
    Sweep(SweepArgs),
    /// Open a live window on a scene; saving the file reloads it (h in the window: keys).
    View(ViewArgs),
}

#[derive(clap::Args)]
struct ViewArgs {
    scene: PathBuf,
    /// Render this many frames, then exit.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    frames: Option<u32>,
    /// With --frames: write the last frame here (PNG or EXR) before exiting.
    #[arg(long, requires = "frames")]
    screenshot: Option<PathBuf>,
    /// Window size WxH, overriding the scene's image size.
    #[arg(long, value_parser = parse_size)]
    size: Option<ImageSize>,
    /// Timed actions, one `SECONDS ACTION` a line: `copy FROM TO`, `screenshot PATH`, `key K`,
    /// `settle` (wait for compare mode's reference), `quit`.
    #[arg(long)]
    script: Option<PathBuf>,
    /// Screenshots include the HUD.
    #[arg(long)]
    hud: bool,
}

#[derive(clap::Args)]
struct SweepArgs {
    scene: PathBuf,
    /// Methods to sweep, comma-separated (default: every method).
    #[arg(long, value_delimiter = ',')]
    methods: Vec<String>,
    /// Sample counts n.
    #[arg(long, value_delimiter = ',', value_parser = parse_samples, default_value = "1,2,4,8,16,32")]
    samples: Vec<SampleCount>,
    /// AO radii R (default: the scene's).
    #[arg(long, value_delimiter = ',', value_parser = parse_radius)]
    radius: Vec<Length>,
    /// Image size WxH.
    #[arg(long, value_parser = parse_size, default_value = "160x120")]
    size: ImageSize,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Frames timed per variant (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    frames: u32,
    /// The output directory.
    #[arg(short, long)]
    output: PathBuf,
    /// Where references are cached (default: $XDG_CACHE_HOME/sdf-vao, else ~/.cache/sdf-vao).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// No progress bars.
    #[arg(short, long)]
    quiet: bool,
    /// Sweep only the volumetric families of this definition of a pipe's free length (volume
    /// or first_hit); default: both.
    #[arg(long)]
    pipes: Option<sdf_vao::spec::PipeDefinition>,
    /// Calibrate the target-error mode: only the default estimator at each n and the
    /// target-error families (capped at the largest n), with calibration.md and .png.
    #[arg(long, conflicts_with = "methods")]
    calibrate: bool,
}

#[derive(clap::Args)]
struct RegressArgs {
    /// The suite: a directory with regress.toml.
    #[arg(default_value = ".")]
    dir: PathBuf,
    /// Which renderers to check: the CPU, the GPU (WGPU_BACKEND), one wgpu backend, or all.
    #[arg(long, value_enum, default_value_t = RegressBackend::Auto)]
    backend: RegressBackend,
    /// Rewrite the goldens of the cases whose CPU render changed or that have none.
    #[arg(long)]
    bless: bool,
    /// Where failing cases leave their pictures.
    #[arg(long, default_value = "regress-out")]
    out: PathBuf,
    /// Threads for the CPU renders (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Also write a JUnit XML report here.
    #[arg(long)]
    junit: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum RegressBackend {
    Cpu,
    Gpu,
    Vulkan,
    Gl,
    /// The CPU, and the GPU when an adapter exists.
    Auto,
    /// The CPU, Vulkan and GL.
    All,
}

#[derive(clap::Args)]
struct RenderArgs {
    scene: PathBuf,
    /// Output file (.png or .exr); default: the scene's name with .png, here.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// AO method, overriding the scene's [ao] method.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Sample count n, overriding the scene.
    #[arg(long, value_parser = parse_samples)]
    samples: Option<SampleCount>,
    /// AO radius R in scene units, overriding the scene.
    #[arg(long, value_parser = parse_radius)]
    radius: Option<Length>,
    /// Image size WxH, overriding the scene, e.g. 800x600.
    #[arg(long, value_parser = parse_size)]
    size: Option<ImageSize>,
    /// Newton steps refining each pipe's Taylor z* (volumetric), 0..=8.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=sdf_vao::spec::MAX_NEWTON_STEPS as i64))]
    newton_steps: Option<u32>,
    /// How the volumetric estimator takes ∂f/∂z.
    #[arg(long, value_enum)]
    derivative: Option<DerivativeArg>,
    /// The disk points of the volumetric and containment estimators.
    #[arg(long, value_enum)]
    sample_set: Option<SampleSetArg>,
    /// How the volumetric estimator normalises the pipes' free lengths.
    #[arg(long, value_enum)]
    normalization: Option<NormalizationArg>,
    /// The direction of the volumetric estimator's pipes.
    #[arg(long, value_enum)]
    axis: Option<AxisArg>,
    /// Interleaved sampling and the depth-aware filter, on or off.
    #[arg(long, value_parser = parse_on_off)]
    interleave: Option<bool>,
    /// Displaced objects' relief as its own height-field factor, on or off.
    #[arg(long, value_parser = parse_on_off)]
    relief_occlusion: Option<bool>,
    /// Chords a side of the exact reference's grid (8..=1024; the GPU's f32 twin takes at most 16).
    #[arg(long, value_parser = clap::value_parser!(u32).range(8..=1024))]
    chords: Option<u32>,
    /// Render animated scenes at this time, in seconds (default 0).
    #[arg(long, value_parser = parse_time, allow_hyphen_values = true)]
    time: Option<f64>,
    /// Write the AO term as grey instead of the shaded image.
    #[arg(long)]
    ao_only: bool,
    /// Bits per PNG channel.
    #[arg(long, default_value_t = 8, value_parser = parse_bit_depth)]
    bit_depth: u8,
    /// No progress bar or notices.
    #[arg(short, long)]
    quiet: bool,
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
    debug: Option<DebugArg>,
}

#[derive(Clone, Copy, ValueEnum)]
enum DebugArg {
    /// The pipes each pixel took, as a share of the cap.
    NMap,
}

/// The pipe definition and model, for render and probe (sweep narrows by `--pipes` alone).
#[derive(clap::Args, Clone)]
struct PipeArgs {
    /// Which part of each pipe's chord counts as open: volume (Eq. 6) or first_hit.
    #[arg(long)]
    pipes: Option<sdf_vao::spec::PipeDefinition>,
    /// How the volumetric estimator finds each pipe's free part: taylor (the paper's one step),
    /// segments, certified, adaptive or march.
    #[arg(long)]
    pipe_model: Option<sdf_vao::spec::PipeModel>,
    /// The pipe model's budget: segments (1..=8), subdivision depth (certified 0..=4, adaptive
    /// 1..=4) or evaluations (march, 2..=32); default: the model's own.
    #[arg(long)]
    pipe_steps: Option<u32>,
    /// The target-error mode: pipes are added from a progressive set, 4 at a time and --samples
    /// at most, until the volumetric estimate's error estimate is at most E, in (0, 1); none
    /// where the free ball about the tangent sphere's centre leaves at most E unseen.
    #[arg(long, value_parser = parse_target_error)]
    target_error: Option<f64>,
}

impl PipeArgs {
    /// Overrides the scene's settings; a budget the model does not take is an input error.
    fn apply(&self, ao: &mut sdf_vao::scene::AoSettings) -> Result<(), Failure> {
        if let Some(p) = self.pipes {
            ao.pipes = p;
        }
        if let Some(m) = self.pipe_model {
            ao.set_pipe_model(m);
        }
        if let Some(k) = self.pipe_steps {
            ao.pipe_steps = Some(k);
        }
        if let Some(e) = self.target_error {
            ao.target_error = Some(e);
        }
        ao.check_pipe_steps()
            .map_err(|m| Failure::input(format!("--pipe-steps: {m}")))
    }
}

#[derive(clap::Args)]
struct ProbeArgs {
    scene: PathBuf,
    /// The surface point, X,Y,Z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    point: DVec3,
    /// The outward normal there, NX,NY,NZ (normalised here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    normal: DVec3,
    #[arg(long, value_parser = parse_radius)]
    radius: Option<Length>,
    #[arg(long, value_parser = parse_samples)]
    samples: Option<SampleCount>,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pipes: PipeArgs,
}

#[derive(Clone, Copy, ValueEnum)]
enum Backend {
    Cpu,
    Gpu,
    /// The GPU when an adapter exists, else the CPU.
    Auto,
}

#[derive(Clone, Copy, ValueEnum)]
enum DerivativeArg {
    Central,
    Forward,
    /// Dual numbers: exact, and f(q) comes with it.
    Analytic,
}

#[derive(Clone, Copy, ValueEnum)]
enum NormalizationArg {
    Wis,
    Analytic,
}

#[derive(Clone, Copy, ValueEnum)]
enum AxisArg {
    View,
    Normal,
    Up,
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" | "true" => Ok(true),
        "off" | "false" => Ok(false),
        _ => Err(format!("`{s}` is not on or off")),
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum SampleSetArg {
    Poisson,
    Random,
    Spiral,
    Progressive,
}

#[derive(Clone, Copy, ValueEnum)]
enum Method {
    Volumetric,
    Containment,
    Raytraced,
    Exact,
    /// Quilez's 5-tap normal march (spelled as in scene files).
    #[value(name = "normal_march")]
    NormalMarch,
    /// Crytek's screen-space AO (Mittring 2007).
    Crytek,
    /// The paper's z-buffer VAO.
    Zbuffer,
    None,
}

impl From<Method> for AoMethod {
    fn from(m: Method) -> Self {
        match m {
            Method::Volumetric => AoMethod::Volumetric,
            Method::Containment => AoMethod::Containment,
            Method::Raytraced => AoMethod::Raytraced,
            Method::Exact => AoMethod::Exact,
            Method::NormalMarch => AoMethod::NormalMarch,
            Method::Crytek => AoMethod::Crytek,
            Method::Zbuffer => AoMethod::ZBuffer,
            Method::None => AoMethod::None,
        }
    }
}

fn parse_target_error(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(e) if e > 0.0 && e < 1.0 => Ok(e),
        _ => Err(format!("`{s}` is not a number strictly between 0 and 1")),
    }
}

fn parse_radius(s: &str) -> Result<Length, String> {
    let r: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    Length::new(r).map_err(|m| format!("the radius {m}"))
}

fn parse_samples(s: &str) -> Result<SampleCount, String> {
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    SampleCount::new(n).map_err(|m| format!("the sample count {m}"))
}

fn parse_size(s: &str) -> Result<ImageSize, String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not a size: write WxH, e.g. 800x600"))?;
    let side = |v: &str| {
        v.trim()
            .parse::<u32>()
            .map_err(|_| format!("`{v}` in `{s}` is not a whole number of pixels"))
    };
    ImageSize::new(side(w)?, side(h)?)
}

fn parse_time(s: &str) -> Result<f64, String> {
    let t: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number of seconds"))?;
    if t.is_finite() && t.abs() <= 1e9 {
        Ok(t)
    } else {
        Err(format!("the time {s} must be finite and within ±1e9 s"))
    }
}

fn parse_bit_depth(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("bit depth must be 8 or 16, found {s}")),
    }
}

fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!(
            "`{s}` is not X,Y,Z: give three comma-separated numbers"
        ));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(&parts) {
        let x: f64 = p
            .trim()
            .parse()
            .map_err(|_| format!("`{p}` is not a number"))?;
        if !x.is_finite() {
            return Err(format!("`{p}` is not finite"));
        }
        *slot = x;
    }
    Ok(DVec3::from_array(v))
}

/// A failure with its exit code.
struct Failure {
    code: u8,
    message: String,
}

impl Failure {
    fn input(message: impl Into<String>) -> Self {
        Self {
            code: 2,
            message: message.into(),
        }
    }
    fn runtime(message: impl Into<String>) -> Self {
        Self {
            code: 1,
            message: message.into(),
        }
    }
}

fn load(path: &Path) -> Result<Scene, Failure> {
    sdf_vao::files::load_scene(path).map_err(|e| Failure::input(e.to_string()))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => render(args),
        Command::Check { scenes } => check(&scenes),
        Command::Probe(args) => probe(args),
        Command::Info => info(),
        Command::Regress(args) => regress(args),
        Command::Sweep(args) => sweep(args),
        Command::View(args) => view(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            if !f.message.is_empty() {
                eprintln!("{}", f.message);
            }
            ExitCode::from(f.code)
        }
    }
}

fn check(paths: &[PathBuf]) -> Result<(), Failure> {
    let mut bad = 0;
    for p in paths {
        match load(p) {
            Ok(_) => println!("{}: ok", p.display()),
            Err(f) => {
                eprintln!("{}", f.message);
                bad += 1;
            }
        }
    }
    if bad > 0 {
        return Err(Failure::input(""));
    }
    Ok(())
}

fn render(args: RenderArgs) -> Result<(), Failure> {
    let mut scene = load(&args.scene)?;
    if let Some(t) = args.time {
        scene = scene.at_time(t);
    }
    if let Some(m) = args.method {
        scene.ao.method = m.into();
    }
    if let Some(n) = args.samples {
        scene.ao.samples = n;
    }
    if let Some(r) = args.radius {
        scene.ao.radius = r;
    }
    if let Some(size) = args.size {
        scene.image = size;
    }
    if let Some(k) = args.newton_steps {
        scene.ao.newton_steps = k;
    }
    if let Some(d) = args.derivative {
        scene.ao.derivative = match d {
            DerivativeArg::Central => sdf_vao::spec::Derivative::Central,
            DerivativeArg::Forward => sdf_vao::spec::Derivative::Forward,
            DerivativeArg::Analytic => sdf_vao::spec::Derivative::Analytic,
        };
    }
    if let Some(n) = args.normalization {
        scene.ao.normalization = match n {
            NormalizationArg::Wis => sdf_vao::spec::Normalization::Wis,
            NormalizationArg::Analytic => sdf_vao::spec::Normalization::Analytic,
        };
    }
    if let Some(a) = args.axis {
        scene.ao.axis = match a {
            AxisArg::View => sdf_vao::spec::Axis::View,
            AxisArg::Normal => sdf_vao::spec::Axis::Normal,
            AxisArg::Up => sdf_vao::spec::Axis::Up,
        };
    }
    if let Some(on) = args.interleave {
        scene.ao.interleave = on;
    }
    if let Some(on) = args.relief_occlusion {
        scene.ao.relief_occlusion = on;
    }
    if let Some(c) = args.chords {
        scene.ao.chords = c;
    }
    if let Some(s) = args.sample_set {
        scene.ao.sample_set = match s {
            SampleSetArg::Poisson => sdf_vao::spec::SampleSetKind::Poisson,
            SampleSetArg::Random => sdf_vao::spec::SampleSetKind::Random,
            SampleSetArg::Spiral => sdf_vao::spec::SampleSetKind::Spiral,
            SampleSetArg::Progressive => sdf_vao::spec::SampleSetKind::Progressive,
        };
    }
    args.pipes.apply(&mut scene.ao)?;
    if args.debug.is_some() {
        if scene.ao.method != AoMethod::Volumetric {
            return Err(Failure::input(format!(
                "--debug n-map maps the volumetric estimator's pipes; the method is {}",
                scene.ao.method.name()
            )));
        }
        scene.ao.debug_pipes = true;
        // The map shows each pixel's own count, not the filter's blend of its neighbours'.
        scene.ao.interleave = false;
    }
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
    let scene_name = args.scene.display().to_string();
    let mut gpu = match args.backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(open_gpu().map_err(|e| Failure::runtime(e.to_string()))?),
        Backend::Auto if !sdf_vao::codegen::gpu_supports(scene.ao.method) => {
            notice(
                &args,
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
                notice(&args, &format!("{e}; rendering on the CPU"));
                None
            }
        },
    };
    let start = Instant::now();
    let frame = match gpu.as_mut() {
        Some(r) => pollster::block_on(r.render(&scene_name, &scene))
            .map_err(|e| Failure::runtime(e.to_string()))?,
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
            "non-finite values: raymarch {}, ao {}, interleave {}, shade {}",
            n.raymarch, n.ao, n.interleave, n.shade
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

fn notice(args: &RenderArgs, message: &str) {
    if !args.quiet {
        eprintln!("note: {message}");
    }
}

fn open_gpu() -> Result<sdf_vao::gpu::GpuRenderer, sdf_vao::gpu::GpuError> {
    let context = pollster::block_on(sdf_vao::gpu::GpuContext::new(
        sdf_vao::gpu::backends_from_env(),
    ))?;
    Ok(sdf_vao::gpu::GpuRenderer::new(context))
}

fn print_timings(
    gpu: Option<&mut sdf_vao::gpu::GpuRenderer>,
    scene_name: &str,
    scene: &Scene,
    frames: usize,
) -> Result<(), Failure> {
    match gpu {
        Some(r) => {
            let (t, source) = pollster::block_on(r.time_passes(scene_name, scene, frames))
                .map_err(|e| Failure::runtime(e.to_string()))?;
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
            for (name, ms) in [
                ("raymarch", t.raymarch),
                ("ao", t.ao),
                ("interleave", t.interleave),
                ("shade", t.shade),
            ] {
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

fn render_cpu(scene: &Scene, quiet: bool) -> sdf_vao::Frame {
    let total = scene.image.width() as u64 * scene.image.height() as u64;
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

fn write_frame(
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
fn pipes_heat_map(frame: &sdf_vao::Frame) -> Result<Vec<u8>, String> {
    let lut = sdf_vao::present::magma();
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

fn regress(args: RegressArgs) -> Result<(), Failure> {
    use sdf_vao::regress::{self, Backend as B};
    let suite = regress::Suite::load(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
    let backends = match args.backend {
        RegressBackend::Cpu => vec![B::Cpu],
        RegressBackend::Gpu => vec![B::Gpu],
        RegressBackend::Vulkan => vec![B::Vulkan],
        RegressBackend::Gl => vec![B::Gl],
        RegressBackend::Auto => vec![B::Cpu, B::Gpu],
        RegressBackend::All => vec![B::Cpu, B::Vulkan, B::Gl],
    };
    let jobs = args.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |j| j as usize,
    );
    let options = regress::Options {
        backends,
        bless: args.bless,
        out_dir: args.out.clone(),
        jobs,
    };
    let report = regress::run(&suite, &options).map_err(|e| Failure::input(e.to_string()))?;
    for (name, status) in &report.blessed {
        println!("blessed {name} ({status})");
    }
    print!("{}", regress::table(&report));
    let explicit_gpu = !matches!(args.backend, RegressBackend::Auto | RegressBackend::Cpu);
    for (backend, why) in &report.skipped {
        eprintln!("note: skipped the {} backend: {why}", backend.name());
    }
    if let Some(path) = &args.junit {
        let xml = regress::junit_xml(&report, &args.dir.display().to_string());
        output::write_atomic(path, xml.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write `{}`: {e}", path.display())))?;
    }
    if !report.passed() || (explicit_gpu && !report.skipped.is_empty()) {
        return Err(Failure::runtime(""));
    }
    Ok(())
}

fn info() -> Result<(), Failure> {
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

fn probe(args: ProbeArgs) -> Result<(), Failure> {
    let mut scene = load(&args.scene)?;
    if let Some(r) = args.radius {
        scene.ao.radius = r;
    }
    if let Some(n) = args.samples {
        scene.ao.samples = n;
    }
    args.pipes.apply(&mut scene.ao)?;
    let normal = args
        .normal
        .try_normalize()
        .ok_or_else(|| Failure::input("--normal must be a non-zero vector"))?;
    let report = sdf_vao::probe::probe(&scene, args.point, normal);
    if args.json {
        println!("{}", report.to_json());
    } else {
        let g = report.gradient;
        println!("f = {:.6}", report.f);
        println!(
            "gradient = [{:.6}, {:.6}, {:.6}] (|∇f| = {:.6})",
            g.x,
            g.y,
            g.z,
            g.length()
        );
        println!(
            "R = {}, n = {}, membership = {}, pipes = {}, pipe model = {} (steps {})",
            scene.ao.radius,
            scene.ao.samples,
            scene.ao.membership.name(),
            scene.ao.pipes,
            scene.ao.pipe_model,
            scene.ao.pipe_steps()
        );
        if let Some((e, n, se)) = report.target {
            println!(
                "target error {e}: volumetric (wis, normal axis) took {n} of {} pipes, standard error {se:.4}",
                scene.ao.samples
            );
        }
        for (name, v) in [
            ("volumetric (wis, normal axis)", report.volumetric),
            (
                "volumetric (analytic, normal axis)",
                report.volumetric_analytic,
            ),
            ("volumetric (wis, view axis)", report.volumetric_view),
            ("containment", report.containment),
            ("raytraced", report.raytraced),
            ("exact", report.exact),
            ("normal march (Quilez, 5 taps)", report.normal_march),
        ] {
            println!("{name:<36} {v:.4}");
        }
    }
    Ok(())
}

/// Progress bars for the sweep's phases, on a terminal only.
struct SweepBars {
    bar: std::sync::Mutex<Option<ProgressBar>>,
    show: bool,
}

impl sdf_vao::sweep::Progress for SweepBars {
    fn start(&self, phase: &str, total: u64) {
        if !self.show {
            return;
        }
        let bar = ProgressBar::new(total);
        // The template is a constant, so it always parses; without it the bar keeps its default.
        if let Ok(style) =
            ProgressStyle::with_template("{msg:>16} [{bar:40}] {pos}/{len} ({eta} left)")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_message(phase.to_string());
        if let Ok(mut slot) = self.bar.lock() {
            *slot = Some(bar);
        }
    }
    fn advance(&self, n: u64) {
        if let Ok(slot) = self.bar.lock()
            && let Some(b) = slot.as_ref()
        {
            b.inc(n);
        }
    }
    fn finish(&self) {
        if let Ok(mut slot) = self.bar.lock()
            && let Some(b) = slot.take()
        {
            b.finish_and_clear();
        }
    }
}

fn default_cache_dir() -> PathBuf {
    match (std::env::var_os("XDG_CACHE_HOME"), std::env::var_os("HOME")) {
        (Some(x), _) if !x.is_empty() => PathBuf::from(x).join("sdf-vao"),
        (_, Some(h)) if !h.is_empty() => PathBuf::from(h).join(".cache").join("sdf-vao"),
        _ => PathBuf::from(".sdf-vao-cache"),
    }
}

fn sweep(args: SweepArgs) -> Result<(), Failure> {
    use sdf_vao::sweep;
    let mut scene = load(&args.scene)?;
    scene.image = args.size;
    let known = sweep::method_names();
    for m in &args.methods {
        if !known.contains(&m.as_str()) {
            return Err(Failure::input(format!(
                "unknown method `{m}` in --methods; the sweep knows: {}",
                known.join(", ")
            )));
        }
    }
    let families: Vec<sweep::Family> = if args.calibrate {
        sweep::calibration::families(args.pipes)
    } else {
        sweep::families(args.pipes)
            .into_iter()
            .filter(|f| {
                args.methods.is_empty() || args.methods.iter().any(|m| m == f.method.name())
            })
            .collect()
    };
    let radii = if args.radius.is_empty() {
        vec![scene.ao.radius]
    } else {
        args.radius.clone()
    };
    let options = sweep::Options {
        families,
        samples: args.samples.clone(),
        radii,
        frames: args.frames,
        // The calibration reads errors, pipes and times; the evaluation count costs a CPU
        // render of every variant.
        count_evals: !args.calibrate,
        cache_dir: args.cache.clone().unwrap_or_else(default_cache_dir),
    };
    let mut gpu = match args.backend {
        Backend::Cpu => None,
        Backend::Gpu => Some(open_gpu().map_err(|e| Failure::runtime(e.to_string()))?),
        Backend::Auto => match open_gpu() {
            Ok(r) => Some(r),
            Err(e) => {
                if !args.quiet {
                    eprintln!("note: {e}; sweeping on the CPU");
                }
                None
            }
        },
    };
    let mut renderer = match gpu.as_mut() {
        Some(g) => sweep::Renderer::Gpu(g),
        None => sweep::Renderer::Cpu,
    };
    let bars = SweepBars {
        bar: std::sync::Mutex::new(None),
        show: !args.quiet && std::io::stderr().is_terminal(),
    };
    let scene_name = args.scene.display().to_string();
    let result = sweep::run(&scene_name, &scene, &options, &mut renderer, &bars)
        .map_err(Failure::runtime)?;
    let written = result.write(&args.output).map_err(Failure::runtime)?;
    if !args.quiet {
        eprintln!(
            "swept {} variants of {} on {} ({} references computed, the rest from {}); wrote:",
            result.outcomes.len(),
            scene_name,
            result.renderer,
            result.references_computed,
            options.cache_dir.display()
        );
        for p in written {
            eprintln!("  {}", p.display());
        }
    }
    Ok(())
}

fn view(args: ViewArgs) -> Result<(), Failure> {
    // A bad scene file is bad input before any window opens.
    load(&args.scene)?;
    if let Some(p) = &args.screenshot {
        FileFormat::from_path(p).map_err(Failure::input)?;
    }
    let script = match &args.script {
        None => Vec::new(),
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                Failure::input(format!("cannot read script `{}`: {e}", p.display()))
            })?;
            let folder = p.parent().unwrap_or(Path::new("."));
            sdf_vao::viewer::parse_script(&text, folder).map_err(Failure::input)?
        }
    };
    sdf_vao::viewer::run(sdf_vao::viewer::ViewOptions {
        scene: args.scene,
        script,
        frames: args.frames,
        screenshot: args.screenshot,
        size: args.size,
        hud: args.hud,
    })
    .map_err(Failure::runtime)
}
