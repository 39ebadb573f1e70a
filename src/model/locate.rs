//! Where things are in the model file: key paths ↔ byte spans ↔ lines.
//!
//! Built once from the parsed document (`toml::de::DeTable`, which keeps the span of every
//! key and value), it answers "which line is `section[2].layers[3].thickness` on?" for the
//! semantic checks, and "which key is at this span?" for the parser's and serde's errors.
//!
//! Key paths: table keys joined by `.`, array elements as `[i]` with `i` counted from 1 in file
//! order (`section[1]` is the first `[[section]]`, `stiffness[2][3]` the third number of the
//! second row), the same way component indices are counted in the FMU's variable names.

use super::error::{Fault, ModelError};
use std::ops::Range;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// One key or array element of the document.
#[derive(Clone, Debug)]
struct Entry {
    /// Its key path.
    path: String,
    /// Span of the key (table entries) or of the value (array elements): where its line is.
    anchor: Range<usize>,
    /// Span from the key to the end of the value.
    extent: Range<usize>,
    /// A float that is NaN or infinite.
    non_finite: bool,
}

/// Key paths and lines of one model file.
#[derive(Clone, Debug)]
pub(crate) struct Locator {
    /// The file's name as the user gave it.
    file: String,
    /// Byte offset of the start of each line.
    line_starts: Vec<usize>,
    /// Every key and array element, parents before children.
    entries: Vec<Entry>,
}

impl Locator {
    /// Indexes the document `doc` parsed from `text`, for errors naming `file`.
    pub fn new(file: &str, text: &str, doc: &Spanned<DeTable<'_>>) -> Self {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        let mut locator = Locator {
            file: file.to_string(),
            line_starts,
            entries: Vec::new(),
        };
        locator.add_table("", doc.get_ref());
        locator
    }

    fn add_table(&mut self, prefix: &str, table: &DeTable<'_>) {
        for (key, value) in table.iter() {
            let segment = segment(key.get_ref());
            let path = if prefix.is_empty() {
                segment
            } else {
                format!("{prefix}.{segment}")
            };
            let anchor = key.span();
            let extent = anchor.start.min(value.span().start)..value.span().end.max(anchor.end);
            self.add_value(path, anchor, extent, value);
        }
    }

    fn add_value(
        &mut self,
        path: String,
        anchor: Range<usize>,
        extent: Range<usize>,
        value: &Spanned<DeValue<'_>>,
    ) {
        let non_finite = value.get_ref().as_float().is_some_and(|f| {
            let digits = f.as_str().trim_start_matches(['+', '-']);
            digits == "nan" || digits == "inf"
        });
        self.entries.push(Entry {
            path: path.clone(),
            anchor,
            extent,
            non_finite,
        });
        match value.get_ref() {
            DeValue::Table(table) => self.add_table(&path, table),
            DeValue::Array(items) => {
                for (i, item) in items.iter().enumerate() {
                    let span = item.span();
                    self.add_value(format!("{path}[{}]", i + 1), span.clone(), span, item);
                }
            }
            _ => {}
        }
    }

    /// 1-based line of a byte offset.
    fn line_of_offset(&self, offset: usize) -> usize {
        self.line_starts.partition_point(|&start| start <= offset)
    }

    /// The line of `path`, or of its nearest parent present in the file (a missing key with a
    /// default is reported at its table).
    pub fn line(&self, path: &str) -> Option<usize> {
        let mut path = path;
        loop {
            if let Some(entry) = self.entries.iter().find(|e| e.path == path) {
                return Some(self.line_of_offset(entry.anchor.start));
            }
            path = parent(path)?;
        }
    }

    /// The innermost key whose extent contains `span`; failing that, the last key that starts
    /// before it (a syntax error after the last complete key).
    fn path_at(&self, span: &Range<usize>) -> String {
        let inside = self
            .entries
            .iter()
            .filter(|e| e.extent.start <= span.start && span.end <= e.extent.end)
            .min_by_key(|e| e.extent.len());
        let before = || {
            self.entries
                .iter()
                .filter(|e| e.extent.start <= span.start)
                .max_by_key(|e| e.extent.start)
        };
        inside
            .or_else(before)
            .map_or_else(|| "(top level)".to_string(), |e| e.path.clone())
    }

    /// The first NaN or infinite number in the file, as a fault.
    pub fn non_finite(&self) -> Option<Fault> {
        self.entries
            .iter()
            .filter(|e| e.non_finite)
            .min_by_key(|e| e.anchor.start)
            .map(|e| {
                Fault::new(
                    &e.path,
                    "must be a finite number (nan and inf are not allowed)",
                )
            })
    }

    /// A semantic fault, located.
    pub fn error(&self, fault: Fault) -> ModelError {
        ModelError {
            file: self.file.clone(),
            line: self.line(&fault.key),
            key: fault.key,
            message: fault.message,
        }
    }

    /// A syntax error (from the parser) or a type error (from serde), located by its span.
    pub fn toml_error(&self, error: &toml::de::Error) -> ModelError {
        let message = plain_words(error.message());
        let Some(span) = error.span() else {
            return ModelError {
                file: self.file.clone(),
                line: None,
                key: "(top level)".to_string(),
                message,
            };
        };
        let mut key = self.path_at(&span);
        // serde names a missing field only in the message; the span is its table's
        if let Some(field) = message
            .strip_prefix("missing field `")
            .and_then(|rest| rest.strip_suffix('`'))
        {
            key = if key == "(top level)" {
                field.to_string()
            } else {
                format!("{key}.{field}")
            };
        }
        ModelError {
            file: self.file.clone(),
            line: Some(self.line_of_offset(span.start)),
            key,
            message,
        }
    }
}

