//! What the subcommands share: exit codes, loading a scene, opening the GPU, the pipe flags
//! and the value parsers of sizes, counts, lengths and the scene's option enums.

pub mod animation;
pub mod budget;
pub mod check;
pub mod info;
pub mod interrupt;
pub mod probe;
pub mod regress;
pub mod render;
pub mod runtime_dir;
pub mod sequence;
pub mod sweep;
pub mod view;

use std::path::Path;

use clap::ValueEnum;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use glam::DVec3;

use sdf_vao::scene::{ImageSize, Length, SampleCount, Scene};

pub(crate) struct Failure {
    pub(crate) code: u8,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn input(message: impl Into<String>) -> Self {
        Self {
            code: 2,
            message: message.into(),
        }
    }
    pub(crate) fn runtime(message: impl Into<String>) -> Self {
        Self {
            code: 1,
            message: message.into(),
        }
    }
}

/// Loads a scene, with a progress bar on a terminal where its height maps take long to bake.
pub(crate) fn load(path: &Path) -> Result<Scene, Failure> {
    let bar = BakeBar(indicatif::ProgressBar::hidden());
    let scene = sdf_vao::files::load_scene_with_progress(path, &bar)
        .map_err(|e| Failure::input(e.to_string()));
    bar.0.finish_and_clear();
    scene
}

/// Samples times octaves of noise above which a bake gets a bar: about 1.5 s on this
/// project's 2-core machine, where four 4096² maps of 12 octaves (805 million) take 23 s.
const BAKE_SHOWN: u64 = 50_000_000;

struct BakeBar(indicatif::ProgressBar);

impl sdf_vao::scene::BakeProgress for BakeBar {
    fn start(&self, total: u64) {
        use std::io::IsTerminal;
        if total < BAKE_SHOWN || !std::io::stderr().is_terminal() {
            return;
        }
        self.0.set_length(total);
        // The template is a constant, so it always parses; without it the bar keeps its default.
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "baking height maps [{bar:40}] {percent}% ({eta} left)",
        ) {
            self.0.set_style(style.progress_chars("=> "));
        }
        self.0
            .set_draw_target(indicatif::ProgressDrawTarget::stderr());
    }

    fn advance(&self, n: u64) {
        self.0.inc(n);
    }
}

pub(crate) fn open_gpu() -> Result<sdf_vao::gpu::GpuRenderer, sdf_vao::gpu::GpuError> {
    let context = pollster::block_on(sdf_vao::gpu::GpuContext::new(
        sdf_vao::gpu::backends_from_env(),
    ))?;
    Ok(sdf_vao::gpu::GpuRenderer::new(context))
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum Backend {
    Cpu,
    Gpu,
    /// The GPU when an adapter exists, else the CPU.
    Auto,
}

/// A flag's parser for one of the scene model's option enums: its names, from the enum's own
/// list (`--help` shows them), and its value from the enum's `FromStr`, as in scene files.
pub(crate) fn option<T>(names: &'static [&'static str]) -> impl TypedValueParser<Value = T>
where
    T: std::str::FromStr<Err = String> + Clone + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|s| s.parse::<T>())
}

#[derive(clap::Args, Clone)]
pub(crate) struct PipeArgs {
    /// Which part of each pipe's chord counts as open: volume (Eq. 6) or first_hit.
    #[arg(long)]
    pipes: Option<sdf_vao::contract::FreeLength>,
    /// How the volumetric estimator finds each pipe's free part: taylor (the paper's one step),
    /// segments, certified, refined (the default) or march.
    #[arg(long)]
    pipe_model: Option<sdf_vao::contract::PipeModel>,
    /// The pipe model's budget: segments (1..=8), subdivision depth (certified 0..=4) or
    /// evaluations (refined 3..=32, march 2..=32); default: the model's own.
    #[arg(long)]
    pipe_steps: Option<u32>,
    /// The target-error mode: pipes are added from a progressive set, 4 at a time and --samples
    /// at most, until the volumetric estimate's error estimate is at most E, in (0, 1); none
    /// where the free ball about the tangent sphere's centre leaves at most E unseen.
    #[arg(long, value_parser = parse_target_error)]
    target_error: Option<f64>,
}

