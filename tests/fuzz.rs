//! A bounded, structure-aware mutation fuzzer of the scene parser and validator and of the
//! regression manifest, seeded from `scenes/`. The invariant: no input panics, and every
//! rejection is located (`file:line:col: message`, on a line of the input, in one line).
//!
//! `SDF_VAO_FUZZ_MUTANTS` sets the number of scene mutants (default 5000, about 5 s on this
//! project's 2-core machine, which `.ci/run` runs; 30,000 took 27 s, with no panic and no
//! unlocated rejection); the manifest gets a tenth as many.

mod common;

use std::path::{Path, PathBuf};

use sdf_vao::numeric::SplitMix64;

/// Fragments a mutation inserts: TOML structure, the scene language's keys and values, and
/// numbers at and past the validator's limits.
const FRAGMENTS: [&str; 40] = [
    "[[object]]\n",
    "[ao]\n",
    "[camera]\n",
    "[lighting]\n",
    "[image]\n",
    "type = \"union\"\n",
    "type = \"sphere\"\n",
    "type = \"heightfield\"\n",
    "children = [",
    "{ type = \"box\", half_extents = [1.0, 1.0, 1.0] }",
    "]",
    "[",
    "{",
    "}",
    "\"",
    "=",
    ",",
    "\n",
    "#",
    "radius = ",
    "samples = ",
    "method = \"exact\"\n",
    "pipe_model = \"march\"\n",
    "displace = { noise = { octaves = 2, resolution = 9 }, amplitude = 0.1, tile = 1.0 }\n",
    "repeat = { period = [1.0, 1.0, 1.0], count = [2, 2, 2] }\n",
    "0",
    "-0.0",
    "1e30",
    "1e31",
    "-1",
    "1e-40",
    "nan",
    "inf",
    "99999999999999999999",
    "0x7f",
    "\u{0}",
    "é",
    "\r\n",
    "\t",
    "'''",
];

/// Replacement numbers: zero, negatives, limits, overflow, non-finite, tiny.
const NUMBERS: [&str; 12] = [
    "0", "-1", "1e30", "1e31", "-1e31", "1e-40", "nan", "-inf", "0.5", "3", "65", "1e308",
];

fn mutate(rng: &mut SplitMix64, seed: &[u8], seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut text = seed.to_vec();
    let pick = |rng: &mut SplitMix64, n: usize| (rng.next_f64() * n as f64) as usize % n.max(1);
    for _ in 0..1 + pick(rng, 4) {
        let len = text.len();
        let at = pick(rng, len + 1);
        match pick(rng, 8) {
            // A byte flipped, possibly into invalid UTF-8.
            0 if len > 0 => text[at.min(len - 1)] = (rng.next_f64() * 256.0) as u8,
            // A span deleted.
            1 => {
                let end = (at + pick(rng, 40)).min(len);
                text.drain(at..end);
            }
            // A fragment inserted.
            2 | 3 => {
                let f = FRAGMENTS[pick(rng, FRAGMENTS.len())].as_bytes();
                text.splice(at..at, f.iter().copied());
            }
            // A number replaced.
            4 | 5 => {
                let starts: Vec<usize> = (0..len)
                    .filter(|&i| {
                        text[i].is_ascii_digit() && (i == 0 || !text[i - 1].is_ascii_alphanumeric())
                    })
                    .collect();
                if !starts.is_empty() {
                    let s = starts[pick(rng, starts.len())];
                    let e = (s..len)
                        .find(|&i| !(text[i].is_ascii_digit() || b".e-_".contains(&text[i])))
                        .unwrap_or(len);
                    let n = NUMBERS[pick(rng, NUMBERS.len())].as_bytes();
                    text.splice(s..e, n.iter().copied());
                }
            }
            // A line duplicated, or spliced in from another seed.
            _ => {
                let from = &seeds[pick(rng, seeds.len())];
                let lines: Vec<&[u8]> = from.split(|&b| b == b'\n').collect();
                let line = lines[pick(rng, lines.len())];
                let mut insert = line.to_vec();
                insert.push(b'\n');
                let at = text[..at]
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |i| i + 1);
                text.splice(at..at, insert);
            }
        }
    }
    text
}

