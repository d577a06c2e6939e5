//! `sdf-vao regress`: the project's suite on every backend, and the behaviour a user relies on
//! (a changed golden fails with pictures, a missing golden fails unless blessed, exit codes).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Output;

use sdf_vao::regress::{self, Backend, Options, Suite};

mod common;

fn project_suite() -> Suite {
    Suite::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/regress"))
        .expect("the suite loads")
}

fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir(&format!("regress-{name}"))
}

fn options(backends: Vec<Backend>, out: &Path) -> Options {
    Options {
        backends,
        bless: false,
        out_dir: out.to_path_buf(),
        jobs: 2,
    }
}

#[test]
fn project_suite_covers_every_scene_and_method() {
    let suite = project_suite();
    for e in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let stem = p.file_stem().unwrap().to_string_lossy().to_string();
            for method in sdf_vao::contract::AoMethod::ALL {
                let name = format!("{stem}-{}", method.name());
                assert!(suite.cases.iter().any(|c| c.name == name), "no case {name}");
            }
        }
    }
}

#[test]
fn project_suite_passes_on_the_cpu() {
    let out = temp_dir("cpu");
    let report = regress::run(&project_suite(), &options(vec![Backend::Cpu], &out)).unwrap();
    assert!(report.passed(), "{}", regress::table(&report));
}

/// On lavapipe Vulkan and llvmpipe GL in CI; skipped with a notice where there is no adapter.
#[test]
fn project_suite_passes_on_the_gpu() {
    let out = temp_dir("gpu");
    let report = regress::run(
        &project_suite(),
        &options(vec![Backend::Vulkan, Backend::Gl], &out),
    )
    .unwrap();
    let require = std::env::var("SDF_VAO_REQUIRE_GPU").is_ok_and(|v| v == "1");
    for (backend, why) in &report.skipped {
        assert!(
            !require,
            "SDF_VAO_REQUIRE_GPU=1 but {} has no adapter: {why}",
            backend.name()
        );
        common::skips::record(
            &format!("needing a GPU on {}", backend.name()),
            "project_suite_passes_on_the_gpu",
            why,
        );
    }
    let _ = writeln!(std::io::stderr(), "{}", regress::table(&report));
    assert!(report.passed(), "{}", regress::table(&report));
}

fn sdf_vao(args: &[&str]) -> Output {
    common::run_cli(args, &[])
}

/// A one-case suite in a temporary directory.
fn tiny_suite(name: &str) -> PathBuf {
    let dir = temp_dir(name);
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/sphere_on_plane.toml");
    std::fs::write(
        dir.join("regress.toml"),
        format!(
            "[[case]]\nname = \"ball\"\nscene = {:?}\nsize = [40, 30]\nbackends = [\"cpu\"]\n",
            scene.display().to_string()
        ),
    )
    .unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn missing_golden_fails_unless_blessed() {
    let dir = tiny_suite("missing");
    let out = dir.join("out");
    let o = sdf_vao(&["regress", s(&dir), "--backend", "cpu", "--out", s(&out)]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("no golden"));
    assert!(!dir.join("ball.png").exists());

    let o = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--bless",
        "--out",
        s(&out),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("blessed ball (new)"), "{stdout}");
    assert!(dir.join("ball.png").exists());
    // Blessing again rewrites nothing: the render has not changed.
    let o = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--bless",
        "--out",
        s(&out),
    ]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("blessed"));
    std::fs::remove_dir_all(dir).ok();
}

