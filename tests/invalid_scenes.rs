//! Every file in `scenes/invalid/` is rejected by `sdf-vao check` with exit code 2 and the
//! message kept beside it in `<name>.stderr`. A missing snapshot fails; `SDF_VAO_BLESS=1`
//! writes the snapshots instead.

use std::path::Path;
use std::process::Command;

#[test]
fn invalid_scenes_match_their_snapshots() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bless = std::env::var_os("SDF_VAO_BLESS").is_some();
    let mut scenes: Vec<_> = std::fs::read_dir(root.join("scenes/invalid"))
        .expect("scenes/invalid exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(
        scenes.len() >= 15,
        "at least 15 broken scenes, one per kind of error"
    );
    let mut failures = Vec::new();
    for scene in &scenes {
        let rel = scene.strip_prefix(root).expect("inside the crate");
        let out = Command::new(env!("CARGO_BIN_EXE_sdf-vao"))
            .current_dir(root)
            .arg("check")
            .arg(rel)
            .output()
            .expect("runs");
        let stderr = String::from_utf8_lossy(&out.stderr).to_string();
        assert!(
            !stderr.contains("panicked"),
            "{}: panicked\n{stderr}",
            rel.display()
        );
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}: exit code\n{stderr}",
            rel.display()
        );
        let snapshot = scene.with_extension("stderr");
        if bless {
            std::fs::write(&snapshot, &stderr).expect("writes snapshot");
            continue;
        }
        match std::fs::read_to_string(&snapshot) {
            Ok(want) if want == stderr => {}
            Ok(want) => failures.push(format!(
                "{}: message changed\n--- snapshot\n{want}\n--- now\n{stderr}",
                rel.display()
            )),
            Err(_) => failures.push(format!(
                "{}: no snapshot {} (run with SDF_VAO_BLESS=1 to write it)\n{stderr}",
                rel.display(),
                snapshot.display()
            )),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
