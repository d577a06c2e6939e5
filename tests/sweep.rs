//! `sdf-vao sweep`: every file it promises, with the columns and pictures it promises.

mod common;

use common::{run_cli, temp_dir};

/// Distinct colours in an image: a blank or flat picture has one or two.
fn distinct_colours(img: &image::RgbaImage) -> usize {
    let mut seen: Vec<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    seen.sort_unstable();
    seen.dedup();
    seen.len()
}

#[test]
fn sweep_writes_every_file_with_every_method() {
    let dir = temp_dir("sweep");
    let out = dir.join("out");
    let cache = dir.join("cache");
    let args = [
        "sweep",
        "scenes/sphere_on_plane.toml",
        "--size",
        "40x30",
        "--samples",
        "2,8",
        "--frames",
        "1",
        "--backend",
        "cpu",
        "--quiet",
        "-o",
        out.to_str().unwrap(),
        "--cache",
        cache.to_str().unwrap(),
    ];
    let run = run_cli(&args, &[]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );

    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for column in [
        "method",
        "samples",
        "radius",
        "options",
        "mae",
        "rmse",
        "max_error",
        "p99_error",
        "psnr",
        "ms_per_frame",
        "sdf_evals_per_pixel",
        "raytraced_mae",
        "raytraced_p99",
    ] {
        assert!(
            header.contains(&column),
            "column {column} missing: {header:?}"
        );
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()));
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // Without --methods every method the sweep knows is there.
    for method in sdf_vao::sweep::method_names() {
        assert!(
            rows.iter().any(|r| r[col("method")] == method),
            "{method} missing from the sweep"
        );
    }
    for r in &rows {
        let mae: f64 = r[col("mae")].parse().unwrap();
        let max: f64 = r[col("max_error")].parse().unwrap();
        let ms: f64 = r[col("ms_per_frame")].parse().unwrap();
        assert!(
            (0.0..=1.0).contains(&mae) && mae <= max && ms > 0.0,
            "{r:?}"
        );
    }
    // Counted evaluations. Every shaded pixel takes one plain evaluation, the open-sphere test;
    // the share `shut` of pixels it does not pass takes its n pipes. The default derivative
    // (dual numbers) gives f and ∂f/∂z from one evaluation: the paper's Taylor model takes 1 a
    // pipe, 4 segments 4, so a pixel takes 1 + n·shut and 1 + 4n·shut, whatever n; the
    // certified subdivision to depth 2 from 1 (an open chord) to 7 a pipe. The CSV rounds to
    // 0.01, so the shares agree to 0.01 / (2 · 2).
    let evals_of = |options: &str, n: &str| {
        rows.iter()
            .find(|r| {
                r[col("method")] == "volumetric"
                    && r[col("options")] == options
                    && r[col("samples")] == n
            })
            .map(|r| r[col("sdf_evals_per_pixel")].parse::<f64>().unwrap())
            .unwrap()
    };
    let per_pipe = |options: &str, n: &str, evals: f64| {
        (evals_of(options, n) - 1.0) / (n.parse::<f64>().unwrap() * evals)
    };
    for pipes in ["volume", "first_hit"] {
        let taylor = format!("pipes={pipes};model=taylor");
        let shut = per_pipe(&taylor, "8", 1.0);
        assert!(0.0 < shut && shut < 1.0, "{shut}");
        assert!(
            (per_pipe(&taylor, "2", 1.0) - shut).abs() <= 0.0025,
            "{taylor}"
        );
        let segments = "pipes=volume;model=segments;steps=4";
        assert!((per_pipe(segments, "2", 4.0) - shut).abs() <= 0.0025);
        assert!((per_pipe(segments, "8", 4.0) - shut).abs() <= 0.0025);
        let certified = per_pipe("pipes=first_hit;model=certified;steps=2", "8", 1.0);
        assert!(
            (shut - 0.0025..=7.0 * shut + 0.0025).contains(&certified),
            "{certified}"
        );
    }
    // Every variant is also scored against ray-traced AO.
    for r in &rows {
        let physical: f64 = r[col("raytraced_mae")].parse().unwrap();
        assert!((0.0..=1.0).contains(&physical), "{r:?}");
    }
    // The screen-space baselines evaluate no distance at all.
    for r in rows
        .iter()
        .filter(|r| r[col("method")] == "crytek" || r[col("method")] == "zbuffer")
    {
        assert_eq!(r[col("sdf_evals_per_pixel")], "0.00", "{r:?}");
    }

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("pareto.png") && report.contains("| volumetric |"));
    for plot in [
        "pareto.png",
        "pareto_flip.png",
        "pareto_structure.png",
        "pareto_raytraced.png",
    ] {
        let pareto = image::open(out.join(plot)).unwrap().to_rgba8();
        assert_eq!((pareto.width(), pareto.height()), (1400, 800));
        assert!(distinct_colours(&pareto) > 12, "{plot} is blank");
    }
    let grid = image::open(out.join("grid.png")).unwrap().to_rgba8();
    // Two columns of 80-pixel-wide cells (the caption is wider than the 40-pixel image) and
    // one row of two 30-pixel images per family.
    let families = sdf_vao::sweep::families(None).len() as u32;
    assert!(
        grid.width() > 2 * 80 && grid.height() > families * 60,
        "{}x{}",
        grid.width(),
        grid.height()
    );
    assert!(distinct_colours(&grid) > 32, "the contact sheet is blank");

    // A second run finds every reference in the cache.
    let again = run_cli(
        &args[..args.len()]
            .iter()
            .copied()
            .filter(|a| *a != "--quiet")
            .collect::<Vec<_>>(),
        &[],
    );
    assert!(again.status.success());
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("(0 references computed"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sweep_rejects_an_unknown_method() {
    let dir = temp_dir("sweep-bad");
    let run = run_cli(
        &[
            "sweep",
            "scenes/plane.toml",
            "--methods",
            "volumetric,ssao2",
            "-o",
            dir.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("unknown method `ssao2`"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Three shards of a sweep, run as separate processes, merge into the unsharded sweep: the
/// same CSV rows (but their times) in the same order, and the same contact sheet, byte for byte
/// (the errors and AO images do not depend on which machine ran a variant).
#[test]
fn merged_sweep_shards_equal_the_unsharded_sweep() {
    let dir = temp_dir("sweep-shards");
    let cache = dir.join("cache");
    let sweep = |out: &std::path::Path, shard: Option<usize>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sdf-vao"));
        c.current_dir(env!("CARGO_MANIFEST_DIR")).args([
            "sweep",
            "scenes/sphere_on_plane.toml",
            "--size",
            "24x18",
            "--samples",
            "1,4",
            "--methods",
            "volumetric,containment,normal_march",
            "--pipes",
            "volume",
            "--frames",
            "1",
            "--backend",
            "cpu",
            "--quiet",
            "--cache",
            cache.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        if let Some(i) = shard {
            c.args(["--shard", &format!("{i}/3")]);
        }
        c.stderr(std::process::Stdio::piped());
        c
    };
    let whole = dir.join("whole");
    let o = sweep(&whole, None).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let parts: Vec<std::path::PathBuf> = (0..3).map(|i| dir.join(format!("part-{i}"))).collect();
    let children: Vec<_> = parts
        .iter()
        .enumerate()
        .map(|(i, p)| sweep(p, Some(i)).spawn().unwrap())
        .collect();
    for c in children {
        let o = c.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let merged = dir.join("merged");
    let mut args = vec!["sweep", "merge", "-o", merged.to_str().unwrap()];
    args.extend(parts.iter().map(|p| p.to_str().unwrap()));
    let o = run_cli(&args, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Every column but ms_per_frame.
    let ms = sdf_vao::sweep::CSV_COLUMNS
        .iter()
        .position(|c| *c == "ms_per_frame")
        .unwrap();
    let rows = |d: &std::path::Path| -> Vec<String> {
        std::fs::read_to_string(d.join("results.csv"))
            .unwrap()
            .lines()
            .map(|l| {
                let mut cells: Vec<&str> = l.split(',').collect();
                cells.remove(ms);
                cells.join(",")
            })
            .collect()
    };
    assert!(rows(&whole).len() > 6, "{:?}", rows(&whole));
    assert_eq!(rows(&merged), rows(&whole));
    let sheet = |d: &std::path::Path| std::fs::read(d.join("grid.png")).unwrap();
    assert_eq!(sheet(&merged), sheet(&whole));
    std::fs::remove_dir_all(dir).ok();
}
