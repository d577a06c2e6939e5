//! The command line as a user meets it: renders, flags, errors and exit codes.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn sdf_vao(args: &[&str]) -> Output {
    common::run_cli(args, &[])
}

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir(&format!("cli-{name}"))
}

fn path(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

/// Two renders of the same scene are byte-identical, with interleaving and rayon's tiles.
#[test]
fn renders_are_deterministic() {
    let dir = temp_dir("det");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    for out in [&a, &b] {
        let o = sdf_vao(&[
            "render",
            "scenes/csg.toml",
            "--size",
            "96x72",
            "-q",
            "-o",
            path(out),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    std::fs::remove_dir_all(dir).ok();
}

/// Every output kind decodes to the requested size and type.
#[test]
fn output_formats() {
    let dir = temp_dir("formats");
    let cases: [(&str, &[&str], image::ColorType); 4] = [
        ("c8.png", &[], image::ColorType::Rgb8),
        ("c16.png", &["--bit-depth", "16"], image::ColorType::Rgb16),
        ("ao.png", &["--ao-only"], image::ColorType::L8),
        ("c.exr", &[], image::ColorType::Rgb32F),
    ];
    for (name, extra, color) in cases {
        let out = dir.join(name);
        let mut args = vec![
            "render",
            "scenes/sphere_on_plane.toml",
            "--size",
            "40x30",
            "-q",
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", path(&out)]);
        let o = sdf_vao(&args);
        assert!(
            o.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let img = image::open(&out).expect("decodes");
        assert_eq!(
            (img.width(), img.height(), img.color()),
            (40, 30, color),
            "{name}"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

/// The AO-only image of the open plane is white (AO = 1) everywhere.
#[test]
fn ao_only_plane_is_white() {
    let dir = temp_dir("plane");
    let out = dir.join("plane.png");
    let o = sdf_vao(&[
        "render",
        "scenes/plane.toml",
        "--ao-only",
        "--size",
        "32x24",
        "-q",
        "-o",
        path(&out),
    ]);
    assert!(o.status.success());
    let img = image::open(&out).unwrap().to_luma8();
    assert!(img.pixels().all(|p| p.0[0] == 255));
    std::fs::remove_dir_all(dir).ok();
}

/// Bad flags and paths get a message and a non-zero exit, never a panic, and leave no file.
#[test]
fn bad_input_is_reported() {
    let dir = temp_dir("bad");
    let out = dir.join("x.png");
    let cases: [&[&str]; 9] = [
        &["render", "scenes/plane.toml", "--size", "0x10"],
        &["render", "scenes/plane.toml", "--size", "20000x10"],
        &["render", "scenes/plane.toml", "--size", "big"],
        &["render", "scenes/plane.toml", "--samples", "0"],
        &["render", "scenes/plane.toml", "--radius", "-1"],
        &["render", "scenes/plane.toml", "--radius", "nan"],
        &["render", "no/such/scene.toml"],
        &["render", "scenes/plane.toml", "-o", "picture.jpeg"],
        &[
            "probe",
            "scenes/plane.toml",
            "--point",
            "0,0",
            "--normal",
            "0,1,0",
        ],
    ];
    for args in cases {
        let mut args = args.to_vec();
        if !args.contains(&"-o") {
            args.extend_from_slice(&["-o", path(&out)]);
        }
        let o = sdf_vao(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.trim().is_empty(),
            "{args:?}: {stderr}"
        );
    }
    assert!(!out.exists());
    // An unwritable output is a runtime failure (1), and no partial file appears.
    let o = sdf_vao(&[
        "render",
        "scenes/plane.toml",
        "--size",
        "8x8",
        "-o",
        path(&dir.join("missing/x.png")),
    ]);
    assert_eq!(o.status.code(), Some(1));
    std::fs::remove_dir_all(dir).ok();
}

/// `--check-finite` reports the count for every pass.
#[test]
fn check_finite_reports_every_pass() {
    let dir = common::temp_dir("check-finite");
    let out = dir.join("showcase.png");
    let o = sdf_vao(&[
        "render",
        "scenes/showcase.toml",
        "--size",
        "32x24",
        "--backend",
        "cpu",
        "--check-finite",
        "-q",
        "-o",
        path(&out),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.is_file(), "the image is written");
    std::fs::remove_dir_all(dir).ok();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("non-finite values: raymarch 0, ao 0, interleave 0, shade 0"),
        "{stdout}"
    );
}

/// `probe --json` has the keys the issue names, and the lens case of the notes.
#[test]
fn probe_json_on_the_lens_case() {
    let o = sdf_vao(&[
        "probe",
        "scenes/sphere_on_plane.toml",
        "--point",
        "0.3,0,0",
        "--normal",
        "0,1,0",
        "--json",
        "--pipes",
        "volume",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert!(v["f"].as_f64().unwrap().abs() < 1e-9);
    assert_eq!(v["gradient"].as_array().unwrap().len(), 3);
    let ao = |key: &str| v["ao"][key].as_f64().unwrap_or_else(|| panic!("ao.{key}"));
    // The estimators of V against the notes' closed form, 0.4365. WIS over 16 pipes, with
    // certified pipes exact per chord on a ball, is off by its quadrature alone: measured
    // 0.019 at most over n = 8, 16, 64, 256 and 1024, so 0.03. Eq. 8 (analytic) is the noisier
    // normalization: 0.057 off at this n = 16, so 0.08.
    for (key, tolerance) in [
        ("volumetric", 0.03),
        ("volumetric_view", 0.03),
        ("volumetric_analytic", 0.08),
    ] {
        let x = ao(key);
        assert!((x - 0.4365).abs() <= tolerance, "{key}: {x}");
    }
    // Containment counts the samples whose point is free: a multiple of 1/16.
    let c = ao("containment") * 16.0;
    assert!((c - c.round()).abs() < 1e-6, "containment × 16 = {c}");
    assert!(v["ao"]["raytraced"].is_number());
    assert_eq!(v["pipes"], "volume");
    assert_eq!(v["pipe_model"], "certified");
    // Eq. 6 (`--pipes volume`): the notes' value 0.4365, to the exact reference's 0.002.
    assert!((v["ao"]["exact"].as_f64().unwrap() - 0.4365).abs() <= 0.002);
}

#[test]
fn check_accepts_every_shipped_scene() {
    let mut args = vec!["check".to_string()];
    for e in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            args.push(format!(
                "scenes/{}",
                p.file_name().unwrap().to_string_lossy()
            ));
        }
    }
    assert!(args.len() > 8, "at least eight scenes");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = sdf_vao(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Every volumetric knob has a flag; a bad value is exit 2 with the flag named.
#[test]
fn volumetric_knob_flags() {
    let dir = common::temp_dir("knob-flags");
    let out = dir.join("a.png");
    let run = common::run_cli(
        &[
            "render",
            "scenes/stones.toml",
            "--backend",
            "cpu",
            "--size",
            "32x24",
            "--quiet",
            "--normalization",
            "analytic",
            "--axis",
            "up",
            "--interleave",
            "off",
            "--relief-occlusion",
            "off",
            "--derivative",
            "analytic",
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.exists());
    let bad = common::run_cli(
        &[
            "render",
            "scenes/plane.toml",
            "--interleave",
            "maybe",
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--interleave"));
    let _ = std::fs::remove_dir_all(&dir);
}
