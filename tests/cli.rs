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
    // An output folder that does not exist is bad input (2), found before the render by
    // `output::check_writable`, whose message names the folder (a failed write after the
    // render would say only "No such file or directory").
    let o = sdf_vao(&[
        "render",
        "scenes/plane.toml",
        "--size",
        "8x8",
        "-o",
        path(&dir.join("missing/x.png")),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("missing` does not exist"), "{stderr}");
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
        stdout.contains("non-finite values: raymarch 0, ao 0, denoise 0, shade 0"),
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
    // refined pipes exact per chord on a ball, is off by its quadrature alone: measured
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
    assert_eq!(v["pipe_model"], "refined");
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
            "--decorrelation",
            "per_pixel",
            "--denoise",
            "edge_aware",
            "--accumulate",
            "2",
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
    // Bad settings of the pattern, the filter and accumulation: exit 2, naming the flag and
    // why, before anything renders.
    for (flags, says) in [
        (&["--denoise", "fuzzy"][..], "--denoise"),
        (&["--decorrelation", "sometimes"], "--decorrelation"),
        (&["--accumulate", "0"], "--accumulate"),
        (&["--accumulate", "1025"], "--accumulate"),
        (
            &["--accumulate", "4", "--decorrelation", "none"],
            "needs decorrelation = \"per_pixel\"",
        ),
        (
            &[
                "--accumulate",
                "4",
                "--decorrelation",
                "per_pixel",
                "--method",
                "normal_march",
            ],
            "no samples to vary",
        ),
    ] {
        let mut args = vec!["render", "scenes/plane.toml", "-o", out.to_str().unwrap()];
        args.extend_from_slice(flags);
        let bad = common::run_cli(&args, &[]);
        let stderr = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(says), "{flags:?}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Inputs that are not regular UTF-8 files: a byte that is not UTF-8 is located at its line
/// and column; a FIFO (as the scene or as a height map it names) is refused before it is
/// opened, where reading it would block for ever.
#[test]
fn files_that_are_not_utf8_text_or_not_regular_are_refused() {
    let dir = temp_dir("files");
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, b"[camera]\nposition = [0.0, 1.0, \xff4.0]\n").unwrap();
    let o = sdf_vao(&["check", path(&bad)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    // Line 2, column 23: the 0xFF after the 22 characters of "position = [0.0, 1.0, ".
    assert!(
        stderr.contains("bad.toml:2:23: the file is not UTF-8 text: byte 0xFF"),
        "{stderr}"
    );

    let fifo = dir.join("fifo.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped the FIFO cases: no mkfifo");
        return;
    }
    let o = sdf_vao(&["check", path(&fifo)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("not a regular file"), "{stderr}");

    let scene = dir.join("terrain.toml");
    std::fs::write(
        &scene,
        "[camera]\nposition = [0.0, 3.0, 6.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[[object]]\ntype = \"heightfield\"\nsize = [4.0, 4.0]\nheight = 1.0\nimage = \"fifo.toml\"\n",
    )
    .unwrap();
    let o = sdf_vao(&["check", path(&scene)]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("terrain.toml:9:") && stderr.contains("not a regular file"),
        "{stderr}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// `probe` holds its vectors to the scene file's limit on magnitudes (1e30), names a zero
/// normal as such, and reads a negative radius as a bad radius, not as an unknown flag.
#[test]
fn probe_inputs_are_held_to_the_scene_files_limits() {
    let probe = |point: &str, normal: &str, more: &[&str]| {
        let mut args = vec!["probe", "scenes/plane.toml", "--point", point];
        args.extend(["--normal", normal]);
        args.extend(more);
        let o = sdf_vao(&args);
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        stderr
    };
    for point in ["1e308,0,0", "3e38,0,0", "0,-1e31,0"] {
        let e = probe(point, "0,1,0", &[]);
        assert!(e.contains("magnitudes above 1e30"), "{point}: {e}");
    }
    let e = probe("0,0,0", "1e308,1e308,0", &[]);
    assert!(e.contains("magnitudes above 1e30"), "{e}");
    let e = probe("0,0,0", "0,0,0", &[]);
    assert!(e.contains("non-zero vector, found [0, 0, 0]"), "{e}");
    let e = probe("0,0,0", "0,1,0", &["--radius", "-1"]);
    assert!(
        e.contains("the radius must be finite and greater than 0, found -1"),
        "{e}"
    );
    // The limit itself is a position the renderer takes.
    let o = sdf_vao(&[
        "probe",
        "scenes/plane.toml",
        "--point",
        "1e30,0,0",
        "--normal",
        "0,1,0",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// A scene's error quotes at most 40 characters of a value and 160 of its line, keeps to one
/// line when the value has newlines, and prints numbers in their shortest round-trip form.
#[test]
fn messages_cut_long_values_and_print_short_numbers() {
    let dir = temp_dir("messages");
    let check = |name: &str, body: String| {
        let file = dir.join(name);
        let camera = "[camera]\nposition = [0.0, 1.0, 4.0]\nlook_at = [0.0, 0.0, 0.0]\n";
        std::fs::write(&file, format!("{camera}{body}")).unwrap();
        let o = sdf_vao(&["check", path(&file)]);
        assert_eq!(o.status.code(), Some(2));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let long = "m".repeat(1_000_000);
    let e = check("long.toml", format!("[ao]\nmethod = \"{long}\"\n"));
    assert!(e.len() < 2_000, "{} bytes of stderr", e.len());
    assert!(
        e.contains("(1000000 characters)"),
        "{}",
        &e[..e.len().min(400)]
    );
    let e = check("lines.toml", "[ao]\nmethod = \"\"\"a\nb\"\"\"\n".into());
    assert!(e.contains("unknown method \"a\\nb\""), "{e}");
    let e = check("tiny.toml", "[ao]\nradius = 1.2e-38\n".into());
    assert!(e.contains("found 1.2e-38"), "{e}");
    std::fs::remove_dir_all(dir).ok();
}

/// Without `XDG_RUNTIME_DIR`, a GPU render prints nothing about it (the Vulkan driver's Wayland
/// probe would print "XDG_RUNTIME_DIR is invalid or not set" twice), and leaves no folder.
#[test]
fn a_missing_runtime_dir_is_not_reported_as_an_error() {
    let dir = temp_dir("xdg");
    let out = dir.join("x.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "render",
            "scenes/plane.toml",
            "--size",
            "8x8",
            "-o",
            path(&out),
        ])
        .env_remove("XDG_RUNTIME_DIR")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let pid = o.id();
    let o = o.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(!stderr.contains("XDG_RUNTIME_DIR"), "{stderr}");
    let runtime = std::env::temp_dir().join(format!("sdf-vao-runtime-{pid}"));
    assert!(!runtime.exists(), "{} is left behind", runtime.display());
    std::fs::remove_dir_all(dir).ok();
}

/// A render that needs more memory than there is is refused before it starts (exit 2), naming
/// the estimate and the limit; `--force` renders it. The limit is set by SDF_VAO_MEMORY_LIMIT:
/// 640×480 needs 53.8 MB at the CPU's 175 bytes a pixel, over the 10 MB allowed.
#[test]
fn a_render_that_does_not_fit_is_refused_up_front() {
    let dir = temp_dir("memory");
    let out = dir.join("x.png");
    let args = [
        "render",
        "scenes/plane.toml",
        "--backend",
        "cpu",
        "--size",
        "640x480",
        "--method",
        "none",
        "-o",
        path(&out),
    ];
    let limit = [("SDF_VAO_MEMORY_LIMIT", "10000000")];
    let o = common::run_cli(&args, &limit);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("needs about 53.8 MB")
            && stderr.contains("10.0 MB of SDF_VAO_MEMORY_LIMIT"),
        "{stderr}"
    );
    assert!(!out.exists());
    let mut forced = args.to_vec();
    forced.push("--force");
    let o = common::run_cli(&forced, &limit);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.exists());
    std::fs::remove_dir_all(dir).ok();
}

/// A setting the GPU cannot render is refused before any adapter is opened, with exit 2 and
/// where it came from: the scene file's line (its `chords`; its `method` where the chords are
/// the default 64), or the flag. Nothing is written.
#[test]
fn a_gpu_refusal_names_the_line_or_the_flag() {
    let dir = temp_dir("gpu-refusal");
    let out = dir.join("x.png");
    let scene = |ao: &str| {
        let p = dir.join("exact.toml");
        let text = format!(
            "[camera]\nposition = [0.0, 2.0, 5.0]\nlook_at = [0.0, 0.0, 0.0]\n\n[ao]\n{ao}\n[[object]]\ntype = \"sphere\"\nradius = 0.5\n"
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    let refused = |scene: &Path, extra: &[&str]| {
        let mut args = vec!["render", path(scene), "--backend", "gpu", "-o", path(&out)];
        args.extend_from_slice(extra);
        let o = sdf_vao(&args);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        assert!(!out.exists());
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let chords = scene("method = \"exact\"\nchords = 64\n");
    let e = refused(&chords, &[]);
    assert!(
        e.contains("exact.toml:7:10: the exact method with 64 chords"),
        "{e}"
    );
    assert!(e.contains("chords = 64\n  |          ^^"), "{e}");
    let method = scene("method = \"exact\"\n");
    let e = refused(&method, &[]);
    assert!(
        e.contains("exact.toml:6:10: the exact method with 64 chords"),
        "{e}"
    );
    let e = refused(&method, &["--chords", "32"]);
    assert!(
        e.starts_with("--chords 32: the exact method with 32 chords"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).ok();
}

/// `render --time-range` writes one file per frame; three shards, run as separate processes,
/// write together the same files as one unsharded run, byte for byte (CPU renders are
/// deterministic), each frame once.
#[test]
fn frame_shards_together_render_the_sequence() {
    let dir = temp_dir("frames");
    let render = |out: &Path, shard: Option<usize>| {
        let pattern = out.join("f-%03d.png");
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"));
        c.current_dir(env!("CARGO_MANIFEST_DIR")).args([
            "render",
            "scenes/showcase.toml",
            "--backend",
            "cpu",
            "--size",
            "16x12",
            "--method",
            "none",
            "--time-range",
            "0:1",
            "--fps",
            "7",
            "-o",
            path(&pattern),
        ]);
        if let Some(i) = shard {
            c.args(["--shard", &format!("{i}/3")]);
        }
        c.stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("runs")
    };
    let files = |d: &Path| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d)
            .unwrap()
            .flatten()
            .map(|e| {
                (
                    e.file_name().to_string_lossy().into_owned(),
                    std::fs::read(e.path()).unwrap(),
                )
            })
            .collect();
        v.sort();
        v
    };
    let whole = dir.join("whole");
    let shards = dir.join("shards");
    std::fs::create_dir_all(&whole).unwrap();
    std::fs::create_dir_all(&shards).unwrap();
    assert!(render(&whole, None).wait().unwrap().success());
    let children: Vec<_> = (0..3).map(|i| render(&shards, Some(i))).collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    let names: Vec<String> = files(&whole).into_iter().map(|(n, _)| n).collect();
    let want: Vec<String> = (0..7).map(|k| format!("f-{k:03}.png")).collect();
    assert_eq!(names, want, "7 frames of 0:1 s at 7 fps");
    assert_eq!(files(&shards), files(&whole));
    // The animation moves: not every frame is the same picture.
    let all = files(&whole);
    assert!(all.iter().any(|(_, b)| *b != all[0].1));
    std::fs::remove_dir_all(dir).ok();
}

/// SIGTERM and SIGINT are taken by the command itself: it removes the files it is writing and
/// exits with 128 + the signal (143, 130), where an untaken signal would kill it with no exit
/// code; it leaves no output and no temporary. (The removal itself is `output`'s unit test.)
#[test]
fn an_interrupted_render_exits_cleanly_and_leaves_nothing() {
    let dir = temp_dir("interrupt");
    for (signal, code) in [("-TERM", 143), ("-INT", 130)] {
        let out = dir.join("x.png");
        // The CPU's exact reference at 160×120: minutes of work, so the signal comes first.
        let child = std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"))
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .args([
                "render",
                "scenes/showcase.toml",
                "--backend",
                "cpu",
                "--method",
                "exact",
            ])
            .args(["--size", "160x120", "--quiet", "-o", path(&out)])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(500));
        let sent = std::process::Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(code),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            0,
            "nothing is left"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}
