//! The lexical layer of a `.msh` file: its non-blank lines, the format line, the
//! `$Name` … `$EndName` sections and the fields of one record.

use super::{GmshError, Result};

/// A non-blank line of the file: its 1-based number and its text, trimmed.
#[derive(Clone, Copy, Debug)]
pub(super) struct Line<'a> {
    pub(super) number: usize,
    pub(super) text: &'a str,
}

/// At most 40 characters of a text, for quoting it in a message.
pub(super) fn excerpt(text: &str) -> String {
    let mut s: String = text.chars().take(40).collect();
    if s.len() < text.len() {
        s.push('…');
    }
    s
}

/// The file format versions read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Version {
    V22,
    V41,
}

/// Checks that the file starts with `$MeshFormat` and reads its version line: ASCII 4.1
/// or 2.2, nothing else (binary data after the version line is never looked at).
pub(super) fn read_format(lines: &[Line]) -> Result<Version> {
    let Some(first) = lines.first() else {
        return Err(GmshError::general(
            "the file is empty: expected a Gmsh mesh starting with $MeshFormat",
        ));
    };
    if first.text != "$MeshFormat" {
        return Err(GmshError::at(
            first.number,
            format!(
                "not a Gmsh .msh file: expected `$MeshFormat`, found `{}`",
                excerpt(first.text)
            ),
        ));
    }
    let record = match lines.get(1) {
        Some(l) if !l.text.starts_with('$') => Record::new(*l),
        _ => {
            return Err(GmshError::at(
                first.number,
                "$MeshFormat has no version line (expected e.g. `4.1 0 8`)",
            ))
        }
    };
    let version = match record.field(0, "the format version")? {
        "4.1" => Version::V41,
        "2.2" => Version::V22,
        other => {
            let detail = if other.parse::<f64>().is_ok() {
                format!("Gmsh format version {other} is not supported")
            } else {
                format!(
                    "expected a format version such as 4.1, found `{}`",
                    excerpt(other)
                )
            };
            return Err(GmshError::at(
                record.line,
                format!("{detail}: save the mesh as ASCII MSH 4.1 or 2.2"),
            ));
        }
    };
    match record.field(1, "the file type (0 for ASCII)")? {
        "0" => {}
        "1" => {
            return Err(GmshError::at(
                record.line,
                "binary .msh files are not supported: save the mesh as ASCII \
                 (Gmsh option Mesh.Binary = 0)",
            ))
        }
        other => {
            return Err(GmshError::at(
                record.line,
                format!(
                    "the file type must be 0 (ASCII) or 1 (binary), found `{}`",
                    excerpt(other)
                ),
            ))
        }
    }
    record.uint(2, "the data size")?;
    record.expect_len(3, "the $MeshFormat line")?;
    Ok(version)
}

/// A `$Name` … `$EndName` section of the file.
#[derive(Debug)]
pub(super) struct Section<'a> {
    /// The name without `$`.
    pub(super) name: &'a str,
    /// Line of `$Name`.
    pub(super) start: usize,
    /// Line of `$EndName`.
    pub(super) end: usize,
    /// The non-blank lines in between.
    pub(super) body: Vec<Line<'a>>,
}

/// Sections whose lines never start with `$`: inside them a `$` line means the closing
/// line is missing.
pub(super) const STRICT_SECTIONS: [&str; 6] = [
    "MeshFormat",
    "PhysicalNames",
    "Entities",
    "PartitionedEntities",
    "Nodes",
    "Elements",
];

/// All sections of the file, in order.
pub(super) struct Sections<'a> {
    pub(super) list: Vec<Section<'a>>,
}

impl<'a> Sections<'a> {
    /// Cuts the file into sections; text outside sections and unclosed sections are errors.
    pub(super) fn split(lines: &[Line<'a>]) -> Result<Self> {
        let mut list = Vec::new();
        let mut rest = lines.iter();
        while let Some(start) = rest.next() {
            let name = section_name(start)?;
            let close = format!("$End{name}");
            let strict = STRICT_SECTIONS.contains(&name);
            let mut body = Vec::new();
            let end = loop {
                let Some(line) = rest.next() else {
                    return Err(GmshError::at(
                        start.number,
                        format!(
                            "section ${name} is not closed: `{close}` is missing (truncated file?)"
                        ),
                    ));
                };
                if line.text == close {
                    break line.number;
                }
                if strict && line.text.starts_with('$') {
                    return Err(GmshError::at(
                        line.number,
                        format!(
                            "`{}` inside section ${name} (opened at line {}): `{close}` is missing",
                            excerpt(line.text),
                            start.number
                        ),
                    ));
                }
                body.push(*line);
            };
            list.push(Section {
                name,
                start: start.number,
                end,
                body,
            });
        }
        Ok(Sections { list })
    }

    /// The section of that name, if any; a second one is an error.
    pub(super) fn find(&self, name: &str) -> Result<Option<&Section<'a>>> {
        let mut found = self.list.iter().filter(|s| s.name == name);
        let first = found.next();
        if let (Some(a), Some(b)) = (first, found.next()) {
            return Err(GmshError::at(
                b.start,
                format!(
                    "a second ${name} section (the first is at line {}): not supported",
                    a.start
                ),
            ));
        }
        Ok(first)
    }

