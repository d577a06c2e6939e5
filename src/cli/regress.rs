//! `sdf-vao regress`: render a suite and compare it with its goldens.

use std::path::PathBuf;

use clap::ValueEnum;

use super::Failure;
use sdf_vao::output;

#[derive(clap::Args)]
pub(crate) struct RegressArgs {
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
        out_dir: args
            .out
            .clone()
            .unwrap_or_else(|| std::env::temp_dir().join("sdf-vao-regress")),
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
