//! `sdf-vao sweep`: error against ground truth and time per frame for every AO variant.

use std::io::IsTerminal;
use std::path::PathBuf;

use indicatif::{ProgressBar, ProgressStyle};

use super::{
    Backend, Failure, load, open_gpu, parse_radius, parse_samples, parse_shard, parse_size,
};
use sdf_vao::scene::{ImageSize, Length, SampleCount};

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub(crate) struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    #[arg(required = true)]
    scene: Option<PathBuf>,
    /// Methods to sweep, comma-separated (default: every method).
    #[arg(long, value_delimiter = ',')]
    methods: Vec<String>,
    /// Sample counts n.
    #[arg(long, value_delimiter = ',', value_parser = parse_samples, default_value = "1,2,4,8,16,32")]
    samples: Vec<SampleCount>,
    /// AO radii R (default: the scene's).
    #[arg(long, value_delimiter = ',', value_parser = parse_radius, allow_negative_numbers = true)]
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
    #[arg(short, long, required = true)]
    output: Option<PathBuf>,
    /// Where references are cached (default: $XDG_CACHE_HOME/sdf-vao, else ~/.cache/sdf-vao).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// No progress bars.
    #[arg(short, long)]
    quiet: bool,
    /// Sweep only the volumetric families of this definition of a pipe's free length (volume
    /// or first_hit); default: both.
    #[arg(long)]
    pipes: Option<sdf_vao::contract::FreeLength>,
    /// Calibrate the target-error mode: only the default estimator at each n and the
    /// target-error families (capped at the largest n), with calibration.md and .png.
    #[arg(long, conflicts_with = "methods")]
    calibrate: bool,
    /// Choose the pattern and the filter: the volumetric estimator with one set for all, the
    /// paper's tile, the per-pixel pattern under each filter, sample set, 16 accumulated frames
    /// and the target-error mode; the containment test and the ray tracer decorrelated and
    /// denoised. Scored by FLIP and structure beside MAE.
    #[arg(long, conflicts_with_all = ["methods", "calibrate"])]
    pictures: bool,
    /// Run shard I of N of the variants (I from 0), writing sweep-shard-I-of-N.json into -o
    /// for `sweep merge`; `env` takes it from SDF_VAO_SHARD, a Slurm array or a Kubernetes
    /// indexed Job (README).
    #[arg(long, value_parser = parse_shard)]
    shard: Option<sdf_vao::shard::Shard>,
}

#[derive(clap::Subcommand)]
enum SweepCommand {
    /// Join the parts that `sweep --shard` runs wrote in each DIR and write the sweep's report.
    Merge {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// The output directory.
        #[arg(short, long)]
        output: PathBuf,
    },
}

pub(crate) struct SweepBars {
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

pub(crate) fn default_cache_dir() -> PathBuf {
    match (std::env::var_os("XDG_CACHE_HOME"), std::env::var_os("HOME")) {
        (Some(x), _) if !x.is_empty() => PathBuf::from(x).join("sdf-vao"),
        (_, Some(h)) if !h.is_empty() => PathBuf::from(h).join(".cache").join("sdf-vao"),
        _ => PathBuf::from(".sdf-vao-cache"),
    }
}

pub(crate) fn sweep(args: SweepArgs) -> Result<(), Failure> {
    use sdf_vao::sweep;
    if let Some(SweepCommand::Merge { dirs, output }) = &args.merge {
        let merged = sweep::merge(dirs).map_err(Failure::input)?;
        let written = merged.write(output).map_err(Failure::runtime)?;
        if !args.quiet {
            eprintln!(
                "merged {} variants of {}; wrote:",
                merged.outcomes.len(),
                merged.scene_name
            );
            for p in written {
                eprintln!("  {}", p.display());
            }
        }
        return Ok(());
    }
    // Clap requires both where no subcommand is given.
    let (Some(scene_path), Some(output)) = (&args.scene, &args.output) else {
        return Err(Failure::input("sweep needs a SCENE and -o DIR"));
    };
    let mut scene = load(scene_path)?;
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
    } else if args.pictures {
        sweep::pictures(args.pipes)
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
        count_evals: !args.calibrate && !args.pictures,
        cache_dir: args.cache.clone().unwrap_or_else(default_cache_dir),
        shard: args.shard.unwrap_or(sdf_vao::shard::Shard::WHOLE),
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
    let scene_name = scene_path.display().to_string();
    let result = sweep::run(&scene_name, &scene, &options, &mut renderer, &bars)
        .map_err(Failure::runtime)?;
    let written = match args.shard {
        Some(shard) => vec![sweep::write_shard(&result, shard, output).map_err(Failure::runtime)?],
        None => result.write(output).map_err(Failure::runtime)?,
    };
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
