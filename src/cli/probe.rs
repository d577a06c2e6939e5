//! `sdf-vao probe`: f, ∇f and the AO of every method at one surface point.

use std::path::PathBuf;

use glam::DVec3;

use super::{Failure, PipeArgs, load, parse_radius, parse_samples, parse_vec3};
use sdf_vao::scene::{Length, SampleCount};

#[derive(clap::Args)]
pub(crate) struct ProbeArgs {
    scene: PathBuf,
    /// The surface point, X,Y,Z.
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    point: DVec3,
    /// The outward normal there, NX,NY,NZ (normalised here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    normal: DVec3,
    #[arg(long, value_parser = parse_radius, allow_negative_numbers = true)]
    radius: Option<Length>,
    #[arg(long, value_parser = parse_samples, allow_negative_numbers = true)]
    samples: Option<SampleCount>,
    /// One JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pipes: PipeArgs,
}

pub(crate) fn probe(args: ProbeArgs) -> Result<(), Failure> {
    let mut scene = load(&args.scene)?;
    let mut o = sdf_vao::scene::AoOverrides {
        radius: args.radius,
        samples: args.samples,
        ..Default::default()
    };
    args.pipes.overrides(&mut o);
    o.apply(&mut scene.ao).map_err(super::flag_error)?;
    let normal = args.normal.try_normalize().ok_or_else(|| {
        Failure::input(format!(
            "--normal must be a non-zero vector, found {}",
            sdf_vao::scene::vector(args.normal)
        ))
    })?;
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
            scene.ao.free_length,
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