/// A key as it appears in a path: bare when TOML allows it bare, else quoted and escaped
/// (so that `"a.b"` and control characters stay readable and unambiguous).
fn segment(key: &str) -> String {
    if !key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        key.to_string()
    } else {
        format!("\"{}\"", key.escape_debug())
    }
}

/// The parent of a key path: `a.b[2]` → `a.b`, `a.b` → `a`, `a` → none.
fn parent(path: &str) -> Option<&str> {
    let cut = path.rfind(['.', '['])?;
    Some(&path[..cut])
}

/// serde's Rust type names in words a model author knows.
fn plain_words(message: &str) -> String {
    message
        .replace("expected f64", "expected a number")
        .replace("expected usize", "expected a whole number >= 0")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn locator(text: &str) -> Locator {
        Locator::new("m.toml", text, &DeTable::parse(text).unwrap())
    }

    #[test]
    fn paths_of_tables_arrays_and_inline_tables_have_their_lines() {
        let text = "[model]\nname = \"x\"\n\n[[section]]\nname = \"a\"\n\n[[section]]\n\
                    layers = [\n  { thickness = 1.0 },\n  { thickness = 2.0 },\n]\n\
                    k = [[1.0, 2.0],\n     [3.0, 4.0]]\n";
        let l = locator(text);
        assert_eq!(l.line("model.name"), Some(2));
        assert_eq!(l.line("section[1]"), Some(4));
        assert_eq!(l.line("section[2]"), Some(7));
        assert_eq!(l.line("section[2].layers[2].thickness"), Some(10));
        assert_eq!(l.line("section[2].k[2][1]"), Some(13));
        // a key that is not in the file falls back to its table
        assert_eq!(l.line("section[1].element"), Some(4));
        assert_eq!(l.line("beam.order"), None);
    }

    #[test]
    fn spans_map_back_to_the_innermost_key() {
        let text = "[a]\nb = [{ c = 1.0, d = 2.0 }]\n";
        let l = locator(text);
        let at = |s: &str| {
            let i = text.find(s).unwrap();
            l.path_at(&(i..i + s.len()))
        };
        assert_eq!(at("2.0"), "a.b[1].d");
        assert_eq!(at("c"), "a.b[1].c");
        assert_eq!(at("[a]"), "a");
    }

    #[test]
    fn odd_keys_are_quoted() {
        let l = locator("\"a.b\" = 1\n[t]\n\"\" = 2\n");
        assert_eq!(l.line("\"a.b\""), Some(1));
        assert_eq!(l.line("t.\"\""), Some(3));
    }

    #[test]
    fn finds_nan_and_infinity() {
        assert!(locator("x = 1.0\ny = [2.0, 3.0]\n").non_finite().is_none());
        let f = locator("x = 1.0\ny = [2.0, -inf]\nz = nan\n").non_finite();
        assert_eq!(f.unwrap().key, "y[2]");
    }
}