/// A golden with a changed pixel region fails, and leaves the four pictures and a JUnit file.
#[test]
fn changed_golden_fails_with_pictures() {
    let dir = tiny_suite("broken");
    let out = dir.join("out");
    let o = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--bless",
        "--out",
        s(&out),
    ]);
    assert!(o.status.success());
    let golden_path = dir.join("ball.png");
    let mut golden = image::open(&golden_path).unwrap().to_rgb8();
    for y in 10..16 {
        for x in 12..20 {
            golden.put_pixel(x, y, image::Rgb([255, 0, 255]));
        }
    }
    golden.save(&golden_path).unwrap();
    let junit = dir.join("report.xml");
    let o = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--out",
        s(&out),
        "--junit",
        s(&junit),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("FAIL") && stdout.contains("0 passed, 1 failed"),
        "{stdout}"
    );
    for kind in ["actual", "golden", "diff", "side"] {
        let p = out.join(format!("ball-cpu-{kind}.png"));
        let img = image::open(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let width = if kind == "side" { 120 } else { 40 };
        assert_eq!((img.width(), img.height()), (width, 30), "{kind}");
    }
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<testcase classname=\"regress.cpu\" name=\"ball\"")
            && xml.contains("<failure"),
        "{xml}"
    );
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn bad_suite_exits_with_2() {
    let dir = tiny_suite("bad");
    let text = std::fs::read_to_string(dir.join("regress.toml")).unwrap();
    std::fs::write(dir.join("regress.toml"), text.replace("size =", "sise =")).unwrap();
    let o = sdf_vao(&["regress", s(&dir), "--backend", "cpu"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("sise") && !stderr.contains("panicked"),
        "{stderr}"
    );
    // The unknown key is located as a scene file's errors are: line 4, column 1.
    assert!(stderr.contains("regress.toml:4:1: "), "{stderr}");
    let o = sdf_vao(&["regress", "no/such/suite"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(dir).ok();
}

/// A tolerance that is negative, NaN or a fraction over 1 is a bad suite (exit 2), located at
/// its table, and `--bless` writes no golden for it.
#[test]
fn bad_tolerances_exit_with_2_before_blessing() {
    let dir = tiny_suite("tolerance");
    let text = std::fs::read_to_string(dir.join("regress.toml")).unwrap();
    for (limit, shown) in [
        ("max_abs = -1.0", "max_abs = -1"),
        ("rmse = nan", "rmse = NaN"),
        ("max_fraction = 2.0", "max_fraction = 2 is over 1"),
    ] {
        let suite = format!("{text}tolerance = {{ cpu = {{ {limit} }} }}\n");
        std::fs::write(dir.join("regress.toml"), suite).unwrap();
        let o = sdf_vao(&["regress", s(&dir), "--backend", "cpu", "--bless"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{limit}: {stderr}");
        // The tolerance is the case's sixth line, its table from column 13.
        assert!(
            stderr.contains("regress.toml:6:13: case `ball`: tolerance ") && stderr.contains(shown),
            "{limit}: {stderr}"
        );
        assert!(
            !dir.join("ball.png").exists(),
            "{limit}: no golden is blessed"
        );
    }
    std::fs::remove_dir_all(dir).ok();
}

/// An exact case that leaves out the CPU runs nowhere, and the suite says so (exit 2); a
/// GPU-only case is still blessed, from a CPU render.
#[test]
fn backend_sets_are_checked_and_gpu_only_cases_bless() {
    let dir = tiny_suite("backends");
    let manifest = std::fs::read_to_string(dir.join("regress.toml")).unwrap();
    let gpu_only = manifest.replace("backends = [\"cpu\"]", "backends = [\"gpu\"]");
    std::fs::write(
        dir.join("regress.toml"),
        gpu_only.replace("size =", "method = \"exact\"\nsize ="),
    )
    .unwrap();
    let o = sdf_vao(&["regress", s(&dir), "--backend", "cpu"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs nowhere"));
    std::fs::write(dir.join("regress.toml"), gpu_only).unwrap();
    let o = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--bless",
        "--out",
        s(&dir.join("out")),
    ]);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("blessed ball (new)"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(dir.join("ball.png").exists());
    std::fs::remove_dir_all(dir).ok();
}

/// Three shards of a suite, run as separate processes, merge into the report of the unsharded
/// run: the same rows (but their times) in the same order, the same exit code, and the same
/// failure pictures, byte for byte.
#[test]
fn merged_shards_equal_the_unsharded_run() {
    let dir = temp_dir("shards");
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut manifest = String::new();
    let cases = [
        ("plane", "none"),
        ("sphere_on_plane", "volumetric"),
        ("sphere_on_plane", "containment"),
        ("cornell", "none"),
        ("cornell", "volumetric"),
        ("csg", "normal_march"),
        ("pillars", "none"),
    ];
    for (i, (scene, method)) in cases.iter().enumerate() {
        manifest.push_str(&format!(
            "[[case]]\nname = \"c{i}-{scene}-{method}\"\nscene = {:?}\nmethod = \"{method}\"\nsize = [{}, 18]\nbackends = [\"cpu\"]\n\n",
            scenes.join(format!("{scene}.toml")).display().to_string(),
            16 + 4 * i
        ));
    }
    std::fs::write(dir.join("regress.toml"), manifest).unwrap();
    let bless = sdf_vao(&["regress", s(&dir), "--backend", "cpu", "--bless"]);
    assert!(
        bless.status.success(),
        "{}",
        String::from_utf8_lossy(&bless.stderr)
    );
    // One case fails: its golden is another's (of another size), so it writes a picture.
    std::fs::copy(
        dir.join("c0-plane-none.png"),
        dir.join("c3-cornell-none.png"),
    )
    .unwrap();

    let rows = |o: &Output| -> Vec<String> {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            // The seconds, the rows' last column, differ from run to run.
            .map(|l| {
                l.rsplit_once(' ')
                    .map_or(l, |(row, _)| row)
                    .trim_end()
                    .to_string()
            })
            .collect()
    };
    let files = |dirs: &[PathBuf]| -> Vec<(String, Vec<u8>)> {
        let mut out: Vec<(String, Vec<u8>)> = dirs
            .iter()
            .flat_map(|d| std::fs::read_dir(d).unwrap().flatten())
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "png"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        out.sort();
        out
    };
    let whole_out = dir.join("out-whole");
    let whole = sdf_vao(&[
        "regress",
        s(&dir),
        "--backend",
        "cpu",
        "--out",
        s(&whole_out),
    ]);
    assert_eq!(whole.status.code(), Some(1), "one case fails");

    let shard_outs: Vec<PathBuf> = (0..3).map(|i| dir.join(format!("out-{i}"))).collect();
    let children: Vec<std::process::Child> = shard_outs
        .iter()
        .enumerate()
        .map(|(i, out)| {
            std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"))
                .args([
                    "regress",
                    s(&dir),
                    "--backend",
                    "cpu",
                    "--jobs",
                    "1",
                    "--out",
                    s(out),
                ])
                .env("SDF_VAO_SHARD", format!("{i}/3"))
                .arg("--shard")
                .arg("env")
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        c.wait().unwrap();
    }
    let mut merge = vec!["regress", "merge"];
    merge.extend(shard_outs.iter().map(|p| s(p)));
    let merged = sdf_vao(&merge);
    assert_eq!(merged.status.code(), whole.status.code());
    assert_eq!(rows(&merged), rows(&whole));
    assert_eq!(
        rows(&whole).len(),
        cases.len() + 4,
        "header, 7 rows, the failure's 2 lines, total"
    );
    assert_eq!(files(&shard_outs), files(&[whole_out]));
    assert!(
        !files(&shard_outs).is_empty(),
        "the failing case wrote a picture"
    );

    // A missing shard is an error, not a smaller report.
    let o = sdf_vao(&["regress", "merge", s(&shard_outs[0]), s(&shard_outs[2])]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1/3 is missing"));
    std::fs::remove_dir_all(dir).ok();
}
