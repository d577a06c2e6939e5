//! `sdf-vao view`: the live viewer on a scene file.

use std::path::{Path, PathBuf};

use super::{Failure, load, parse_size};
use sdf_vao::output::FileFormat;
use sdf_vao::scene::ImageSize;

#[derive(clap::Args)]
pub(crate) struct ViewArgs {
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

pub(crate) fn view(args: ViewArgs) -> Result<(), Failure> {
    // A bad scene file is bad input before any window opens.
    load(&args.scene)?;
    if let Some(p) = &args.screenshot {
        FileFormat::from_path(p).map_err(Failure::input)?;
        sdf_vao::output::check_writable(p)
            .map_err(|e| Failure::input(format!("cannot write `{}`: {e}", p.display())))?;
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