/// The first line of a rejection is `file:line:col: message`, on a line of the input.
fn check_located(file: &str, text: &[u8], message: &str) -> Result<(), String> {
    let first = message.lines().next().unwrap_or("");
    let rest = first
        .strip_prefix(file)
        .and_then(|r| r.strip_prefix(':'))
        .ok_or("no file")?;
    let mut parts = rest.splitn(3, ':');
    let line: usize = parts.next().and_then(|l| l.parse().ok()).ok_or("no line")?;
    let col: usize = parts
        .next()
        .and_then(|c| c.parse().ok())
        .ok_or("no column")?;
    let what = parts.next().unwrap_or("").trim();
    let lines = text.iter().filter(|&&b| b == b'\n').count() + 1;
    if line == 0 || col == 0 || line > lines || what.is_empty() {
        return Err(format!(
            "line {line} of {lines}, column {col}, message `{what}`"
        ));
    }
    if message.len() > 4000 {
        return Err(format!("a {}-byte message", message.len()));
    }
    Ok(())
}

fn seeds() -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .expect("scenes/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| (p.display().to_string(), std::fs::read(&p).expect("reads")))
        .collect();
    out.sort();
    out
}

fn mutants() -> usize {
    std::env::var("SDF_VAO_FUZZ_MUTANTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000)
}

/// Parses `bytes` as the scene file `name` in `scenes/` would be, assets included.
fn parse(name: &str, bytes: Vec<u8>) -> Result<(), String> {
    let text = sdf_vao::files::utf8(name, bytes).map_err(|e| e.to_string())?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let assets = |path: &str| sdf_vao::files::read_regular(&dir.join(path));
    sdf_vao::scene::parse_with_assets(name, &text, &assets)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn mutated_scenes_never_panic_and_every_rejection_is_located() {
    let seeds = seeds();
    let texts: Vec<Vec<u8>> = seeds.iter().map(|(_, t)| t.clone()).collect();
    let mut rng = SplitMix64(0x5eed);
    let (mut accepted, mut failures) = (0, Vec::new());
    let n = mutants();
    let mut slowest = (0.0f64, Vec::new());
    for i in 0..n {
        let (name, seed) = &seeds[i % seeds.len()];
        let mutant = mutate(&mut rng, seed, &texts);
        let start = std::time::Instant::now();
        let result = std::panic::catch_unwind(|| parse(name, mutant.clone()));
        let seconds = start.elapsed().as_secs_f64();
        if seconds > slowest.0 {
            slowest = (seconds, mutant.clone());
        }
        match result {
            Err(_) => failures.push(format!(
                "mutant {i} of {name} panicked:\n{}",
                String::from_utf8_lossy(&mutant)
            )),
            Ok(Ok(())) => accepted += 1,
            Ok(Err(message)) => {
                if let Err(why) = check_located(name, &mutant, &message) {
                    failures.push(format!("mutant {i} of {name}: {why}\n{message}"));
                }
            }
        }
    }
    eprintln!(
        "{n} scene mutants: {accepted} accepted, {} rejected; the slowest took {:.2} s",
        n - accepted,
        slowest.0
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// The manifest of a small suite, mutated; loaded as `regress` loads it.
#[test]
fn mutated_manifests_never_panic_and_every_rejection_is_located() {
    let dir: PathBuf = common::temp_dir("fuzz-manifest");
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let seed = format!(
        "[tolerance.gpu]\nmax_abs = 0.05\n\n[[case]]\nname = \"a\"\nscene = {:?}\nsize = [40, 30]\nmethod = \"containment\"\n\n[[case]]\nname = \"b\"\nscene = {:?}\nsamples = 4\nradius = 0.5\nbackends = [\"cpu\"]\n[case.tolerance.cpu]\nrmse = 0.01\n",
        scenes.join("plane.toml").display().to_string(),
        scenes.join("sphere_on_plane.toml").display().to_string()
    )
    .into_bytes();
    let manifest = dir.join("regress.toml");
    let file = manifest.display().to_string();
    let mut rng = SplitMix64(0xface);
    let mut failures = Vec::new();
    for i in 0..mutants() / 10 {
        let mutant = mutate(&mut rng, &seed, std::slice::from_ref(&seed));
        std::fs::write(&manifest, &mutant).expect("writes the manifest");
        match std::panic::catch_unwind(|| sdf_vao::regress::Suite::load(&dir)) {
            Err(_) => failures.push(format!(
                "manifest mutant {i} panicked:\n{}",
                String::from_utf8_lossy(&mutant)
            )),
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                // A scene's own error is located in the scene; the manifest's, in it.
                let message = e.to_string();
                let in_scene = message.starts_with(scenes.to_string_lossy().as_ref());
                if !in_scene && let Err(why) = check_located(&file, &mutant, &message) {
                    failures.push(format!("manifest mutant {i}: {why}\n{message}"));
                }
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
