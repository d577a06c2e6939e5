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
    /// The text of the offending line, without its newline.
    pub line_text: String,
    /// Width of the caret underline, in characters (at least 1).
    pub caret_len: usize,
}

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
        Self {
            file: file.to_string(),
            line: text[..start].matches('\n').count() + 1,
            column,
            message: message.into(),
            line_text,
            caret_len,
        }
    }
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
            .take(self.column - 1)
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
