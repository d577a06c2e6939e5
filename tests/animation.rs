//! The scene language's time: `spin` and `oscillate` move objects; `render --time T` and the
//! viewer evaluate the scene at a time.

mod common;

use glam::DVec3;

fn scene(object: &str) -> sdf_vao::scene::Scene {
    let text = format!(
        "[camera]\nposition = [0.0, 1.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n[[object]]\n{object}\n"
    );
    sdf_vao::scene::parse("anim.toml", &text).unwrap()
}

fn same_field(a: &sdf_vao::scene::Scene, b: &sdf_vao::scene::Scene) -> f64 {
    let (fa, fb) = (
        sdf_vao::sdf::Program::new(&a.objects),
        sdf_vao::sdf::Program::new(&b.objects),
    );
    let mut rng = sdf_vao::numeric::SplitMix64(3);
    (0..2000)
        .map(|_| {
            let p = DVec3::new(rng.next_f64(), rng.next_f64(), rng.next_f64()) * 4.0 - 2.0;
            (fa.distance(p) - fb.distance(p)).abs()
        })
        .fold(0.0, f64::max)
}

/// A spin of 90°/s about y, after a static 30° about x, is at t = 0.5 the static rotation by 45°
/// about y after the 30°; at t = 0 it is the static pose exactly.
#[test]
fn spin_turns_about_its_axis() {
    let base = "type = \"box\"\nhalf_extents = [0.8, 0.3, 0.5]\nrotate = [30.0, 0.0, 0.0]\ntranslate = [0.2, 0.1, 0.0]";
    let moving = scene(&format!(
        "{base}\nspin = {{ axis = [0.0, 1.0, 0.0], speed = 90.0 }}"
    ));
    assert!(moving.is_animated());
    assert_eq!(
        moving.at_time(0.0).objects[0].transform,
        scene(base).objects[0].transform
    );
    // Euler angles apply about x, then y: [30, 45, 0] is 45° about y after 30° about x.
    let turned = scene(
        "type = \"box\"\nhalf_extents = [0.8, 0.3, 0.5]\nrotate = [30.0, 45.0, 0.0]\ntranslate = [0.2, 0.1, 0.0]",
    );
    assert!(same_field(&moving.at_time(0.5), &turned) < 1e-12);
    assert!(same_field(&moving.at_time(0.25), &turned) > 0.01);
}

/// An oscillation of amplitude (0, 0.3, 0) and period 2 s is at its peak at t = 0.5 s.
#[test]
fn oscillate_moves_by_its_offset() {
    let moving = scene(
        "type = \"sphere\"\nradius = 0.5\noscillate = { offset = [0.0, 0.3, 0.0], period = 2.0 }",
    );
    let peak = scene("type = \"sphere\"\nradius = 0.5\ntranslate = [0.0, 0.3, 0.0]");
    assert!(same_field(&moving.at_time(0.5), &peak) < 1e-12);
    assert!(
        same_field(
            &moving.at_time(1.0),
            &scene("type = \"sphere\"\nradius = 0.5")
        ) < 1e-12
    );
}

/// `render --time` renders the scene then; time 0 is the file's static pose.
#[test]
fn render_at_a_time() {
    let dir = common::temp_dir("anim-render");
    let out = |name: &str| dir.join(name).to_string_lossy().to_string();
    let run = |extra: &[&str], name: &str| {
        let o = out(name);
        let mut args = vec![
            "render",
            "scenes/showcase.toml",
            "--backend",
            "cpu",
            "--size",
            "48x36",
            "--quiet",
            "-o",
            &o,
        ];
        args.extend_from_slice(extra);
        let r = common::run_cli(&args, &[]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        std::fs::read(dir.join(name)).unwrap()
    };
    let plain = run(&[], "plain.png");
    assert_eq!(run(&["--time", "0"], "zero.png"), plain);
    assert_ne!(run(&["--time", "1.5"], "later.png"), plain);
    let bad = common::run_cli(
        &[
            "render",
            "scenes/plane.toml",
            "--time",
            "inf",
            "-o",
            &out("x.png"),
        ],
        &[],
    );
    assert_eq!(bad.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
