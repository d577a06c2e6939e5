//! The `sdf-vao` command line: render, check and probe scene files, run the regression suite
//! and the sweep, and open the viewer. One file per subcommand in `src/cli/`.
//!
//! Exit codes: 0 success; 1 a failure while rendering or writing; 2 bad input (a scene file,
//! a flag, a path that cannot be read).

mod cli;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    Render(Box<cli::render::RenderArgs>),
    /// Validate scene files; print every error and exit 2 if any file is invalid.
    Check {
        #[arg(required = true)]
        scenes: Vec<PathBuf>,
    },
    /// Print f, ∇f and the AO of every method at one surface point.
    Probe(cli::probe::ProbeArgs),
    /// List the GPU adapters wgpu finds (honours WGPU_BACKEND=vulkan|gl|...).
    Info,
    /// Render a regression suite and compare it with its golden images.
    Regress(cli::regress::RegressArgs),
    /// Measure error against ground truth and time per frame for every AO variant.
    Sweep(cli::sweep::SweepArgs),
    /// Open a live window on a scene; saving the file reloads it (h in the window: keys).
    View(cli::view::ViewArgs),
    /// Join numbered PNG frames (a sharded `render --time-range`) into a GIF, APNG, MP4 or WebM.
    JoinFrames(cli::animation::JoinArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // Before any other thread starts, since it may set the environment; after parsing, whose
    // errors exit the process without dropping it.
    let _runtime_dir = cli::runtime_dir::RuntimeDir::ensure();
    cli::interrupt::install();
    let result = match cli.command {
        Command::Render(args) => match args.sequence() {
            Some((range, fps, shard)) => cli::sequence::render_sequence(&args, range, fps, shard),
            None => cli::render::render(*args),
        },
        Command::Check { scenes } => cli::check::check(&scenes),
        Command::Probe(args) => cli::probe::probe(args),
        Command::Info => cli::info::info(),
        Command::Regress(args) => cli::regress::regress(args),
        Command::Sweep(args) => cli::sweep::sweep(args),
        Command::View(args) => cli::view::view(args),
        Command::JoinFrames(args) => cli::animation::join_frames(args),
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
