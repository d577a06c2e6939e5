//! `sdf-vao view` in a real window: under Xvfb in CI (`DISPLAY` set). Without a display the
//! tests say they were skipped, unless `SDF_VAO_REQUIRE_DISPLAY=1` makes that a failure.

mod common;

use common::{run_cli, temp_dir};

fn display_or_skip(what: &str) -> bool {
    let has = std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty());
    if !has {
        assert!(
            std::env::var("SDF_VAO_REQUIRE_DISPLAY").as_deref() != Ok("1"),
            "SDF_VAO_REQUIRE_DISPLAY=1 but there is no display for {what}"
        );
        common::skips::record("needing a display", what, "no DISPLAY: run them under Xvfb");
    }
    has
}

/// Runs `sdf-vao` with `args` (a `view` command line) and checks that it succeeded.
fn view_ok(args: &[&str]) -> std::process::Output {
    let out = run_cli(args, &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// `scenes/NAME` with one sample set for every pixel (`decorrelation = "none"`): a still view
/// accumulates nothing, so that a screenshot is the one frame an offscreen render gives.
fn one_set_text(name: &str) -> String {
    std::fs::read_to_string(format!("scenes/{name}"))
        .unwrap()
        .replace("[ao]\n", "[ao]\ndecorrelation = \"none\"\n")
}

/// [`one_set_text`] of `name`, written into `dir`; its path.
fn one_set_copy(dir: &std::path::Path, name: &str) -> std::path::PathBuf {
    let copy = dir.join(name);
    std::fs::write(&copy, one_set_text(name)).unwrap();
    copy
}

/// A temporary folder holding `scene.toml` (the sphere on a plane) and `broken.toml` (the same
/// with a negative radius); returns the folder and the scene's text. The scene takes one sample
/// set for every pixel: a still view accumulates nothing, so that a screenshot is the frame
/// of an offscreen render whenever it is taken.
fn scene_and_broken_copy(name: &str) -> (std::path::PathBuf, String) {
    let dir = temp_dir(name);
    let original = one_set_text("sphere_on_plane.toml");
    std::fs::write(dir.join("scene.toml"), &original).unwrap();
    std::fs::write(
        dir.join("broken.toml"),
        original.replace("radius = 0.5", "radius = -0.5"),
    )
    .unwrap();
    (dir, original)
}

fn pixels(path: &std::path::Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

/// `render SCENE --backend gpu --size SIZE EXTRA… -o OUT`, which must succeed; its pixels.
fn offscreen_render(
    scene: &str,
    size: &str,
    extra: &[&str],
    out: &std::path::Path,
) -> image::RgbImage {
    let mut args = vec![
        "render",
        scene,
        "--backend",
        "gpu",
        "--size",
        size,
        "--quiet",
    ];
    args.extend_from_slice(extra);
    args.extend(["-o", out.to_str().unwrap()]);
    let render = run_cli(&args, &[]);
    assert!(
        render.status.success(),
        "{}",
        String::from_utf8_lossy(&render.stderr)
    );
    pixels(out)
}

/// The GPU tolerance: at most 0.5% of the pixels differ by more than 2/255 in some channel.
fn assert_within_gpu_tolerance(a: &image::RgbImage, b: &image::RgbImage) {
    let n = off(a, b);
    assert!(
        n as f64 <= 0.005 * (a.width() * a.height()) as f64,
        "{n} pixels differ"
    );
}

/// Pixels differing by more than 2/255 in some channel (the GPU tolerance).
fn off(a: &image::RgbImage, b: &image::RgbImage) -> usize {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p.0[c].abs_diff(q.0[c]) > 2))
        .count()
}

/// `--frames 5 --screenshot` renders five frames in the window and writes the last: a still
/// view accumulates, so it is the image of an offscreen `render --accumulate 5` of the scene,
/// within the GPU tolerance (0.5% of the pixels).
#[test]
fn screenshot_matches_an_offscreen_render() {
    if !display_or_skip("the viewer screenshot") {
        return;
    }
    let dir = temp_dir("viewer-shot");
    let (shot, offscreen) = (dir.join("shot.png"), dir.join("render.png"));
    let scene = "scenes/sphere_on_plane.toml";
    view_ok(&[
        "view",
        scene,
        "--size",
        "160x120",
        "--frames",
        "5",
        "--screenshot",
        shot.to_str().unwrap(),
    ]);
    let b = offscreen_render(scene, "160x120", &["--accumulate", "5"], &offscreen);
    assert_within_gpu_tolerance(&pixels(&shot), &b);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A still view accumulates: with the per-pixel pattern each frame takes the next frame index
/// and blends into the ones before it, so the viewer's 16th picture is an offline
/// `--accumulate 16` (within the GPU tolerance), and it is closer than the first to what the
/// estimator converges to: its FLIP against the estimator with 256 pipes through one set (no
/// pattern, no filter) is lower. (Against `exact` both are within the pipe model's own error.)
#[test]
fn still_frames_accumulate_and_converge() {
    if !display_or_skip("accumulation in the viewer") {
        return;
    }
    let dir = temp_dir("viewer-accumulate");
    let scene = dir.join("scene.toml");
    let text = std::fs::read_to_string("scenes/sphere_on_plane.toml").unwrap();
    std::fs::write(
        &scene,
        text.replace(
            "[ao]\n",
            "[ao]\ndecorrelation = \"per_pixel\"\ndenoise = \"edge_aware\"\n",
        ),
    )
    .unwrap();
    let scene = scene.to_str().unwrap();
    let shot = |frames: &str| {
        let path = dir.join(format!("view-{frames}.png"));
        view_ok(&[
            "view",
            scene,
            "--size",
            "160x120",
            "--frames",
            frames,
            "--screenshot",
            path.to_str().unwrap(),
        ]);
        pixels(&path)
    };
    let (one, sixteen) = (shot("1"), shot("16"));
    let offline = offscreen_render(
        scene,
        "160x120",
        &["--accumulate", "16"],
        &dir.join("accumulated.png"),
    );
    assert_within_gpu_tolerance(&sixteen, &offline);
    let converged = offscreen_render(
        scene,
        "160x120",
        &[
            "--samples",
            "256",
            "--decorrelation",
            "none",
            "--denoise",
            "none",
        ],
        &dir.join("converged.png"),
    );
    let rgb8 = |i: &image::RgbImage| {
        sdf_vao::regress::metrics::Rgb8::new(i.width(), i.height(), i.as_raw().clone())
    };
    let flip = |i: &image::RgbImage| {
        sdf_vao::regress::metrics::compare(&rgb8(&converged), &rgb8(i), 2.0 / 255.0)
            .unwrap()
            .flip_mean
    };
    let (first, last) = (flip(&one), flip(&sixteen));
    eprintln!("FLIP against 256 pipes: 1 frame {first:.4}, 16 frames {last:.4}");
    assert!(last < first, "1 frame {first}, 16 frames {last}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Saving a broken scene keeps the viewer running on the last good one and reports the error
/// with its location; saving a fixed one shows it. Driven by a `--script` of timed actions.
#[test]
fn live_reload_survives_a_broken_file() {
    if !display_or_skip("live reload") {
        return;
    }
    let (dir, original) = scene_and_broken_copy("viewer-reload");
    // A new colour (a value) and a new radius (a literal of the shaders: their pipelines are
    // built on another thread while the last scene is drawn).
    let fixed = original
        .replace("albedo = [0.85, 0.35, 0.3]", "albedo = [0.2, 0.4, 0.9]")
        .replace("radius = 0.5", "radius = 0.55");
    assert_ne!(fixed, original);
    std::fs::write(dir.join("fixed.toml"), &fixed).unwrap();
    std::fs::write(
        dir.join("script.txt"),
        "0.4 copy broken.toml scene.toml\n1.2 copy fixed.toml scene.toml\n2.4 screenshot shot.png\n2.6 quit\n",
    )
    .unwrap();
    let scene = dir.join("scene.toml");
    let view = run_cli(
        &[
            "view",
            scene.to_str().unwrap(),
            "--size",
            "96x72",
            "--script",
            dir.join("script.txt").to_str().unwrap(),
        ],
        &[],
    );
    let stderr = String::from_utf8_lossy(&view.stderr);
    assert!(view.status.success(), "{stderr}");
    let error_at = stderr
        .find("scene.toml:")
        .expect("the error names the file");
    assert!(
        stderr.contains("must be greater than 0") && stderr.contains("keeping the last good scene"),
        "{stderr}"
    );
    let reloaded_at = stderr
        .rfind("reloaded")
        .expect("the fixed scene was reloaded");
    assert!(reloaded_at > error_at, "{stderr}");
    // The screenshot shows the fixed scene.
    let reference = dir.join("reference.png");
    let b = offscreen_render(
        dir.join("fixed.toml").to_str().unwrap(),
        "96x72",
        &[],
        &reference,
    );
    assert_within_gpu_tolerance(&pixels(&dir.join("shot.png")), &b);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Keys switch the method and the AO-only view, `c` prints the camera as a `[camera]` table
/// that parses back, and `--hud` puts the HUD into screenshots (only into its corner).
#[test]
fn keys_switch_the_method_and_print_the_camera() {
    if !display_or_skip("viewer keys") {
        return;
    }
    let dir = temp_dir("viewer-keys");
    std::fs::write(
        dir.join("script.txt"),
        "0.2 key 2\n0.3 key o\n0.4 key c\n1.0 screenshot plain.png\n1.1 quit\n",
    )
    .unwrap();
    let copy = one_set_copy(&dir, "sphere_on_plane.toml");
    let scene = copy.to_str().unwrap();
    let args = |hud: bool| {
        let mut a = vec![
            "view".to_string(),
            scene.to_string(),
            "--size".into(),
            "96x72".into(),
            "--script".into(),
            dir.join("script.txt").to_string_lossy().to_string(),
        ];
        if hud {
            a.push("--hud".into());
        }
        a
    };
    let run = |hud: bool| {
        let a = args(hud);
        let refs: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
        run_cli(&refs, &[])
    };
    let view = run(false);
    assert!(
        view.status.success(),
        "{}",
        String::from_utf8_lossy(&view.stderr)
    );
    let stdout = String::from_utf8_lossy(&view.stdout);
    let table = &stdout[stdout.find("[camera]").expect("c prints the camera")..];
    let pasted = format!("{table}\n[[object]]\ntype = \"sphere\"\nradius = 1.0\n");
    let camera = sdf_vao::scene::parse("pasted.toml", &pasted)
        .expect("the table parses")
        .camera;
    let original = common::shipped("sphere_on_plane.toml").camera;
    assert!((camera.position - original.position).length() < 1e-3);
    let reference = dir.join("reference.png");
    let b = offscreen_render(
        scene,
        "96x72",
        &["--method", "containment", "--ao-only"],
        &reference,
    );
    let plain = pixels(&dir.join("plain.png"));
    assert_within_gpu_tolerance(&plain, &b);
    std::fs::rename(dir.join("plain.png"), dir.join("no-hud.png")).unwrap();
    assert!(run(true).status.success());
    let with_hud = pixels(&dir.join("plain.png"));
    let changed: Vec<(u32, u32)> = plain
        .enumerate_pixels()
        .filter(|(x, y, p)| with_hud.get_pixel(*x, *y) != *p)
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(!changed.is_empty(), "the HUD is drawn");
    // Four lines of 10 pixels and the band's 6 (present::draw_hud).
    assert!(
        changed.iter().all(|&(_, y)| y < 4 * 10 + 6),
        "the HUD stays in its band"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `m` steps the pipe model (refined → march), `p` the definition (first hit → volume) and
/// `+` doubles n to 16 and `t` switches the target-error mode on (E = 0.01, n the cap): the
/// screenshot is the offscreen render with those flags, within the GPU tolerance, and neither
/// the default's (on the floating balls the two differ in most pixels under the balls) nor the
/// same without the target error (its progressive set and early stops differ).
#[test]
fn keys_switch_the_pipe_model_and_definition() {
    if !display_or_skip("viewer pipe keys") {
        return;
    }
    let dir = temp_dir("viewer-pipes");
    std::fs::write(
        dir.join("script.txt"),
        "0.2 key m\n0.3 key p\n0.4 key o\n0.5 key +\n0.6 key t\n1.0 screenshot pipes.png\n1.1 quit\n",
    )
    .unwrap();
    let copy = one_set_copy(&dir, "floating.toml");
    let scene = copy.to_str().unwrap();
    let script = dir.join("script.txt");
    view_ok(&[
        "view",
        scene,
        "--size",
        "96x72",
        "--script",
        script.to_str().unwrap(),
    ]);
    let shot = pixels(&dir.join("pipes.png"));
    let flags = [
        "--ao-only",
        "--pipe-model",
        "march",
        "--pipes",
        "volume",
        "--samples",
        "16",
    ];
    let mut targeted = flags.to_vec();
    targeted.extend(["--target-error", "0.01"]);
    let keyed = offscreen_render(scene, "96x72", &targeted, &dir.join("keyed.png"));
    let untargeted = offscreen_render(scene, "96x72", &flags, &dir.join("untargeted.png"));
    assert!(
        off(&shot, &untargeted) > 50,
        "t switched the target-error mode on"
    );
    assert_within_gpu_tolerance(&shot, &keyed);
    let default = offscreen_render(scene, "96x72", &["--ao-only"], &dir.join("default.png"));
    assert!(off(&shot, &default) > 50, "the keys changed the estimator");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Compare mode: Tab splits the window (left: the scene's method, right: its reference) and E
/// shows the heat map of the left half's AO error against the reference. The screenshot is the
/// CPU twin's composite (`present::present`) of the same two frames rendered by the library's
/// GPU renderer, within the GPU tolerance (0.5% of the pixels past 2/255).
#[test]
fn compare_mode_splits_the_window_and_shows_the_error() {
    if !display_or_skip("compare mode") {
        return;
    }
    let Some((_, mut renderer)) = common::gpu_renderers("compare mode").into_iter().next() else {
        return;
    };
    let dir = temp_dir("viewer-compare");
    std::fs::write(
        dir.join("script.txt"),
        "0.2 key tab\n0.3 key e\n0.4 settle\n0.5 screenshot split.png\n0.6 quit\n",
    )
    .unwrap();
    let name = "sphere_on_plane.toml";
    let copy = one_set_copy(&dir, name);
    view_ok(&[
        "view",
        copy.to_str().unwrap(),
        "--size",
        "160x120",
        "--script",
        dir.join("script.txt").to_str().unwrap(),
    ]);
    let mut scene = common::shipped(name);
    scene.image = sdf_vao::scene::ImageSize::new(160, 120).unwrap();
    scene.ao.decorrelation = Some(sdf_vao::contract::Decorrelation::None);
    renderer.positions = sdf_vao::codegen::Positions::Uniform;
    let left = pollster::block_on(renderer.render(name, &scene)).unwrap();
    let reference_scene = sdf_vao::contract::gpu_reference_scene(&scene);
    assert_eq!(
        reference_scene.ao.method,
        sdf_vao::contract::AoMethod::Exact
    );
    let reference = pollster::block_on(renderer.render(name, &reference_scene)).unwrap();
    let layout = sdf_vao::present::Composite {
        split: Some(80),
        left: sdf_vao::present::Show::Heat,
        right: sdf_vao::present::Show::Color,
        heat_scale: sdf_vao::present::HEAT_SCALE,
    };
    let expected =
        sdf_vao::present::present(&left, Some(&reference), Some(&reference.ao), &layout, None);
    let expected = image::RgbImage::from_raw(160, 120, expected).unwrap();
    let shot = pixels(&dir.join("split.png"));
    assert_within_gpu_tolerance(&shot, &expected);
    // The heat map shows some error, and the split line is drawn.
    let lut = sdf_vao::magma::magma();
    assert!(
        shot.enumerate_pixels()
            .any(|(x, _, p)| x < 80 && p.0 != lut[0] && p.0 != [255; 3])
    );
    assert!((0..120).all(|y| shot.get_pixel(80, y).0 == [255; 3]));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A broken file's error is shown in the window, in red at the bottom, as well as on the
/// terminal.
#[test]
fn the_reload_error_is_shown_in_the_window() {
    if !display_or_skip("the reload error overlay") {
        return;
    }
    let (dir, _) = scene_and_broken_copy("viewer-overlay");
    std::fs::write(
        dir.join("script.txt"),
        "0.3 screenshot before.png\n0.4 copy broken.toml scene.toml\n1.4 screenshot after.png\n1.5 quit\n",
    )
    .unwrap();
    view_ok(&[
        "view",
        dir.join("scene.toml").to_str().unwrap(),
        "--size",
        "320x120",
        "--hud",
        "--script",
        dir.join("script.txt").to_str().unwrap(),
    ]);
    // present::draw_hud writes the error in (255, 110, 100).
    let red = |img: &image::RgbImage| {
        img.enumerate_pixels()
            .filter(|(_, _, p)| p.0 == [255, 110, 100])
            .map(|(_, y, _)| y)
            .collect::<Vec<u32>>()
    };
    assert!(red(&pixels(&dir.join("before.png"))).is_empty());
    let rows = red(&pixels(&dir.join("after.png")));
    assert!(!rows.is_empty(), "the error is drawn");
    assert!(rows.iter().all(|&y| y >= 60), "at the bottom");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A valid scene that the GPU cannot render (`exact` at its default 64 chords a side) is a
/// reload error like a broken file: the viewer keeps the last scene and keeps running.
#[test]
fn a_scene_the_gpu_refuses_is_a_reload_error() {
    if !display_or_skip("a refused reload") {
        return;
    }
    let (dir, original) = scene_and_broken_copy("viewer-refused");
    std::fs::write(
        dir.join("exact.toml"),
        original.replace("method = \"volumetric\"", "method = \"exact\""),
    )
    .unwrap();
    std::fs::write(
        dir.join("script.txt"),
        "0.3 copy exact.toml scene.toml\n1.3 screenshot shot.png\n1.4 quit\n",
    )
    .unwrap();
    let view = view_ok(&[
        "view",
        dir.join("scene.toml").to_str().unwrap(),
        "--size",
        "96x72",
        "--script",
        dir.join("script.txt").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&view.stderr);
    assert!(
        stderr.contains("the viewer renders on the GPU")
            && stderr.contains("keeping the last good scene"),
        "{stderr}"
    );
    // Located at the file's `method`, since the chords are the default.
    let line = original
        .lines()
        .position(|l| l.starts_with("method = "))
        .expect("the scene names its method")
        + 1;
    assert!(
        stderr.contains(&format!(
            "scene.toml:{line}:10: the viewer renders on the GPU"
        )),
        "{stderr}"
    );
    assert!(dir.join("shot.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}
