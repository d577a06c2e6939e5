//! Environment lighting and bent normals, on the CPU and the GPU.

mod common;

use glam::{DVec3, Vec3};
use sdf_vao::contract::{AoMethod, AoParams};

/// A scene text whose `[lighting]` is `lighting`, over the shipped sphere-on-plane geometry.
fn scene_with(
    lighting: &str,
    assets: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> sdf_vao::scene::Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 1.5, 3.0]\nlook_at = [0.0, 0.35, 0.0]\n[image]\nwidth = 64\nheight = 48\n\
         [ao]\nmethod = \"volumetric\"\nradius = 1.0\nsamples = 16\ndecorrelation = \"none\"\ndenoise = \"none\"\n[lighting]\n{lighting}\n\
         [[object]]\ntype = \"plane\"\nnormal = [0.0, 1.0, 0.0]\n\
         [[object]]\ntype = \"sphere\"\ncenter = [0.0, 0.5, 0.0]\nradius = 0.5\nalbedo = [0.85, 0.35, 0.3]\n"
    );
    sdf_vao::scene::parse_with_assets("env.toml", &text, assets).expect("valid scene")
}

/// A PNG of one grey level `v` (sRGB), 128×64.
fn flat_png(v: u8) -> Vec<u8> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    image::RgbImage::from_pixel(128, 64, image::Rgb([v, v, v]))
        .write_to(&mut bytes, image::ImageFormat::Png)
        .unwrap();
    bytes.into_inner()
}

/// Under a uniform environment of radiance L, every surface receives irradiance / π = L from
/// every direction, so the image equals the one lit by a uniform sky of L: on the CPU to 1e-3
/// (the SH projection's midpoint rule over 64 rows; measured 1.5e-3 over 16 rows, and the error
/// falls as 1 / rows²), and on every GPU backend to the GPU tolerance.
#[test]
fn uniform_environment_equals_uniform_sky() {
    // sRGB 188 is linear 0.5029.
    let linear = ((188.0f32 / 255.0 + 0.055) / 1.055).powf(2.4);
    let png = flat_png(188);
    let env = scene_with("environment = \"sky.png\"", &|_| Ok(png.clone()));
    let sky = scene_with(&format!("sky = [{linear}, {linear}, {linear}]"), &|_| {
        Err("none".into())
    });
    let (a, b) = (
        sdf_vao::cpu::render(&env, &|_| {}),
        sdf_vao::cpu::render(&sky, &|_| {}),
    );
    let worst = a
        .color
        .iter()
        .flatten()
        .zip(b.color.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-3, "{worst}");
    for (backend, r) in common::gpu_renderers("environment lighting").iter_mut() {
        let g = pollster::block_on(r.render("env.toml", &env)).unwrap();
        let worst = g
            .color
            .iter()
            .flatten()
            .zip(a.color.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        // 2/255 of the GPU issue, in linear units at these levels (below 1).
        assert!(worst <= 2.0 / 255.0, "{backend}: {worst}");
    }
}

/// The bent normal is the surface normal at an open point, whatever the sample set, and leans
/// away from an occluder: beside a wall standing at x < 0 it tilts towards +x (with the Poisson
/// set, whose 8 points lean no way by more than 0.05 along the wall).
#[test]
fn bent_normal_points_to_the_open_side() {
    let wedge = common::wedge(1.0);
    let open = common::scene(common::FLOOR, 1.0);
    let mut settings = open.ao.clone();
    settings.method = AoMethod::Volumetric;
    settings.sample_set = Some(sdf_vao::contract::SampleSetKind::Poisson);
    let params = AoParams::new(&settings);
    let pipes = sdf_vao::cpu::PipeSet::new(&params, &params.samples.disk, [1.0, 0.0]);
    let bent = |scene: &sdf_vao::scene::Scene, x: DVec3| {
        let program = sdf_vao::sdf::Program::new(&scene.objects);
        let f = |p: Vec3| program.distance(p);
        sdf_vao::cpu::ao_volumetric_bent(&f, x.as_vec3(), Vec3::Y, Vec3::Y, 1.0, &pipes).1
    };
    let b = bent(&open, DVec3::new(0.3, 0.0, 0.2));
    assert!((b - Vec3::Y).length() < 1e-6, "{b}");
    let b = bent(&wedge, DVec3::new(0.2, 0.0, 0.0));
    assert!(b.x > 0.05 && b.y > 0.5 && b.z.abs() < 0.05, "{b}");
}

/// Bent-normal lighting reads the estimator's direction: it changes the image where there is
/// occlusion and nowhere else, by the same amount on the CPU and GPU.
#[test]
fn bent_normal_lighting_changes_only_occluded_pixels() {
    let png = {
        // A sky brighter at the zenith than at the horizon, so the direction matters.
        let mut bytes = std::io::Cursor::new(Vec::new());
        image::RgbImage::from_fn(32, 16, |_, y| image::Rgb([255 - 12 * y as u8; 3]))
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
        bytes.into_inner()
    };
    let assets = |_: &str| Ok(png.clone());
    let plain = scene_with("environment = \"sky.png\"", &assets);
    let bent = scene_with("environment = \"sky.png\"\nbent_normal = true", &assets);
    let (a, b) = (
        sdf_vao::cpu::render(&plain, &|_| {}),
        sdf_vao::cpu::render(&bent, &|_| {}),
    );
    let mut changed = 0;
    for i in 0..a.ao.len() {
        let d = (0..3)
            .map(|c| (a.color[i][c] - b.color[i][c]).abs())
            .fold(0.0, f32::max);
        if a.ao[i] > 0.999 {
            assert!(d < 1e-5, "open pixel {i} changed by {d}");
        } else if d > 1e-4 {
            changed += 1;
        }
    }
    assert!(changed > 20, "{changed}");
    for (backend, r) in common::gpu_renderers("bent normals").iter_mut() {
        let g = pollster::block_on(r.render("env.toml", &bent)).unwrap();
        let off = g
            .color
            .iter()
            .zip(&b.color)
            .filter(|(x, y)| (0..3).any(|c| (x[c] - y[c]).abs() > 2.0 / 255.0))
            .count();
        // The GPU tolerance: 0.5% of the pixels may differ by more than 2/255.
        assert!(
            off as f64 <= 0.005 * g.color.len() as f64,
            "{backend}: {off}"
        );
    }
}

#[test]
fn bent_normal_needs_an_environment() {
    let text = "[camera]\nposition = [0.0, 1.0, 3.0]\nlook_at = [0.0, 0.0, 0.0]\n[lighting]\nbent_normal = true\n[[object]]\ntype = \"sphere\"\nradius = 1.0\n";
    let e = sdf_vao::scene::parse("b.toml", text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("b.toml:5:") && e.contains("needs an `environment`"),
        "{e}"
    );
}
