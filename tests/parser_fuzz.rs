//! The parser and validator never panic: 1000+ random and mutated scene texts.

use proptest::prelude::*;

const SEEDS: [&str; 3] = [
    include_str!("../scenes/showcase.toml"),
    include_str!("../scenes/csg.toml"),
    include_str!("../scenes/hall.toml"),
];

/// Fragments that hit the validator's edges when spliced into a scene.
const FRAGMENTS: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "-1.0",
    "0",
    "1e308",
    "99999999999999999999",
    "\"x\"",
    "[",
    "]",
    "{",
    "}",
    "[[object]]\n",
    "children = [",
    "= =",
    "\u{00e9}\u{1F600}",
];

fn mutate(text: &str, ops: &[(u8, usize, usize)]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for &(op, a, b) in ops {
        if s.is_empty() {
            break;
        }
        let i = a % s.len();
        match op % 4 {
            0 => {
                let j = (i + b % 40).min(s.len());
                s.drain(i..j);
            }
            1 => {
                let frag: Vec<char> = FRAGMENTS[b % FRAGMENTS.len()].chars().collect();
                s.splice(i..i, frag);
            }
            2 => {
                let j = b % s.len();
                s.swap(i, j);
            }
            _ => {
                let line_end = s[i..]
                    .iter()
                    .position(|&c| c == '\n')
                    .map_or(s.len(), |p| i + p);
                let line: Vec<char> = s[i..line_end].to_vec();
                s.splice(line_end..line_end, line);
            }
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scenes_never_panic(
        seed in 0usize..SEEDS.len(),
        ops in prop::collection::vec((any::<u8>(), any::<usize>(), any::<usize>()), 1..8),
    ) {
        let text = mutate(SEEDS[seed], &ops);
        if let Err(e) = sdf_vao::scene::parse("fuzz.toml", &text) {
            // Errors always name a line that exists.
            prop_assert!(e.line >= 1 && e.line <= text.lines().count().max(1) + 1);
        }
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        let _ = sdf_vao::scene::parse("fuzz.toml", &text);
    }
}
