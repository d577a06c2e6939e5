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
    ("lanes", 1),
    ("magma", 1),
    ("text", 1),
    ("heightmap", 2),
    ("environment", 2),
    ("scene", 3),
    ("sdf", 4),
    ("contract", 5),
    ("frame", 6),
    ("output", 6),
    ("animation", 6),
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
/// One public path per item: the library's public paths, found from the source text. Each
/// public module's `pub` items and `pub use` re-exports (globs expanded) are followed to the item
/// they name; an item reachable by two paths is an offence (a façade re-export of an item
/// whose own module is public, a module that re-exports a sibling's items).
mod public_paths {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::Path;

    /// A module: its public children, its `pub` items, and its `pub use` entries as (the name
    /// it exports, the source path's segments), a glob's name being `*`.
    #[derive(Default)]
    pub struct Module {
        pub children: BTreeMap<String, bool>,
        pub items: BTreeSet<String>,
        pub uses: Vec<(String, Vec<String>)>,
    }

    /// The statements of a file at brace depth 0, comments and string contents left out.
    fn top_level_statements(text: &str) -> Vec<String> {
        let mut out = Vec::new();
        let mut depth = 0i32;
        let mut current = String::new();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            let code: String = code.split('"').step_by(2).collect::<Vec<_>>().join("\"\"");
            for c in code.chars() {
                match c {
                    '{' => {
                        if depth == 0 {
                            current.push('{');
                        }
                        depth += 1;
                    }
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            // An item's body ends its statement; a use tree's group does not.
                            if !current.trim_start().starts_with("pub use")
                                && !current.trim_start().starts_with("pub(crate) use")
                            {
                                out.push(std::mem::take(&mut current));
                            }
                        }
                    }
                    ';' if depth == 0 => out.push(std::mem::take(&mut current)),
                    // A use tree's groups stay in its statement; a body's text does not.
                    _ if depth == 0 || current.trim_start().starts_with("pub use") => {
                        current.push(c)
                    }
                    _ => {}
                }
            }
            current.push(' ');
        }
        out
    }

    /// A use tree's leaves: (exported name, path segments).
    fn use_leaves(prefix: &[String], tree: &str, out: &mut Vec<(String, Vec<String>)>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            let head: Vec<String> = tree[..open]
                .split("::")
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let mut base = prefix.to_vec();
            base.extend(head);
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let mut depth = 0;
            let mut part = String::new();
            for c in inner.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if c == ',' && depth == 0 {
                    use_leaves(&base, &part, out);
                    part.clear();
                } else {
                    part.push(c);
                }
            }
            if !part.trim().is_empty() {
                use_leaves(&base, &part, out);
            }
            return;
        }
        let (path, alias) = match tree.split_once(" as ") {
            Some((p, a)) => (p.trim(), Some(a.trim())),
            None => (tree, None),
        };
        let mut segments = prefix.to_vec();
        segments.extend(path.split("::").map(str::trim).map(String::from));
        let last = segments.last().cloned().unwrap_or_default();
        let name = alias.map(String::from).unwrap_or(last);
        if name != "self" {
            out.push((name, segments));
        }
    }

    fn read_module(file: &Path, dir: &Path, key: &str, modules: &mut BTreeMap<String, Module>) {
        let text = std::fs::read_to_string(file).expect("a source file");
        let mut m = Module::default();
        for statement in top_level_statements(&text) {
            // Attributes (#[cfg(…)], #[derive(…)]) stand before an item on its lines.
            let mut s = statement.trim();
            while s.starts_with("#[") {
                let mut depth = 0;
                let mut end = s.len();
                for (i, c) in s.char_indices() {
                    match c {
                        '[' => depth += 1,
                        ']' => depth -= 1,
                        _ => continue,
                    }
                    if depth == 0 {
                        end = i + 1;
                        break;
                    }
                }
                s = s[end..].trim();
            }
            let words: Vec<&str> = s.split_whitespace().collect();
            let word = |i: usize| words.get(i).copied().unwrap_or("");
            let ident = |w: &str| -> String {
                w.chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect()
            };
            if (word(0) == "pub" || word(0) == "mod" || word(0).starts_with("pub("))
                && s.contains("mod ")
            {
                let public = word(0) == "pub" && word(1) == "mod";
                let at = words.iter().position(|w| *w == "mod");
                if let Some(at) = at {
                    let name = ident(word(at + 1));
                    if s.trim_end().ends_with('{') || s.contains('{') {
                        continue; // an inline module: its items are not read
                    }
                    let child = key.to_string() + "::" + &name;
                    let (f, d) = if dir.join(format!("{name}.rs")).exists() {
                        (dir.join(format!("{name}.rs")), dir.join(&name))
                    } else {
                        (dir.join(&name).join("mod.rs"), dir.join(&name))
                    };
                    if f.exists() {
                        read_module(&f, &d, &child, modules);
                    }
                    m.children.insert(name, public);
                }
                continue;
            }
            if word(0) != "pub" {
                continue;
            }
            if word(1) == "use" {
                let tree = s
                    .trim_start_matches("pub")
                    .trim_start()
                    .trim_start_matches("use");
                use_leaves(&[], tree, &mut m.uses);
                continue;
            }
            // `pub const fn`, `pub async fn`, `pub unsafe fn`: the kind is the last qualifier.
            let kinds = [
                "fn", "struct", "enum", "trait", "type", "const", "static", "union",
            ];
            let mut i = 1;
            while matches!(word(i), "const" | "async" | "unsafe") && word(i + 1) == "fn" {
                i += 1;
            }
            if kinds.contains(&word(i)) {
                m.items.insert(ident(word(i + 1)));
            }
        }
        modules.insert(key.to_string(), m);
    }

    /// Every module of the crate, keyed `crate::a::b`.
    pub fn modules(src: &Path) -> BTreeMap<String, Module> {
        let mut modules = BTreeMap::new();
        read_module(&src.join("lib.rs"), src, "crate", &mut modules);
        modules
    }

    /// The item `segments` names from module `at` (`crate`, `super`, `self` or a child first),
    /// following re-exports; `None` for another crate's item.
    fn resolve(
        modules: &BTreeMap<String, Module>,
        at: &str,
        segments: &[String],
        depth: u32,
    ) -> Option<String> {
        if depth > 16 || segments.is_empty() {
            return None;
        }
        let mut module = match segments[0].as_str() {
            "crate" => "crate".to_string(),
            "self" => at.to_string(),
            "super" => at
                .rsplit_once("::")
                .map_or("crate".into(), |(p, _)| p.to_string()),
            first if modules[at].children.contains_key(first) => format!("{at}::{first}"),
            _ => return None,
        };
        for s in &segments[1..segments.len() - 1] {
            module = match s.as_str() {
                "super" => module
                    .rsplit_once("::")
                    .map_or("crate".into(), |(p, _)| p.to_string()),
                _ => format!("{module}::{s}"),
            };
            modules.get(&module)?;
        }
        let name = segments.last()?;
        let m = modules.get(&module)?;
        if m.items.contains(name) {
            return Some(format!("{module}::{name}"));
        }
        let named = m
            .uses
            .iter()
            .filter(|(n, _)| n == name)
            .find_map(|(_, src)| resolve(modules, &module, src, depth + 1));
        named.or_else(|| {
            m.uses
                .iter()
                .filter(|(n, _)| n == "*")
                .find_map(|(_, glob)| {
                    let mut path = glob[..glob.len() - 1].to_vec();
                    path.push(name.clone());
                    resolve(modules, &module, &path, depth + 1)
                })
        })
    }

    /// Each item with its public paths.
    pub fn public_paths(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
        let modules = modules(src);
        let mut public = vec!["crate".to_string()];
        let mut i = 0;
        while i < public.len() {
            let key = public[i].clone();
            for (child, is_pub) in &modules[&key].children {
                if *is_pub && modules.contains_key(&format!("{key}::{child}")) {
                    public.push(format!("{key}::{child}"));
                }
            }
            i += 1;
        }
        let mut paths: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for key in &public {
            let m = &modules[key];
            for item in &m.items {
                paths
                    .entry(format!("{key}::{item}"))
                    .or_default()
                    .insert(format!("{key}::{item}"));
            }
            for (name, src) in &m.uses {
                let names: Vec<(String, Vec<String>)> = if name == "*" {
                    let glob = &src[..src.len() - 1];
                    let mut target = key.clone();
                    for s in glob {
                        target = match s.as_str() {
                            "crate" => "crate".into(),
                            "self" => target,
                            "super" => target
                                .rsplit_once("::")
                                .map_or("crate".into(), |(p, _)| p.to_string()),
                            _ => format!("{target}::{s}"),
                        };
                    }
                    let Some(g) = modules.get(&target) else {
                        continue;
                    };
                    g.items
                        .iter()
                        .chain(g.uses.iter().map(|(n, _)| n).filter(|n| *n != "*"))
                        .map(|n| {
                            let mut p = glob.to_vec();
                            p.push(n.clone());
                            (n.clone(), p)
                        })
                        .collect()
                } else {
                    vec![(name.clone(), src.clone())]
                };
                for (n, p) in names {
                    if let Some(id) = resolve(&modules, key, &p, 0) {
                        paths.entry(id).or_default().insert(format!("{key}::{n}"));
                    }
                }
            }
        }
        paths
    }
}

#[test]
fn no_public_item_has_two_paths() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let paths = public_paths::public_paths(&src);
    let twice: Vec<String> = paths
        .iter()
        .filter(|(_, p)| p.len() > 1)
        .map(|(id, p)| format!("{id}: {}", p.iter().cloned().collect::<Vec<_>>().join(", ")))
        .collect();
    assert!(
        twice.is_empty(),
        "{} items with two public paths:\n{}",
        twice.len(),
        twice.join("\n")
    );
    // The check follows re-exports, globs included, and leaves private modules out: the option
    // enums are the contract's, the frame is the crate root's.
    let only = |id: &str, path: &str| {
        assert_eq!(
            paths.get(id).map(|p| p.iter().cloned().collect::<Vec<_>>()),
            Some(vec![path.to_string()]),
            "{id}"
        );
    };
    only(
        "crate::scene::options::AoMethod",
        "crate::contract::AoMethod",
    );
    only(
        "crate::contract::params::AoParams",
        "crate::contract::AoParams",
    );
    only("crate::frame::Frame", "crate::Frame");
}
