//! Positions in TOML files: byte spans from `toml` turned into `file:line: message` errors that
//! name the key, shared by layouts and sweep files.

use std::marker::PhantomData;
use std::ops::Range;

/// A problem at a line of a file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Positioned {
    /// The file name shown in the message.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// What is wrong and how to fix it, on one line.
    pub message: String,
}

/// Turns byte spans of one text into `file:line` errors of type `E`.
pub(crate) struct Locator<'a, E> {
    text: &'a str,
    file: &'a str,
    /// Where the file's keys are documented (named in "missing key" messages).
    docs: &'a str,
    error: PhantomData<E>,
}

impl<'a, E: From<Positioned>> Locator<'a, E> {
    /// A locator for `text`, read from `file`, whose keys `docs` documents.
    pub(crate) fn new(text: &'a str, file: &'a str, docs: &'a str) -> Locator<'a, E> {
        Locator {
            text,
            file,
            docs,
            error: PhantomData,
        }
    }

    /// The 1-based line holding byte `offset` (clamped to the text).
    pub(crate) fn line_of(&self, offset: usize) -> usize {
        let mut end = offset.min(self.text.len());
        // A span from toml always starts on a char boundary, but clamp safely for any input.
        while !self.text.is_char_boundary(end) {
            end -= 1;
        }
        self.text[..end].matches('\n').count() + 1
    }

    /// An error at `span` with `message` (newlines folded so that it stays one line).
    pub(crate) fn error(&self, span: Range<usize>, message: impl Into<String>) -> E {
        E::from(Positioned {
            file: self.file.to_string(),
            line: self.line_of(span.start),
            message: one_line(&message.into()),
        })
    }

    /// The error for a TOML syntax or schema failure (unknown key, wrong type, missing key).
    ///
    /// toml names the key in its unknown-, missing- and duplicate-key messages but not in type
    /// or value errors ("invalid type: string, expected f64"), so those get the key written
    /// before the value.
    pub(crate) fn toml_error(&self, err: &toml::de::Error) -> E {
        let span = err.span().unwrap_or(0..0);
        let message = err.message().trim();
        let message = if let Some(rest) = message.strip_prefix("unknown field ") {
            let rest = rest.replacen(", expected one of ", "; the keys allowed here are ", 1);
            format!(
                "unknown key {}",
                rest.replacen(", expected ", "; the key allowed here is ", 1)
            )
        } else if let Some(key) = message.strip_prefix("missing field ") {
            format!("missing key {key}; add it ({} lists every key)", self.docs)
        } else if message.starts_with("duplicate key") {
            format!("{message}; write each key once")
        } else if let Some(key) = self.key_before(span.start) {
            format!("key `{key}`: {message}")
        } else {
            message.to_string()
        };
        self.error(span, message)
    }

    /// The key of a `key = value` whose value starts at `offset` on the same line, or the table
    /// of a `[table]` header there.
    fn key_before(&self, offset: usize) -> Option<&'a str> {
        let offset = offset.min(self.text.len());
        let prefix = self.text.get(..offset)?;
        let line = &prefix[prefix.rfind('\n').map_or(0, |i| i + 1)..];
        let is_key_char = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.' | '"');
        let key = match line.rfind('=') {
            Some(eq) => {
                let before = line[..eq].trim_end();
                &before[before.rfind(|c| !is_key_char(c)).map_or(0, |i| i + 1)..]
            }
            None if line.trim_start().starts_with('[') => line.trim_start(),
            None => return None,
        };
        let key = key.trim_matches(|c| c == '"' || c == '[' || c == ']' || c == ' ');
        (!key.is_empty()).then_some(key)
    }
}

fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug)]
    struct TestError(Positioned);

    impl From<Positioned> for TestError {
        fn from(p: Positioned) -> TestError {
            TestError(p)
        }
    }

    type Locator<'a> = super::Locator<'a, TestError>;

    #[test]
    fn type_errors_name_their_key() {
        let text = "name = \"x\"\n[[joint]]\nrange = [0, \"x\"]\n";
        let loc = Locator::new(text, "f.toml", "docs");
        let value = text.find("\"x\"]").unwrap();
        assert_eq!(loc.key_before(value), Some("range"));
        assert_eq!(loc.key_before(text.find("]]").unwrap()), Some("joint"));
    }

    #[test]
    fn lines_count_from_one_and_clamp() {
        let loc = Locator::new("a\nb\nc", "f.toml", "docs");
        assert_eq!(loc.line_of(0), 1);
        assert_eq!(loc.line_of(2), 2);
        assert_eq!(loc.line_of(4), 3);
        assert_eq!(loc.line_of(99), 3);
        let err = loc.error(2..3, "bad\n  thing");
        assert_eq!(loc.key_before(0), None);
        assert_eq!(
            (err.0.file.as_str(), err.0.line, err.0.message.as_str()),
            ("f.toml", 2, "bad thing")
        );
    }
}
