//! `sdf-vao regress`: render a suite and compare it with its goldens.

use std::path::PathBuf;

use clap::ValueEnum;

use super::{Failure, parse_shard};
use sdf_vao::output;
use sdf_vao::shard::Shard;

#[derive(clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub(crate) struct RegressArgs {
    #[command(subcommand)]
    merge: Option<RegressCommand>,
    /// The suite: a directory with regress.toml.
    #[arg(default_value = ".")]
    dir: PathBuf,
    /// Which renderers to check: the CPU, the GPU (WGPU_BACKEND), one wgpu backend, or all.
    #[arg(long, value_enum, default_value_t = RegressBackend::Auto)]
    backend: RegressBackend,
    /// Rewrite the goldens of the cases whose CPU render changed or that have none.
    #[arg(long)]
    bless: bool,
    /// Where failing cases leave their pictures (default: sdf-vao-regress in the system's
    /// temporary directory, so that a run in a checkout leaves nothing in it).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Threads for the CPU renders (default: every core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Also write a JUnit XML report here.
    #[arg(long)]
    junit: Option<PathBuf>,
    /// Run shard I of N (I from 0 to N - 1): a balanced slice of the cases, whose outcomes go
    /// to regress-shard-I-of-N.json in --out for `regress merge`. `env` takes it from
    /// SDF_VAO_SHARD, a Slurm array or a Kubernetes indexed Job (README).
    #[arg(long, value_parser = parse_shard)]
    shard: Option<Shard>,
}

#[derive(clap::Subcommand)]
enum RegressCommand {
    /// Join the outcomes that `regress --shard` runs left in each DIR into one report.
    Merge {
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Also write a JUnit XML report here.
        #[arg(long)]
        junit: Option<PathBuf>,
    },
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum RegressBackend {
    Cpu,
    Gpu,
    Vulkan,
    Gl,
    /// The CPU, and the GPU when an adapter exists.
    Auto,
    /// The CPU, Vulkan and GL.
    All,
}

pub(crate) fn regress(args: RegressArgs) -> Result<(), Failure> {
    use sdf_vao::regress::{self, Backend as B};
    if let Some(RegressCommand::Merge { dirs, junit }) = &args.merge {
        let (report, suite) = regress::merge(dirs).map_err(|e| Failure::input(e.to_string()))?;
        return finish(&report, &suite, junit.as_deref(), false);
    }
    let mut suite = regress::Suite::load(&args.dir).map_err(|e| Failure::input(e.to_string()))?;
    if let Some(shard) = args.shard {
        suite = suite.shard(shard);
    }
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
        backends: backends.clone(),
        bless: args.bless,
        out_dir: args
            .out
            .clone()
            .unwrap_or_else(|| std::env::temp_dir().join("sdf-vao-regress")),
        jobs,
    };
    let report = regress::run(&suite, &options).map_err(|e| Failure::input(e.to_string()))?;
    if let Some(shard) = args.shard {
        let path = regress::write_shard(&report, &suite, shard, &backends, &options.out_dir)
            .map_err(Failure::runtime)?;
        eprintln!(
            "shard {shard}: {} of the suite's cases; outcomes in {}",
            suite.cases.len(),
            path.display()
        );
    }
    let explicit_gpu = !matches!(args.backend, RegressBackend::Auto | RegressBackend::Cpu);
    finish(
        &report,
        &args.dir.display().to_string(),
        args.junit.as_deref(),
        explicit_gpu,
    )
}

/// Prints the report (and writes its JUnit XML where asked); fails (exit 1) when a case failed
/// or, where a GPU backend was named, it had no adapter.
fn finish(
    report: &sdf_vao::regress::Report,
    suite: &str,
    junit: Option<&std::path::Path>,
    explicit_gpu: bool,
) -> Result<(), Failure> {
    use sdf_vao::regress;
    for (name, status) in &report.blessed {
        println!("blessed {name} ({status})");
    }
    print!("{}", regress::table(report));
    for (backend, why) in &report.skipped {
        eprintln!("note: skipped the {} backend: {why}", backend.name());
    }
    if let Some(path) = junit {
        let xml = regress::junit_xml(report, suite);
        output::write_atomic(path, xml.as_bytes())
            .map_err(|e| Failure::runtime(format!("cannot write `{}`: {e}", path.display())))?;
    }
    if !report.passed() || (explicit_gpu && !report.skipped.is_empty()) {
        return Err(Failure::runtime(""));
    }
    Ok(())
}