impl PipeArgs {
    /// Its flags, into the overrides of the scene's settings.
    pub(crate) fn overrides(&self, o: &mut sdf_vao::scene::AoOverrides) {
        o.free_length = self.pipes;
        o.pipe_model = self.pipe_model;
        o.pipe_steps = self.pipe_steps;
        o.target_error = self.target_error.map(Some);
    }
}

/// A GPU render's error: a refusal of what the adapter cannot render (a located one where it
/// concerns an object) is the input's (exit 2), anything else the run's.
pub(crate) fn gpu_failure(e: sdf_vao::gpu::GpuError) -> Failure {
    match e {
        sdf_vao::gpu::GpuError::Unsupported(m) => Failure::input(m),
        e => Failure::runtime(e.to_string()),
    }
}

/// An override's error, said of the flag of its key (`pipe_steps`: `--pipe-steps`).
pub(crate) fn flag_error((key, message): (&str, String)) -> Failure {
    Failure::input(format!("--{}: {message}", key.replace('_', "-")))
}

pub(crate) fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" | "true" => Ok(true),
        "off" | "false" => Ok(false),
        _ => Err(format!("`{s}` is not on or off")),
    }
}

pub(crate) fn parse_target_error(s: &str) -> Result<f64, String> {
    let e = s
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("`{s}` is not a number"))?;
    sdf_vao::scene::check_target_error(e)
}

/// `--shard I/N` (I from 0), or `--shard env` for the one the environment names
/// ([`sdf_vao::shard::Shard::from_env`]).
pub(crate) fn parse_shard(s: &str) -> Result<sdf_vao::shard::Shard, String> {
    match s.trim() {
        "env" => sdf_vao::shard::Shard::from_env(|k| std::env::var(k).ok()),
        s => sdf_vao::shard::Shard::parse(s),
    }
}

pub(crate) fn parse_radius(s: &str) -> Result<Length, String> {
    let r: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    Length::new(r).map_err(|m| format!("the radius {m}"))
}

pub(crate) fn parse_sun_angle(s: &str) -> Result<f64, String> {
    let max = sdf_vao::scene::MAX_SUN_ANGLE;
    match s.trim().parse::<f64>() {
        Ok(a) if (0.0..=max).contains(&a) => Ok(a),
        _ => Err(format!(
            "`{s}` is not an angle in [0, {max}] degrees (the sun's angular diameter)"
        )),
    }
}

pub(crate) fn parse_samples(s: &str) -> Result<SampleCount, String> {
    let n: u32 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number"))?;
    SampleCount::new(n).map_err(|m| format!("the sample count {m}"))
}

pub(crate) fn parse_size(s: &str) -> Result<ImageSize, String> {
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

/// `T0:T1` in seconds, T0 < T1.
pub(crate) fn parse_time_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("`{s}` is not a time range: write T0:T1 in seconds, e.g. 0:2"))?;
    let (t0, t1) = (parse_time(a)?, parse_time(b)?);
    if t0 < t1 {
        Ok((t0, t1))
    } else {
        Err(format!("the time range {s} is empty: T0 must be below T1"))
    }
}

/// Frames a second, in (0, 1000].
pub(crate) fn parse_fps(s: &str) -> Result<f64, String> {
    let f: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number of frames a second"))?;
    if f > 0.0 && f <= 1000.0 {
        Ok(f)
    } else {
        Err(format!("--fps {s} must be in (0, 1000]"))
    }
}

pub(crate) fn parse_time(s: &str) -> Result<f64, String> {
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

pub(crate) fn parse_bit_depth(s: &str) -> Result<u8, String> {
    match s {
        "8" => Ok(8),
        "16" => Ok(16),
        _ => Err(format!("bit depth must be 8 or 16, found {s}")),
    }
}

pub(crate) fn parse_vec3(s: &str) -> Result<DVec3, String> {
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
        // The scene file's own limit: beyond it f32 positions lose every digit.
        if x.abs() > sdf_vao::scene::MAX_MAGNITUDE {
            return Err(format!(
                "`{}` is out of range: magnitudes above {:e} do not fit the renderer's f32",
                p.trim(),
                sdf_vao::scene::MAX_MAGNITUDE
            ));
        }
        *slot = x;
    }
    Ok(DVec3::from_array(v))
}
