//! Scene-file errors, located: `file:line:col: message`, the offending line and a caret.

use std::fmt;
use std::ops::Range;

/// One problem in a scene file, with its location resolved against the source text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub column: usize,
    pub message: String,
    /// The text of the offending line, without its newline; of a long line, the part around
    /// the location, with `…` where it is cut.
    pub line_text: String,
    /// Where the caret starts in `line_text`, in characters.
    pub caret_at: usize,
    /// Width of the caret underline, in characters (at least 1).
    pub caret_len: usize,
}

/// The most characters of the offending line an error shows, and of them the most before
/// the location.
const LINE_SHOWN: usize = 160;
const LINE_BEFORE: usize = 60;

impl SceneError {
    /// An error about the bytes `span` of `text` (the contents of `file`).
    pub fn at(file: &str, text: &str, span: Range<usize>, message: impl Into<String>) -> Self {
        let start = floor_char_boundary(text, span.start.min(text.len()));
        let end = floor_char_boundary(text, span.end.clamp(start, text.len()));
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let line_text = text[line_start..line_end]
            .trim_end_matches('\r')
            .to_string();
        let column = text[line_start..start].chars().count() + 1;
        let caret_len = text[start..end.min(line_end)].chars().count().max(1);
        let (line_text, caret_at, caret_len) = window(&line_text, column - 1, caret_len);
        Self {
            file: file.to_string(),
            line: text[..start].matches('\n').count() + 1,
            column,
            message: message.into(),
            line_text,
            caret_at,
            caret_len,
        }
    }
}

/// At most [`LINE_SHOWN`] characters of `line` around the caret at `at` (`len` wide), with
/// `…` where it is cut: the line, the caret's start in it, and the caret's width.
fn window(line: &str, at: usize, len: usize) -> (String, usize, usize) {
    let chars: Vec<char> = line.chars().collect();
    if chars.len() <= LINE_SHOWN {
        return (line.to_string(), at, len);
    }
    let from = at.saturating_sub(LINE_BEFORE);
    let to = (from + LINE_SHOWN).min(chars.len());
    let mut shown = String::new();
    if from > 0 {
        shown.push('…');
    }
    shown.extend(&chars[from..to]);
    if to < chars.len() {
        shown.push('…');
    }
    let caret_at = at - from + usize::from(from > 0);
    (shown, caret_at, len.min(to.saturating_sub(at)).max(1))
}

/// A value quoted in a message: control characters escaped, so the message stays one line,
/// and a long one cut, with its length said.
pub fn shown(value: &str) -> String {
    const MOST: usize = 40;
    let count = value.chars().count();
    let escaped = |s: &str| s.escape_debug().to_string();
    if count <= MOST {
        escaped(value)
    } else {
        let head: String = value.chars().take(MOST).collect();
        format!("{}… ({count} characters)", escaped(&head))
    }
}

/// A number in a message: its shortest round-trip digits, in exponent form outside
/// [1e-4, 1e16), so that 1.2e-38 and -9.223372036854776e18 print as such.
pub fn number(x: f64) -> String {
    if x == 0.0 || !x.is_finite() || (1e-4..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A vector in a message, its components as [`number`]s.
pub fn vector(v: glam::DVec3) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    while i > 0 && !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let gutter = self.line.to_string().len();
        let pad = " ".repeat(gutter);
        let indent: String = self
            .line_text
            .chars()
            .take(self.caret_at)
            .map(|c| if c == '\t' { '\t' } else { ' ' })
            .collect();
        writeln!(
            f,
            "{}:{}:{}: {}",
            self.file, self.line, self.column, self.message
        )?;
        writeln!(f, "{pad} |")?;
        writeln!(f, "{} | {}", self.line, self.line_text)?;
        write!(f, "{pad} | {indent}{}", "^".repeat(self.caret_len))
    }
}

impl std::error::Error for SceneError {}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 10,000-character value: the error shows 160 characters of its line around the
    /// location, and the message quotes 40 of the value with its length.
    #[test]
    fn long_lines_and_values_are_cut() {
        let value = "x".repeat(10_000);
        let text = format!("a = \"{value}\" # tail\n");
        let start = text.find('#').unwrap();
        let e = SceneError::at("f.toml", &text, start..start + 1, shown(&value));
        assert_eq!(
            e.column,
            5 + 10_000 + 2 + 1,
            "the true column: after `a = \"`, x…x, `\" `"
        );
        // "…", the 60 characters before the location, and "# tail", the line's end.
        assert_eq!(e.line_text.chars().count(), 1 + 60 + 6);
        assert_eq!(e.line_text.chars().nth(e.caret_at), Some('#'));
        assert_eq!(e.message, format!("{}… (10000 characters)", "x".repeat(40)));
        assert!(e.to_string().len() < 600);
        assert_eq!(shown("a\nb"), "a\\nb", "one line");
    }

    #[test]
    fn numbers_print_in_their_shortest_round_trip_form() {
        assert_eq!(number(1.2e-38), "1.2e-38");
        assert_eq!(number(-9223372036854775807.0), "-9.223372036854776e18");
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(1e30), "1e30");
        assert_eq!(number(-2.5), "-2.5");
        for x in [1.2e-38, 0.1, 1.0 / 3.0, 6.02e23, -7.5e-300] {
            assert_eq!(number(x).parse::<f64>(), Ok(x), "round trip of {x}");
        }
    }

    #[test]
    fn location_is_line_and_character_column() {
        let text = "a = 1\nbé = 2\n";
        let e = SceneError::at("s.toml", text, 10..11, "bad");
        assert_eq!((e.line, e.column), (2, 4));
        assert_eq!(e.line_text, "bé = 2");
        assert_eq!(e.to_string(), "s.toml:2:4: bad\n  |\n2 | bé = 2\n  |    ^");
    }

    #[test]
    fn span_past_the_end_is_clamped() {
        let e = SceneError::at("s.toml", "x", 5..9, "eof");
        assert_eq!((e.line, e.column), (1, 2));
    }
}
