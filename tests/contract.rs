//! The contract is the only door by which the `[ao]` settings reach a backend: codegen, the GPU
//! renderer and the CPU mirror read `spec::AoParams` (built by `AoParams::for_scene`), never the
//! scene model's `AoSettings`, so that a setting cannot reach one backend by a path the other
//! does not take (docs/architecture.md).

use std::path::Path;

/// Every line of code (comments left out) of the `.rs` files under `dir`.
fn code_lines(dir: &Path) -> Vec<(String, usize, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).expect("a source folder") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let text = std::fs::read_to_string(&path).expect("UTF-8 source");
                for (i, line) in text.lines().enumerate() {
                    let code = line.split("//").next().unwrap_or("");
                    out.push((path.display().to_string(), i + 1, code.to_string()));
                }
            }
        }
    }
    out
}

#[test]
fn backends_read_the_contract_not_the_settings() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut offences = Vec::new();
    for backend in ["cpu", "codegen", "gpu"] {
        for (file, n, code) in code_lines(&root.join(backend)) {
            // A string literal may name the type; code may not.
            let outside_strings: String = code.split('"').step_by(2).collect();
            let reads_settings = outside_strings.contains("AoSettings")
                || outside_strings.match_indices(".ao.").any(|(i, _)| {
                    i > 0 && outside_strings.as_bytes()[i - 1].is_ascii_alphanumeric()
                });
            if reads_settings {
                offences.push(format!("{file}:{n}: {}", code.trim()));
            }
        }
    }
    assert!(
        offences.is_empty(),
        "the backends read the scene's [ao] settings instead of spec::AoParams:\n{}",
        offences.join("\n")
    );
}
