//! Plan text and where things are in it: offsets into line and column, and a whole-word search.
//!
//! serde gives no positions, so the compiler finds each entry again in the
//! text. Entries come in file order, so every search starts where the last
//! one ended and a whole file is scanned about once: the work is linear in
//! its size.

use crate::assets::AssetError;

/// One plan file's text.
#[derive(Debug, Clone)]
pub struct Source {
    /// The file's name, as messages give it.
    pub origin: String,
    /// Its text.
    pub text: String,
    line_starts: Vec<usize>,
}

impl Source {
    /// A file's text, named `origin` in messages.
    pub fn new(origin: String, text: String) -> Source {
        let mut line_starts = vec![0];
        line_starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Source {
            origin,
            text,
            line_starts,
        }
    }

    /// The line and column (from 1, columns in characters) of an offset.
    pub fn position(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let start = self.line_starts[line - 1];
        let column = self
            .text
            .get(start..offset)
            .map_or(0, |l| l.chars().count());
        (line, column + 1)
    }

    /// Where an offset is, as messages name a place: `origin:line:column`.
    pub fn place(&self, offset: usize) -> String {
        let (line, column) = self.position(offset);
        format!("{}:{line}:{column}", self.origin)
    }

    /// The offset of the first occurrence of `needle` as a whole word, at or
    /// after `from` and outside `//` comments; `from` when there is none.
    pub fn find(&self, needle: &str, from: usize) -> usize {
        self.try_find(needle, from).unwrap_or(from)
    }

    /// As [`Source::find`], `None` when there is none.
    pub fn try_find(&self, needle: &str, from: usize) -> Option<usize> {
        let word = |c: Option<char>| c.is_some_and(|c| c.is_alphanumeric() || c == '_');
        let mut at = from;
        while let Some(i) = self.text.get(at..).and_then(|t| t.find(needle)) {
            let start = at + i;
            let end = start + needle.len();
            let clean = (needle.starts_with('"') || !word(self.text[..start].chars().next_back()))
                && (needle.ends_with('"') || !word(self.text[end..].chars().next()));
            let line = self.line_starts.partition_point(|&s| s <= start);
            let line_start = self.line_starts[line - 1];
            if clean && !self.text[line_start..start].contains("//") {
                return Some(start);
            }
            at = end;
        }
        None
    }

    /// An error at an offset.
    pub fn error(&self, offset: usize, reason: String) -> AssetError {
        let (line, column) = self.position(offset);
        AssetError::Parse {
            path: self.origin.clone(),
            line,
            column,
            reason,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lines_and_characters() {
        let s = Source::new("p.ron".into(), "ab\nçd x\n\nend".into());
        assert_eq!(s.position(0), (1, 1));
        assert_eq!(s.position(3), (2, 1));
        assert_eq!(s.position(s.text.find('x').unwrap()), (2, 4));
        assert_eq!(s.position(s.text.find("end").unwrap()), (4, 1));
        assert_eq!(s.position(10_000), (4, 4));
        assert_eq!(s.place(s.text.find('x').unwrap()), "p.ron:2:4");
    }

    #[test]
    fn find_takes_whole_words_outside_comments() {
        let s = Source::new("p".into(), "HasBallX // HasBall\n HasBall \"a\"".into());
        assert_eq!(s.find("HasBall", 0), 21);
        assert_eq!(s.find("\"a\"", 0), 29);
        assert_eq!(s.try_find("Missing", 0), None);
        assert_eq!(s.find("Missing", 5), 5);
    }
}