    /// The section of that name, which must be present.
    pub(super) fn require(&self, name: &str) -> Result<&Section<'a>> {
        self.find(name)?.ok_or_else(|| {
            GmshError::general(format!("the file has no ${name} section (truncated file?)"))
        })
    }
}

/// The name of the section a line opens.
pub(super) fn section_name<'a>(line: &Line<'a>) -> Result<&'a str> {
    let Some(name) = line.text.strip_prefix('$') else {
        return Err(GmshError::at(
            line.number,
            format!(
                "unexpected text outside any $Section: `{}`",
                excerpt(line.text)
            ),
        ));
    };
    if name.starts_with("End") {
        return Err(GmshError::at(
            line.number,
            format!("`${name}` closes a section that was never opened"),
        ));
    }
    if name.is_empty() || name.contains(char::is_whitespace) {
        return Err(GmshError::at(
            line.number,
            format!("`{}` is not a section header", excerpt(line.text)),
        ));
    }
    Ok(name)
}

/// Reads a section's lines one record (line) at a time.
pub(super) struct Cursor<'s, 'a> {
    pub(super) section: &'s Section<'a>,
    pub(super) pos: usize,
}

impl<'s, 'a> Cursor<'s, 'a> {
    pub(super) fn new(section: &'s Section<'a>) -> Self {
        Cursor { section, pos: 0 }
    }

    /// The next record; at the end of the section, an error saying `what` was expected.
    pub(super) fn next(&mut self, what: &str) -> Result<Record<'a>> {
        let line = self.section.body.get(self.pos).ok_or_else(|| {
            GmshError::at(
                self.section.end,
                format!(
                    "${} ends here, but {what} was expected (truncated section or wrong count)",
                    self.section.name
                ),
            )
        })?;
        self.pos += 1;
        Ok(Record::new(*line))
    }

    /// Checks that every record of the section has been read.
    pub(super) fn finish(&self) -> Result<()> {
        match self.section.body.get(self.pos) {
            Some(line) => Err(GmshError::at(
                line.number,
                format!(
                    "unexpected data in ${}: more records than its counts declare",
                    self.section.name
                ),
            )),
            None => Ok(()),
        }
    }
}

/// "1 field", "3 fields".
pub(super) fn fields(n: usize) -> String {
    if n == 1 {
        "1 field".to_string()
    } else {
        format!("{n} fields")
    }
}

/// One line of a section split into whitespace-separated fields.
pub(super) struct Record<'a> {
    pub(super) line: usize,
    pub(super) text: &'a str,
    pub(super) fields: Vec<&'a str>,
}

impl<'a> Record<'a> {
    pub(super) fn new(line: Line<'a>) -> Self {
        Record {
            line: line.number,
            text: line.text,
            fields: line.text.split_whitespace().collect(),
        }
    }

    /// Field `i` (0-based), described as `what` if it is missing.
    pub(super) fn field(&self, i: usize, what: &str) -> Result<&'a str> {
        self.fields.get(i).copied().ok_or_else(|| {
            GmshError::at(
                self.line,
                format!(
                    "expected {what} (field {}), found the end of the line",
                    i + 1
                ),
            )
        })
    }

    /// Field `i` as a non-negative integer (counts, node and element tags, types).
    pub(super) fn uint(&self, i: usize, what: &str) -> Result<u64> {
        let s = self.field(i, what)?;
        s.parse().map_err(|_| {
            GmshError::at(
                self.line,
                format!(
                    "expected a non-negative integer for {what}, found `{}`",
                    excerpt(s)
                ),
            )
        })
    }

    /// Field `i` as a count.
    pub(super) fn count(&self, i: usize, what: &str) -> Result<usize> {
        let n = self.uint(i, what)?;
        usize::try_from(n).map_err(|_| GmshError::at(self.line, format!("{what} {n} is too large")))
    }

    /// Field `i` as a signed integer (entity and physical tags).
    pub(super) fn int(&self, i: usize, what: &str) -> Result<i64> {
        let s = self.field(i, what)?;
        s.parse().map_err(|_| {
            GmshError::at(
                self.line,
                format!("expected an integer for {what}, found `{}`", excerpt(s)),
            )
        })
    }

    /// Field `i` as a finite real number.
    pub(super) fn float(&self, i: usize, what: &str) -> Result<f64> {
        let s = self.field(i, what)?;
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(GmshError::at(
                self.line,
                format!(
                    "expected a finite number for {what}, found `{}`",
                    excerpt(s)
                ),
            )),
        }
    }

    /// Checks that the line has at least `n` fields.
    pub(super) fn require_len(&self, n: usize, what: &str) -> Result<()> {
        if self.fields.len() < n {
            return Err(GmshError::at(
                self.line,
                format!(
                    "{what}: expected at least {}, found {}",
                    fields(n),
                    self.fields.len()
                ),
            ));
        }
        Ok(())
    }

    /// Checks that the line has exactly `n` fields.
    pub(super) fn expect_len(&self, n: usize, what: &str) -> Result<()> {
        if self.fields.len() != n {
            return Err(GmshError::at(
                self.line,
                format!(
                    "{what}: expected {}, found {}",
                    fields(n),
                    self.fields.len()
                ),
            ));
        }
        Ok(())
    }

    /// The text after the first `n` fields, trimmed.
    pub(super) fn rest_after(&self, n: usize) -> &'a str {
        let mut rest = self.text.trim_start();
        for _ in 0..n {
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            rest = rest[end..].trim_start();
        }
        rest.trim_end()
    }
}
