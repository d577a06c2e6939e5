//! The contract is the only door by which the `[ao]` settings reach a backend: codegen, the GPU
//! renderer and the CPU mirror read `contract::AoParams` (built by `AoParams::for_scene`), never the
//! scene model's `AoSettings`, so that a setting cannot reach one backend by a path the other
//! does not take (docs/architecture.md). And the modules keep the layers of `src/lib.rs`.

use std::path::Path;

/// Every line of code (comments left out) of the `.rs` file `dir` or the files under it.
fn code_lines(dir: &Path) -> Vec<(String, usize, String)> {
    let mut out = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        let entries: Vec<std::path::PathBuf> = if d.is_file() {
            vec![d.clone()]
        } else {
            std::fs::read_dir(&d)
                .expect("a source folder")
                .map(|e| e.expect("an entry").path())
                .collect()
        };
        for path in entries {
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
        "the backends read the scene's [ao] settings instead of contract::AoParams:\n{}",
        offences.join("\n")
    );
}

/// The layers of `src/lib.rs`'s list, lowest first: a module uses only its own layer's and
/// those below. Within a layer the uses must not form a cycle, and the two backends never name
/// each other (`cpu` against `codegen` and `gpu`). A new top-level module fails until it is
/// placed here. The check `../shared/tools/layers.py` makes, in the suite that CI runs.
const LAYERS: &[(&str, u8)] = &[
    ("numeric", 1),
    ("dual", 1),
    ("magma", 1),
    ("text", 1),
    ("heightmap", 2),
    ("environment", 2),
    ("scene", 3),
    ("sdf", 4),
    ("contract", 5),
    ("frame", 6),
    ("output", 6),
    ("files", 6),
    ("present", 6),
    ("picture", 6),
    ("cpu", 7),
    ("codegen", 7),
    ("gpu", 7),
    ("report", 8),
    ("shard", 8),
    ("probe", 8),
    ("regress", 8),
    ("sweep", 8),
    ("viewer", 8),
];

/// The top-level modules each module names by `crate::X` in its code.
fn module_uses() -> std::collections::BTreeMap<String, std::collections::BTreeSet<String>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut modules = std::collections::BTreeMap::new();
    for entry in std::fs::read_dir(&root).expect("src") {
        let path = entry.expect("an entry").path();
        let name = path
            .file_stem()
            .expect("a name")
            .to_string_lossy()
            .to_string();
        let is_module = if path.is_dir() {
            name != "cli" && name != "bin"
        } else {
            path.extension().is_some_and(|e| e == "rs") && name != "lib" && name != "main"
        };
        if is_module {
            modules.insert(name, path);
        }
    }
    let names: Vec<String> = modules.keys().cloned().collect();
    modules
        .iter()
        .map(|(name, path)| {
            let used = code_lines(path)
                .iter()
                .flat_map(|(_, _, code)| {
                    code.match_indices("crate::")
                        .map(|(i, _)| {
                            code[i + 7..]
                                .chars()
                                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                                .collect::<String>()
                        })
                        .collect::<Vec<_>>()
                })
                .filter(|m| m != name && names.contains(m))
                .collect();
            (name.clone(), used)
        })
        .collect()
}

#[test]
fn modules_use_only_their_layer_and_those_below() {
    let uses = module_uses();
    let layer = |m: &str| LAYERS.iter().find(|(n, _)| *n == m).map(|(_, l)| *l);
    let mut offences = Vec::new();
    for (module, used) in &uses {
        let Some(own) = layer(module) else {
            offences.push(format!("{module} is in no layer of LAYERS"));
            continue;
        };
        for u in used {
            if layer(u).is_some_and(|l| l > own) {
                offences.push(format!("{module} (layer {own}) uses {u}, above it"));
            }
            let backends = [("cpu", "codegen"), ("cpu", "gpu")];
            if backends
                .iter()
                .any(|&(a, b)| (module == a && u == b) || (module == b && u == a))
            {
                offences.push(format!(
                    "{module} uses {u}: the backends never name each other"
                ));
            }
        }
    }
    // A cycle within a layer: a module that reaches itself.
    for start in uses.keys() {
        let mut seen = std::collections::BTreeSet::new();
        let mut todo: Vec<&String> = uses[start].iter().collect();
        while let Some(m) = todo.pop() {
            if m == start {
                offences.push(format!("{start} reaches itself through its uses"));
                break;
            }
            if seen.insert(m.clone()) {
                todo.extend(uses.get(m).into_iter().flatten());
            }
        }
    }
    assert!(offences.is_empty(), "{}", offences.join("\n"));
    // The check sees uses at all: gpu uses codegen, the viewer gpu.
    assert!(uses["gpu"].contains("codegen") && uses["viewer"].contains("gpu"));
}
