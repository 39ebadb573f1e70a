//! Reader for Gmsh `.msh` section meshes, ASCII formats 4.1 and 2.2 (detected from
//! `$MeshFormat`; binary files and other versions are rejected).
//!
//! What is read, and how it maps onto a [`Mesh`]:
//! - Node coordinates: Gmsh x → section x2, y → x3. Every node used by a 2D element must
//!   have the same z (within 1e-9 of the mesh's in-plane size); z itself is discarded.
//! - 2D elements by Gmsh type: 2 (3-node triangle) → T3, 3 (4-node quadrangle) → Q4,
//!   9 (6-node triangle) → T6, 16 (8-node quadrangle) → Q8; Gmsh's node orders are ours
//!   (see [`ElementKind`]). Type 10 (9-node quadrangle) is read as a Q8: its ninth (centre)
//!   node is dropped, so geometry and field become serendipity ones. Other 2D types
//!   (cubic and higher triangles and quadrangles, polygons) and all 3D elements are errors;
//!   0D and 1D elements (points, lines) are ignored.
//! - Materials: each 2D element's physical group (format 2.2: the element's first tag;
//!   format 4.1: the physical tags of its surface entity in `$Entities`) is looked up in
//!   `$PhysicalNames` (dimension 2), and its name in the material list. A surface in several
//!   physical groups is accepted when exactly one of them names a material. Format 2.2 writes
//!   such an element once per group (under the same tag or, from recent Gmsh, a new one):
//!   elements of the same kind with the same nodes are merged into one.
//! - Orientation: elements whose corners run clockwise (Gmsh surfaces with normal −z) are
//!   renumbered counter-clockwise, mid-side nodes following their edges.
//! - Nodes no 2D element uses are dropped ([`Mesh::compact`]); the result passes
//!   [`Mesh::validate`], whose complaints are reported with the file's element and node tags.
//!
//! Every error carries the 1-based line of the `.msh` text where it was found, when there
//! is one; no input makes the reader panic.

use super::mesh::{Element, Mesh, MeshError};
use super::shape::ElementKind;
use nalgebra::Matrix3;
use std::collections::HashMap;
use std::fmt;

/// Error with the 1-based line of the .msh text where it was found (None if not line-specific).
#[derive(Clone, Debug, PartialEq)]
pub struct GmshError {
    /// 1-based line number in the `.msh` text, if the error is tied to one line.
    pub line: Option<usize>,
    /// What is wrong, in words meant for the user.
    pub message: String,
}

impl GmshError {
    /// An error found at a given line.
    fn at(line: usize, message: impl Into<String>) -> Self {
        GmshError {
            line: Some(line),
            message: message.into(),
        }
    }

    /// An error about the file as a whole.
    fn general(message: impl Into<String>) -> Self {
        GmshError {
            line: None,
            message: message.into(),
        }
    }
}

impl fmt::Display for GmshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "line {line}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for GmshError {}

type Result<T> = std::result::Result<T, GmshError>;

/// Reads a Gmsh mesh (ASCII, format 4.1 or 2.2) as a section mesh whose element materials
/// are indices into `material_names`, matched against the names of the 2D physical groups.
/// The mesh returned is compacted and valid ([`Mesh::validate`] with
/// `material_names.len()` materials).
///
/// `text` is the whole file. Read it with `String::from_utf8_lossy`: a binary `.msh` is
/// not valid UTF-8, and that way it reaches this reader, which explains the problem.
pub fn read_msh(text: &str, material_names: &[&str]) -> std::result::Result<Mesh, GmshError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let lines: Vec<Line> = text
        .lines()
        .enumerate()
        .map(|(i, l)| Line {
            number: i + 1,
            text: l.trim(),
        })
        .filter(|l| !l.text.is_empty())
        .collect();
    let version = read_format(&lines)?;
    let sections = Sections::split(&lines)?;
    let raw = match version {
        Version::V41 => parse_v41(&sections)?,
        Version::V22 => parse_v22(&sections)?,
    };
    build(&raw, material_names)
}

// ---------------------------------------------------------------------------------------
// Lines, sections and records
// ---------------------------------------------------------------------------------------

/// A non-blank line of the file: its 1-based number and its text, trimmed.
#[derive(Clone, Copy, Debug)]
struct Line<'a> {
    number: usize,
    text: &'a str,
}

/// At most 40 characters of a text, for quoting it in a message.
fn excerpt(text: &str) -> String {
    let mut s: String = text.chars().take(40).collect();
    if s.len() < text.len() {
        s.push('…');
    }
    s
}

/// The file format versions read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Version {
    V22,
    V41,
}

/// Checks that the file starts with `$MeshFormat` and reads its version line: ASCII 4.1
/// or 2.2, nothing else (binary data after the version line is never looked at).
fn read_format(lines: &[Line]) -> Result<Version> {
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
struct Section<'a> {
    /// The name without `$`.
    name: &'a str,
    /// Line of `$Name`.
    start: usize,
    /// Line of `$EndName`.
    end: usize,
    /// The non-blank lines in between.
    body: Vec<Line<'a>>,
}

/// Sections whose lines never start with `$`: inside them a `$` line means the closing
/// line is missing.
const STRICT_SECTIONS: [&str; 6] = [
    "MeshFormat",
    "PhysicalNames",
    "Entities",
    "PartitionedEntities",
    "Nodes",
    "Elements",
];

/// All sections of the file, in order.
struct Sections<'a> {
    list: Vec<Section<'a>>,
}

impl<'a> Sections<'a> {
    /// Cuts the file into sections; text outside sections and unclosed sections are errors.
    fn split(lines: &[Line<'a>]) -> Result<Self> {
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
    fn find(&self, name: &str) -> Result<Option<&Section<'a>>> {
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
    fn require(&self, name: &str) -> Result<&Section<'a>> {
        self.find(name)?.ok_or_else(|| {
            GmshError::general(format!("the file has no ${name} section (truncated file?)"))
        })
    }
}

/// The name of the section a line opens.
fn section_name<'a>(line: &Line<'a>) -> Result<&'a str> {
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
struct Cursor<'s, 'a> {
    section: &'s Section<'a>,
    pos: usize,
}

impl<'s, 'a> Cursor<'s, 'a> {
    fn new(section: &'s Section<'a>) -> Self {
        Cursor { section, pos: 0 }
    }

    /// The next record; at the end of the section, an error saying `what` was expected.
    fn next(&mut self, what: &str) -> Result<Record<'a>> {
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
    fn finish(&self) -> Result<()> {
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
fn fields(n: usize) -> String {
    if n == 1 {
        "1 field".to_string()
    } else {
        format!("{n} fields")
    }
}

/// One line of a section split into whitespace-separated fields.
struct Record<'a> {
    line: usize,
    text: &'a str,
    fields: Vec<&'a str>,
}

impl<'a> Record<'a> {
    fn new(line: Line<'a>) -> Self {
        Record {
            line: line.number,
            text: line.text,
            fields: line.text.split_whitespace().collect(),
        }
    }

    /// Field `i` (0-based), described as `what` if it is missing.
    fn field(&self, i: usize, what: &str) -> Result<&'a str> {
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
    fn uint(&self, i: usize, what: &str) -> Result<u64> {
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
    fn count(&self, i: usize, what: &str) -> Result<usize> {
        let n = self.uint(i, what)?;
        usize::try_from(n).map_err(|_| GmshError::at(self.line, format!("{what} {n} is too large")))
    }

    /// Field `i` as a signed integer (entity and physical tags).
    fn int(&self, i: usize, what: &str) -> Result<i64> {
        let s = self.field(i, what)?;
        s.parse().map_err(|_| {
            GmshError::at(
                self.line,
                format!("expected an integer for {what}, found `{}`", excerpt(s)),
            )
        })
    }

    /// Field `i` as a finite real number.
    fn float(&self, i: usize, what: &str) -> Result<f64> {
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
    fn require_len(&self, n: usize, what: &str) -> Result<()> {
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
    fn expect_len(&self, n: usize, what: &str) -> Result<()> {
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
    fn rest_after(&self, n: usize) -> &'a str {
        let mut rest = self.text.trim_start();
        for _ in 0..n {
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            rest = rest[end..].trim_start();
        }
        rest.trim_end()
    }
}

// ---------------------------------------------------------------------------------------
// What both formats are read into
// ---------------------------------------------------------------------------------------

/// A node of the file.
#[derive(Debug)]
struct RawNode {
    tag: u64,
    xyz: [f64; 3],
    line: usize,
}

/// A 2D element of the file, before materials are assigned.
#[derive(Debug)]
struct RawElement {
    tag: u64,
    line: usize,
    /// The kind it becomes.
    kind: ElementKind,
    /// Node tags as in the file (a 9-node quadrangle keeps its centre node here).
    nodes: Vec<u64>,
    /// Physical tags of the groups it belongs to.
    groups: Vec<i64>,
    /// Its surface entity (format 4.1), for messages.
    surface: Option<i64>,
}

impl RawElement {
    /// "element 7" or "element 7 (surface 2)", for messages.
    fn describe(&self) -> String {
        match self.surface {
            Some(s) => format!("element {} (surface {s})", self.tag),
            None => format!("element {}", self.tag),
        }
    }
}

/// A physical group name and the line it was given at.
#[derive(Debug)]
struct PhysicalName {
    name: String,
    line: usize,
}

/// Physical names by (dimension, physical tag).
type PhysicalNames = HashMap<(u64, i64), PhysicalName>;

/// The nodes, 2D elements and physical names of a file, in either format.
#[derive(Debug, Default)]
struct RawMesh {
    nodes: Vec<RawNode>,
    node_index: HashMap<u64, usize>,
    elements: Vec<RawElement>,
    element_index: HashMap<u64, usize>,
    element_by_nodes: HashMap<(ElementKind, Vec<u64>), usize>,
    names: PhysicalNames,
}

impl RawMesh {
    /// Adds a node; a tag given twice is an error.
    fn add_node(&mut self, tag: u64, xyz: [f64; 3], line: usize) -> Result<()> {
        if let Some(&i) = self.node_index.get(&tag) {
            return Err(GmshError::at(
                line,
                format!(
                    "node {tag} is defined twice (first at line {})",
                    self.nodes[i].line
                ),
            ));
        }
        self.node_index.insert(tag, self.nodes.len());
        self.nodes.push(RawNode { tag, xyz, line });
        Ok(())
    }

    /// Adds a 2D element. A tag given twice is an error. An element with the same kind and
    /// nodes as an earlier one is that element again: format 2.2 writes an element once for
    /// each of its physical groups (under the same or a new tag), so the groups merge.
    fn add_element(&mut self, el: RawElement) -> Result<()> {
        if let Some(&i) = self.element_index.get(&el.tag) {
            let first = &self.elements[i];
            if first.kind != el.kind || first.nodes != el.nodes {
                return Err(GmshError::at(
                    el.line,
                    format!(
                        "element {} is defined twice, with different nodes (first at line {})",
                        el.tag, first.line
                    ),
                ));
            }
        }
        let key = (el.kind, el.nodes.clone());
        let Some(&i) = self.element_by_nodes.get(&key) else {
            self.element_index.insert(el.tag, self.elements.len());
            self.element_by_nodes.insert(key, self.elements.len());
            self.elements.push(el);
            return Ok(());
        };
        self.element_index.entry(el.tag).or_insert(i);
        let first = &mut self.elements[i];
        for g in el.groups {
            if !first.groups.contains(&g) {
                first.groups.push(g);
            }
        }
        Ok(())
    }
}

/// Reads `$PhysicalNames`: a count, then `dimension tag "name"` lines.
fn parse_physical_names(section: &Section) -> Result<PhysicalNames> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the number of physical names")?;
    header.expect_len(1, "the $PhysicalNames count")?;
    let count = header.count(0, "the number of physical names")?;
    let mut names = PhysicalNames::new();
    for k in 0..count {
        let r = cursor.next(&format!("physical name {} of {count}", k + 1))?;
        let dim = r.uint(0, "the physical group's dimension")?;
        if dim > 3 {
            return Err(GmshError::at(
                r.line,
                format!("physical group dimension must be 0 to 3, found {dim}"),
            ));
        }
        let tag = r.int(1, "the physical tag")?;
        let quoted = r.rest_after(2);
        let name = quoted
            .strip_prefix('"')
            .and_then(|s| s.strip_suffix('"'))
            .ok_or_else(|| {
                GmshError::at(
                    r.line,
                    format!(
                        "expected the physical group's name in double quotes, found `{}`",
                        excerpt(quoted)
                    ),
                )
            })?;
        let entry = PhysicalName {
            name: name.to_string(),
            line: r.line,
        };
        if let Some(old) = names.insert((dim, tag), entry) {
            return Err(GmshError::at(
                r.line,
                format!(
                    "physical group {tag} of dimension {dim} is named twice (first at line {})",
                    old.line
                ),
            ));
        }
    }
    cursor.finish()?;
    Ok(names)
}

/// The physical names, or none if the file has no `$PhysicalNames`.
fn physical_names(sections: &Sections) -> Result<PhysicalNames> {
    match sections.find("PhysicalNames")? {
        Some(s) => parse_physical_names(s),
        None => Ok(PhysicalNames::new()),
    }
}

/// Checks that `$MeshFormat` holds only its version line.
fn check_format_section(sections: &Sections) -> Result<()> {
    let format = sections.require("MeshFormat")?;
    let mut cursor = Cursor::new(format);
    cursor.next("the version line")?;
    cursor.finish()
}

// ---------------------------------------------------------------------------------------
// Element types
// ---------------------------------------------------------------------------------------

/// What the reader does with a Gmsh element type.
#[derive(Clone, Copy, Debug, PartialEq)]
enum TypeClass {
    /// A point or a line: ignored.
    Ignored,
    /// A supported 2D element: the kind it becomes and its number of nodes in the file.
    Section(ElementKind, usize),
    /// A 2D type the reader does not support, with a description.
    Unsupported(&'static str),
    /// A 3D element.
    Volume,
    /// A type number Gmsh does not define (as far as this reader knows).
    Unknown,
}

/// Supported types, for messages.
const SUPPORTED: &str = "supported 2D types: 2 (3-node triangle), 3 (4-node quadrangle), \
    9 (6-node triangle), 10 (9-node quadrangle, read as 8-node), 16 (8-node quadrangle); \
    mesh with Mesh.ElementOrder = 1 or 2";

/// Classifies a Gmsh element type number (numbering of Gmsh's element type list).
fn classify(gmsh_type: u64) -> TypeClass {
    match gmsh_type {
        2 => TypeClass::Section(ElementKind::T3, 3),
        3 => TypeClass::Section(ElementKind::Q4, 4),
        9 => TypeClass::Section(ElementKind::T6, 6),
        10 => TypeClass::Section(ElementKind::Q8, 9),
        16 => TypeClass::Section(ElementKind::Q8, 8),
        1 | 8 | 15 | 26..=28 | 62..=67 | 70 | 84 => TypeClass::Ignored,
        20..=25 | 42..=46 | 52..=56 | 68 | 85 => TypeClass::Unsupported("a triangle of order ≥ 3"),
        36..=41 | 47..=51 | 57..=61 | 86 => TypeClass::Unsupported("a quadrangle of order ≥ 3"),
        34 | 69 => TypeClass::Unsupported("a polygon"),
        4..=7 | 11..=14 | 17..=19 | 29..=33 | 35 | 71..=75 | 79..=83 | 87..=132 => {
            TypeClass::Volume
        }
        _ => TypeClass::Unknown,
    }
}

/// The error for an element whose type the reader cannot take.
fn type_error(line: usize, tag: u64, gmsh_type: u64) -> GmshError {
    let message = match classify(gmsh_type) {
        TypeClass::Volume => format!(
            "element {tag} is a 3D element (Gmsh type {gmsh_type}): a section mesh must be \
             2D (mesh only the surfaces, gmsh -2)"
        ),
        class => {
            let what = match class {
                TypeClass::Unsupported(what) => what,
                TypeClass::Ignored => "not a 2D element",
                _ => "unknown",
            };
            format!(
                "element {tag} has Gmsh element type {gmsh_type} ({what}), which is not \
                 supported; {SUPPORTED}"
            )
        }
    };
    GmshError::at(line, message)
}

/// Reads the node tags of a supported element from fields `first..` of its record, which
/// must end the line.
fn element_nodes(r: &Record, first: usize, count: usize) -> Result<Vec<u64>> {
    r.expect_len(
        first.saturating_add(count),
        &format!("an element with {count} nodes"),
    )?;
    (first..first + count)
        .map(|i| r.uint(i, "a node tag"))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Format 2.2
// ---------------------------------------------------------------------------------------

/// Reads a format 2.2 file's sections.
fn parse_v22(sections: &Sections) -> Result<RawMesh> {
    check_format_section(sections)?;
    let mut raw = RawMesh {
        names: physical_names(sections)?,
        ..RawMesh::default()
    };
    parse_nodes_v22(sections.require("Nodes")?, &mut raw)?;
    parse_elements_v22(sections.require("Elements")?, &mut raw)?;
    Ok(raw)
}

/// `$Nodes` in format 2.2: a count, then `tag x y z` lines.
fn parse_nodes_v22(section: &Section, raw: &mut RawMesh) -> Result<()> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the number of nodes")?;
    header.expect_len(1, "the $Nodes count")?;
    let count = header.count(0, "the number of nodes")?;
    for k in 0..count {
        let r = cursor.next(&format!("node {} of {count}", k + 1))?;
        r.expect_len(4, "a node line (tag x y z)")?;
        let tag = r.uint(0, "the node tag")?;
        let xyz = [
            r.float(1, "the x coordinate")?,
            r.float(2, "the y coordinate")?,
            r.float(3, "the z coordinate")?,
        ];
        raw.add_node(tag, xyz, r.line)?;
    }
    cursor.finish()
}

/// `$Elements` in format 2.2: a count, then `tag type ntags tags… nodes…` lines.
fn parse_elements_v22(section: &Section, raw: &mut RawMesh) -> Result<()> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the number of elements")?;
    header.expect_len(1, "the $Elements count")?;
    let count = header.count(0, "the number of elements")?;
    for k in 0..count {
        let r = cursor.next(&format!("element {} of {count}", k + 1))?;
        let tag = r.uint(0, "the element tag")?;
        let gmsh_type = r.uint(1, "the element type")?;
        let ntags = r.count(2, "the number of tags")?;
        let first_node = ntags.saturating_add(3);
        r.require_len(first_node, "an element line (tag type ntags tags…)")?;
        for i in 3..first_node {
            r.int(i, "an element tag")?;
        }
        let (kind, n) = match classify(gmsh_type) {
            TypeClass::Ignored => continue,
            TypeClass::Section(kind, n) => (kind, n),
            _ => return Err(type_error(r.line, tag, gmsh_type)),
        };
        let physical = if ntags > 0 {
            r.int(3, "the physical tag")?
        } else {
            0
        };
        raw.add_element(RawElement {
            tag,
            line: r.line,
            kind,
            nodes: element_nodes(&r, first_node, n)?,
            groups: if physical != 0 {
                vec![physical]
            } else {
                vec![]
            },
            surface: None,
        })?;
    }
    cursor.finish()
}

// ---------------------------------------------------------------------------------------
// Format 4.1
// ---------------------------------------------------------------------------------------

/// Physical tags of each surface entity, and the line of its record.
type Surfaces = HashMap<i64, (Vec<i64>, usize)>;

/// Reads a format 4.1 file's sections.
fn parse_v41(sections: &Sections) -> Result<RawMesh> {
    check_format_section(sections)?;
    if let Some(s) = sections.find("PartitionedEntities")? {
        return Err(GmshError::at(
            s.start,
            "partitioned meshes are not supported: save the mesh without partitions",
        ));
    }
    let mut raw = RawMesh {
        names: physical_names(sections)?,
        ..RawMesh::default()
    };
    let surfaces = match sections.find("Entities")? {
        Some(s) => Some(parse_entities(s)?),
        None if raw.names.keys().any(|&(dim, _)| dim == 2) => {
            return Err(GmshError::general(
                "the file has no $Entities section, so the surfaces' physical groups are \
                 unknown (truncated file?)",
            ))
        }
        None => None,
    };
    parse_nodes_v41(sections.require("Nodes")?, &mut raw)?;
    parse_elements_v41(sections.require("Elements")?, surfaces.as_ref(), &mut raw)?;
    Ok(raw)
}

/// `$Entities`: counts of points, curves, surfaces and volumes, then one line per entity.
/// Returns the surfaces' physical tags.
fn parse_entities(section: &Section) -> Result<Surfaces> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the entity counts")?;
    header.expect_len(
        4,
        "the $Entities header (numPoints numCurves numSurfaces numVolumes)",
    )?;
    let mut surfaces = Surfaces::new();
    for (dim, what) in ["point", "curve", "surface", "volume"].iter().enumerate() {
        let count = header.count(dim, &format!("the number of {what}s"))?;
        for k in 0..count {
            let r = cursor.next(&format!("{what} entity {} of {count}", k + 1))?;
            let (tag, physical) = parse_entity(&r, dim, what)?;
            if dim == 2 {
                if let Some((_, first)) = surfaces.insert(tag, (physical, r.line)) {
                    return Err(GmshError::at(
                        r.line,
                        format!("surface {tag} is listed twice (first at line {first})"),
                    ));
                }
            }
        }
    }
    cursor.finish()?;
    Ok(surfaces)
}

/// One entity line: `tag x y z nphys phys…` for points; `tag minx miny minz maxx maxy maxz
/// nphys phys… nbound bound…` otherwise. Returns the tag and the physical tags.
fn parse_entity(r: &Record, dim: usize, what: &str) -> Result<(i64, Vec<i64>)> {
    let tag = r.int(0, &format!("the {what} tag"))?;
    let reals = if dim == 0 { 3 } else { 6 };
    for i in 1..=reals {
        r.float(i, "a bounding box coordinate")?;
    }
    let nphys = r.count(reals + 1, "the number of physical tags")?;
    let first = reals + 2;
    let after = first.saturating_add(nphys);
    r.require_len(after, &format!("{what} {tag} with {nphys} physical tags"))?;
    let physical = (first..after)
        .map(|i| r.int(i, "a physical tag"))
        .collect::<Result<Vec<_>>>()?;
    if dim == 0 {
        r.expect_len(after, &format!("point {tag}"))?;
        return Ok((tag, physical));
    }
    let nbound = r.count(after, "the number of bounding entities")?;
    let end = after.saturating_add(1).saturating_add(nbound);
    r.expect_len(
        end,
        &format!("{what} {tag} with {nbound} bounding entities"),
    )?;
    for i in after + 1..end {
        r.int(i, "a bounding entity tag")?;
    }
    Ok((tag, physical))
}

/// The 4-field header of `$Nodes` or `$Elements` in format 4.1: number of blocks and of
/// items (the tag range is checked for form only).
fn block_counts(r: &Record, items: &str) -> Result<(usize, usize)> {
    r.expect_len(
        4,
        &format!("the ${items} header (numEntityBlocks num{items} minTag maxTag)"),
    )?;
    let blocks = r.count(0, "the number of entity blocks")?;
    let total = r.count(1, &format!("the number of {}", items.to_lowercase()))?;
    r.uint(2, "the smallest tag")?;
    r.uint(3, "the largest tag")?;
    Ok((blocks, total))
}

/// Checks that the blocks held as many items as the header declared.
fn check_total(header: &Record, items: &str, declared: usize, read: usize) -> Result<()> {
    if declared != read {
        return Err(GmshError::at(
            header.line,
            format!(
                "the header declares {declared} {}, but its blocks hold {read}",
                items.to_lowercase()
            ),
        ));
    }
    Ok(())
}

/// `$Nodes` in format 4.1: blocks of `dim entity parametric count`, then the count node
/// tags (one per line), then their coordinates (one node per line, with u, v, w after x y z
/// for the entity's dimension when parametric).
fn parse_nodes_v41(section: &Section, raw: &mut RawMesh) -> Result<()> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the $Nodes header")?;
    let (blocks, total) = block_counts(&header, "Nodes")?;
    let mut read = 0usize;
    for b in 0..blocks {
        let h = cursor.next(&format!("the header of node block {} of {blocks}", b + 1))?;
        h.expect_len(
            4,
            "a node block header (entityDim entityTag parametric numNodes)",
        )?;
        let dim = h.count(0, "the entity dimension")?;
        if dim > 3 {
            return Err(GmshError::at(
                h.line,
                format!("the entity dimension must be 0 to 3, found {dim}"),
            ));
        }
        h.int(1, "the entity tag")?;
        let extra = match h.uint(2, "the parametric flag")? {
            0 => 0,
            1 => dim,
            p => {
                return Err(GmshError::at(
                    h.line,
                    format!("the parametric flag must be 0 or 1, found {p}"),
                ))
            }
        };
        let n = h.count(3, "the number of nodes in the block")?;
        let mut tags = Vec::new();
        for _ in 0..n {
            let r = cursor.next("a node tag")?;
            r.expect_len(1, "a node tag line (is the block's node count right?)")?;
            tags.push(r.uint(0, "the node tag")?);
        }
        for tag in tags {
            let r = cursor.next(&format!("the coordinates of node {tag}"))?;
            r.expect_len(3 + extra, &format!("the coordinates of node {tag}"))?;
            let xyz = [
                r.float(0, "the x coordinate")?,
                r.float(1, "the y coordinate")?,
                r.float(2, "the z coordinate")?,
            ];
            for i in 3..3 + extra {
                r.float(i, "a parametric coordinate")?;
            }
            raw.add_node(tag, xyz, r.line)?;
        }
        read = read.saturating_add(n);
    }
    check_total(&header, "Nodes", total, read)?;
    cursor.finish()
}

/// `$Elements` in format 4.1: blocks of `dim entity type count`, then one `tag nodes…`
/// line per element. Point and curve blocks are skipped.
fn parse_elements_v41(
    section: &Section,
    surfaces: Option<&Surfaces>,
    raw: &mut RawMesh,
) -> Result<()> {
    let mut cursor = Cursor::new(section);
    let header = cursor.next("the $Elements header")?;
    let (blocks, total) = block_counts(&header, "Elements")?;
    let mut read = 0usize;
    for b in 0..blocks {
        let h = cursor.next(&format!(
            "the header of element block {} of {blocks}",
            b + 1
        ))?;
        h.expect_len(
            4,
            "an element block header (entityDim entityTag elementType numElements)",
        )?;
        let dim = h.uint(0, "the entity dimension")?;
        let entity = h.int(1, "the entity tag")?;
        let gmsh_type = h.uint(2, "the element type")?;
        let n = h.count(3, "the number of elements in the block")?;
        match dim {
            0 | 1 => {
                for _ in 0..n {
                    cursor.next("an element line")?;
                }
            }
            2 => {
                let groups = surface_groups(&h, entity, surfaces)?;
                for _ in 0..n {
                    let r = cursor.next("an element line")?;
                    let tag = r.uint(0, "the element tag")?;
                    let TypeClass::Section(kind, count) = classify(gmsh_type) else {
                        return Err(type_error(r.line, tag, gmsh_type));
                    };
                    raw.add_element(RawElement {
                        tag,
                        line: r.line,
                        kind,
                        nodes: element_nodes(&r, 1, count)?,
                        groups: groups.clone(),
                        surface: Some(entity),
                    })?;
                }
            }
            3 => {
                return Err(GmshError::at(
                    h.line,
                    format!(
                        "3D elements (Gmsh type {gmsh_type}, volume {entity}): a section \
                         mesh must be 2D (mesh only the surfaces, gmsh -2)"
                    ),
                ))
            }
            _ => {
                return Err(GmshError::at(
                    h.line,
                    format!("the entity dimension must be 0 to 3, found {dim}"),
                ))
            }
        }
        read = read.saturating_add(n);
    }
    check_total(&header, "Elements", total, read)?;
    cursor.finish()
}

/// The physical tags of a surface entity (none if the file has no `$Entities` and no
/// physical names, which [`build`] reports).
fn surface_groups(h: &Record, entity: i64, surfaces: Option<&Surfaces>) -> Result<Vec<i64>> {
    let Some(surfaces) = surfaces else {
        return Ok(Vec::new());
    };
    match surfaces.get(&entity) {
        Some((groups, _)) => Ok(groups.clone()),
        None => Err(GmshError::at(
            h.line,
            format!("surface {entity} is not listed in $Entities"),
        )),
    }
}

// ---------------------------------------------------------------------------------------
// From the file's contents to a mesh
// ---------------------------------------------------------------------------------------

/// Quoted, comma-separated material names for messages.
fn known_materials(material_names: &[&str]) -> String {
    if material_names.is_empty() {
        return "(none)".to_string();
    }
    let quoted: Vec<String> = material_names.iter().map(|m| format!("\"{m}\"")).collect();
    quoted.join(", ")
}

/// Builds, orients, compacts and validates the section mesh.
fn build(raw: &RawMesh, material_names: &[&str]) -> Result<Mesh> {
    if raw.elements.is_empty() {
        return Err(GmshError::general(
            "the mesh has no 2D elements (triangles or quadrangles): mesh the section's \
             surfaces (gmsh -2) and save them in physical groups named after materials",
        ));
    }
    if !raw.names.keys().any(|&(dim, _)| dim == 2) {
        return Err(GmshError::general(format!(
            "no physical groups: name the surfaces' physical groups after materials \
             (known materials: {})",
            known_materials(material_names)
        )));
    }
    let mut mesh = Mesh {
        nodes: raw.nodes.iter().map(|n| [n.xyz[0], n.xyz[1]]).collect(),
        elements: Vec::with_capacity(raw.elements.len()),
    };
    for el in &raw.elements {
        let material = resolve_material(el, &raw.names, material_names)?;
        let mut element = Element {
            kind: el.kind,
            nodes: node_indices(el, raw)?,
            material,
            axes: Matrix3::identity(),
        };
        orient_counter_clockwise(&mut element, &mesh.nodes);
        mesh.elements.push(element);
    }
    check_planar(&mesh, raw)?;
    let used = used_nodes(&mesh);
    mesh.compact();
    mesh.validate(material_names.len())
        .map_err(|e| mesh_error(e, raw, &mesh, &used))?;
    Ok(mesh)
}

/// The material index of an element, from its physical groups' names.
fn resolve_material(
    el: &RawElement,
    names: &PhysicalNames,
    material_names: &[&str],
) -> Result<usize> {
    let known = known_materials(material_names);
    if el.groups.is_empty() {
        return Err(GmshError::at(
            el.line,
            format!(
                "{} is in no physical group: put every surface in a physical group named \
                 after its material (known materials: {known}){}",
                el.describe(),
                if el.surface.is_none() {
                    "; format 2.2 files saved with Mesh.SaveAll = 1 have lost their groups: \
                     save without it"
                } else {
                    ""
                }
            ),
        ));
    }
    let mut found: Vec<(usize, &str)> = Vec::new();
    let mut unknown: Vec<&PhysicalName> = Vec::new();
    let mut unnamed: Vec<i64> = Vec::new();
    for &g in &el.groups {
        match names.get(&(2, g)) {
            Some(p) => match material_names.iter().position(|m| *m == p.name) {
                Some(i) if !found.iter().any(|&(j, _)| j == i) => found.push((i, &p.name)),
                Some(_) => {}
                None => unknown.push(p),
            },
            None => unnamed.push(g),
        }
    }
    match found.as_slice() {
        [(i, _)] => Ok(*i),
        [] => Err(no_material(el, &unknown, &unnamed, &known)),
        several => {
            let list: Vec<String> = several.iter().map(|(_, n)| format!("\"{n}\"")).collect();
            Err(GmshError::at(
                el.line,
                format!(
                    "{} is in the physical groups of several materials ({}): keep exactly one",
                    el.describe(),
                    list.join(", ")
                ),
            ))
        }
    }
}

/// The error for an element none of whose physical groups names a material.
fn no_material(
    el: &RawElement,
    unknown: &[&PhysicalName],
    unnamed: &[i64],
    known: &str,
) -> GmshError {
    if let Some(first) = unknown.first() {
        let list: Vec<String> = unknown.iter().map(|p| format!("\"{}\"", p.name)).collect();
        let (groups, are) = if list.len() == 1 {
            ("physical group", "is not a material")
        } else {
            ("physical groups", "are not materials")
        };
        return GmshError::at(
            first.line,
            format!(
                "{groups} {} {are} (known materials: {known}); {} at line {} is in it",
                list.join(", "),
                el.describe(),
                el.line
            ),
        );
    }
    let tags: Vec<String> = unnamed.iter().map(|t| t.to_string()).collect();
    GmshError::at(
        el.line,
        format!(
            "{} is in physical group {}, which has no name in $PhysicalNames: name it after \
             its material (known materials: {known})",
            el.describe(),
            tags.join(", ")
        ),
    )
}

/// The mesh node indices of an element's nodes (a 9-node quadrangle's centre dropped).
fn node_indices(el: &RawElement, raw: &RawMesh) -> Result<Vec<usize>> {
    let mut nodes = Vec::with_capacity(el.nodes.len());
    for &tag in &el.nodes {
        let Some(&i) = raw.node_index.get(&tag) else {
            return Err(GmshError::at(
                el.line,
                format!(
                    "element {} refers to node {tag}, which is not in $Nodes",
                    el.tag
                ),
            ));
        };
        nodes.push(i);
    }
    nodes.truncate(el.kind.node_count());
    for (a, &n) in nodes.iter().enumerate() {
        if nodes[..a].contains(&n) {
            return Err(GmshError::at(
                el.line,
                format!("element {} uses node {} twice", el.tag, raw.nodes[n].tag),
            ));
        }
    }
    Ok(nodes)
}

/// Twice the signed area of an element's corner polygon.
fn corner_area2(el: &Element, coords: &[[f64; 2]]) -> f64 {
    let corners = el.kind.corner_count();
    (0..corners)
        .map(|i| {
            let p = coords[el.nodes[i]];
            let q = coords[el.nodes[(i + 1) % corners]];
            p[0] * q[1] - q[0] * p[1]
        })
        .sum()
}

/// Renumbers a clockwise element counter-clockwise: node 0 stays, the other corners run
/// the other way and each mid-side node follows its edge.
fn orient_counter_clockwise(el: &mut Element, coords: &[[f64; 2]]) {
    if corner_area2(el, coords) >= 0.0 {
        return;
    }
    let order: &[usize] = match el.kind {
        ElementKind::T3 => &[0, 2, 1],
        ElementKind::Q4 => &[0, 3, 2, 1],
        ElementKind::T6 => &[0, 2, 1, 5, 4, 3],
        ElementKind::Q8 => &[0, 3, 2, 1, 7, 6, 5, 4],
    };
    el.nodes = order.iter().map(|&i| el.nodes[i]).collect();
}

/// Checks that the nodes used by 2D elements share one z, within 1e-9 of the mesh's
/// in-plane size.
fn check_planar(mesh: &Mesh, raw: &RawMesh) -> Result<()> {
    let used = used_nodes(mesh);
    let Some(&first) = used.first() else {
        return Ok(());
    };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in &used {
        for d in 0..2 {
            lo[d] = lo[d].min(raw.nodes[i].xyz[d]);
            hi[d] = hi[d].max(raw.nodes[i].xyz[d]);
        }
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let z0 = raw.nodes[first].xyz[2];
    let far = used
        .iter()
        .map(|&i| &raw.nodes[i])
        .max_by(|a, b| (a.xyz[2] - z0).abs().total_cmp(&(b.xyz[2] - z0).abs()));
    match far {
        Some(node) if (node.xyz[2] - z0).abs() > 1e-9 * size => Err(GmshError::at(
            node.line,
            format!(
                "node {} has z = {}, but node {} (line {}) has z = {z0}: a section mesh \
                 must lie in a plane z = const (Gmsh x, y are the section's x2, x3)",
                node.tag, node.xyz[2], raw.nodes[first].tag, raw.nodes[first].line
            ),
        )),
        _ => Ok(()),
    }
}

/// Indices of the nodes used by elements, increasing: position k is the node that
/// [`Mesh::compact`] renumbers k.
fn used_nodes(mesh: &Mesh) -> Vec<usize> {
    let mut used = vec![false; mesh.nodes.len()];
    for el in &mesh.elements {
        for &n in &el.nodes {
            if let Some(u) = used.get_mut(n) {
                *u = true;
            }
        }
    }
    (0..used.len()).filter(|&i| used[i]).collect()
}

/// Whether an element's corners are (nearly) collinear: corner polygon area tiny against
/// the square of its longest corner-to-corner distance.
fn is_flat(el: &Element, coords: &[[f64; 2]]) -> bool {
    let corners = &el.nodes[..el.kind.corner_count()];
    let mut size2: f64 = 0.0;
    for &a in corners {
        for &b in corners {
            let (p, q) = (coords[a], coords[b]);
            size2 = size2.max((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2));
        }
    }
    corner_area2(el, coords).abs() <= 1e-10 * size2
}

/// Restates a mesh check failure of the compacted `mesh` with the file's element and node
/// tags and lines. `used[k]` is the raw node index of compacted node k.
fn mesh_error(e: MeshError, raw: &RawMesh, mesh: &Mesh, used: &[usize]) -> GmshError {
    let element = |i: usize| raw.elements.get(i);
    let at_element = |i: usize, message: String| match element(i) {
        Some(el) => GmshError::at(el.line, message),
        None => GmshError::general(message),
    };
    let tag = |i: usize| element(i).map_or_else(|| format!("#{i}"), |el| el.tag.to_string());
    match e {
        MeshError::Empty => GmshError::general("the section mesh has no elements"),
        MeshError::BadConnectivity { element, detail } => {
            at_element(element, format!("element {}: {detail}", tag(element)))
        }
        MeshError::Inverted {
            element,
            relative_jacobian,
        } => {
            let flat = mesh
                .elements
                .get(element)
                .is_some_and(|el| is_flat(el, &mesh.nodes));
            let what = if flat || relative_jacobian > 0.0 {
                "is degenerate (its corners are collinear or coincide)"
            } else {
                "is inverted or distorted (check that it is convex and that its mid-side \
                 nodes lie near the middle of its edges)"
            };
            at_element(
                element,
                format!(
                    "element {} {what}: Jacobian determinant {relative_jacobian:.3e} relative \
                     to its size",
                    tag(element)
                ),
            )
        }
        MeshError::BadNode { node } => match used.get(node).and_then(|&i| raw.nodes.get(i)) {
            Some(n) => GmshError::at(
                n.line,
                format!("node {} has a non-finite coordinate", n.tag),
            ),
            None => GmshError::general(format!("node #{node} has a non-finite coordinate")),
        },
        MeshError::Disconnected { parts, examples } => {
            let tags: Vec<String> = examples.iter().map(|&i| tag(i)).collect();
            let apart = match tags.as_slice() {
                [one] => format!("element {one} lies"),
                _ => format!("elements {} lie", tags.join(", ")),
            };
            let message = format!(
                "the section mesh falls into {parts} parts that share no node ({apart} \
                 apart from element {}): a section must be one connected region; \
                 surfaces that touch must share their nodes (Gmsh: Coherence or \
                 BooleanFragments)",
                tag(0)
            );
            match examples.first() {
                Some(&i) => at_element(i, message),
                None => GmshError::general(message),
            }
        }
        MeshError::UnknownMaterial { element, material } => at_element(
            element,
            format!(
                "element {} has material #{material}, which does not exist",
                tag(element)
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2×1 rectangle of two Q4 (format 4.1): left square "steel", right square "foam";
    /// a curve element that must be ignored.
    const Q4_41: &str = "\
$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
3
1 10 \"edge\"
2 1 \"steel\"
2 2 \"foam\"
$EndPhysicalNames
$Entities
0 1 2 0
1 0 0 0 2 0 0 1 10 0
1 0 0 0 1 1 0 1 1 0
2 1 0 0 2 1 0 1 2 0
$EndEntities
$Nodes
2 6 1 6
2 1 0 4
1
2
4
5
0 0 0
1 0 0
0 1 0
1 1 0
2 2 0 2
3
6
2 0 0
2 1 0
$EndNodes
$Elements
3 3 1 10
1 1 1 1
10 1 2
2 1 3 1
1 1 2 5 4
2 2 3 1
2 2 3 6 5
$EndElements
";

    /// A 2×1 rectangle of two Q8 (format 2.2) with sparse node tags and a curve element.
    const Q8_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 5 \"steel\"
1 7 \"boundary\"
$EndPhysicalNames
$Nodes
13
10 0 0 0
20 1 0 0
30 2 0 0
40 0 1 0
50 1 1 0
60 2 1 0
70 0.5 0 0
80 1.5 0 0
90 1 0.5 0
100 2 0.5 0
110 0.5 1 0
120 1.5 1 0
130 0 0.5 0
$EndNodes
$Elements
3
1 8 2 7 1 10 20 70
5 16 2 5 1 10 20 50 40 70 90 110 130
9 16 2 5 1 20 30 60 50 80 100 120 90
$EndElements
";

    /// A 2×1 rectangle of four T3 (format 2.2), two materials; element 2 is clockwise.
    const T3_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 \"steel\"
2 2 \"foam\"
$EndPhysicalNames
$Nodes
6
1 0 0 0
2 1 0 0
3 2 0 0
4 0 1 0
5 1 1 0
6 2 1 0
$EndNodes
$Elements
4
1 2 2 1 1 1 2 5
2 2 2 1 1 1 4 5
3 2 2 2 2 2 3 6
4 2 2 2 2 2 6 5
$EndElements
";

    /// A unit square of two T6 (format 4.1), the second clockwise; the surface is in two
    /// physical groups, of which only "steel" is a material.
    const T6_41: &str = "\
$MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
2
2 1 \"steel\"
2 3 \"all\"
$EndPhysicalNames
$Entities
0 0 1 0
1 0 0 0 1 1 0 2 1 3 0
$EndEntities
$Nodes
1 9 1 9
2 1 0 9
1
2
3
4
5
6
7
8
9
0 0 0
1 0 0
1 1 0
0 1 0
0.5 0 0
1 0.5 0
0.5 1 0
0 0.5 0
0.5 0.5 0
$EndNodes
$Elements
1 2 1 2
2 1 9 2
1 1 2 3 5 6 9
2 1 4 3 8 7 9
$EndElements
";

    /// A unit square as one 9-node quadrangle (format 2.2).
    const Q9_22: &str = "\
$MeshFormat
2.2 0 8
$EndMeshFormat
$PhysicalNames
1
2 1 \"steel\"
$EndPhysicalNames
$Nodes
9
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0.5 0 0
6 1 0.5 0
7 0.5 1 0
8 0 0.5 0
9 0.5 0.5 0
$EndNodes
$Elements
1
1 10 2 1 1 1 2 3 4 5 6 7 8 9
$EndElements
";

    /// The 1-based number of the first line containing `needle`.
    fn line_of(text: &str, needle: &str) -> usize {
        text.lines()
            .position(|l| l.contains(needle))
            .map(|i| i + 1)
            .unwrap_or_else(|| panic!("`{needle}` not in the text"))
    }

    /// The 1-based number of the first line that is `exact`.
    fn line_is(text: &str, exact: &str) -> usize {
        text.lines()
            .position(|l| l == exact)
            .map(|i| i + 1)
            .unwrap_or_else(|| panic!("no line `{exact}` in the text"))
    }

    /// `text` with the first occurrence of `from` replaced.
    fn edit(text: &str, from: &str, to: &str) -> String {
        assert!(text.contains(from), "`{from}` not in the text");
        text.replacen(from, to, 1)
    }

    fn error(text: &str, materials: &[&str]) -> GmshError {
        match read_msh(text, materials) {
            Ok(_) => panic!("expected an error"),
            Err(e) => e,
        }
    }

    /// Asserts that the error is at `line` and its message contains each of `parts`.
    fn assert_error(e: &GmshError, line: Option<usize>, parts: &[&str]) {
        assert_eq!(e.line, line, "{e}");
        for p in parts {
            assert!(e.message.contains(p), "`{p}` not in: {e}");
        }
    }

    /// Every mid-side node lies in the middle of its edge.
    fn assert_mid_nodes(mesh: &Mesh) {
        for el in &mesh.elements {
            let c = el.kind.corner_count();
            for k in c..el.kind.node_count() {
                let (a, b) = (
                    mesh.nodes[el.nodes[k - c]],
                    mesh.nodes[el.nodes[(k - c + 1) % c]],
                );
                let m = mesh.nodes[el.nodes[k]];
                assert!((m[0] - 0.5 * (a[0] + b[0])).abs() < 1e-14, "{el:?}");
                assert!((m[1] - 0.5 * (a[1] + b[1])).abs() < 1e-14, "{el:?}");
            }
        }
    }

    fn assert_counter_clockwise(mesh: &Mesh) {
        for el in &mesh.elements {
            assert!(corner_area2(el, &mesh.nodes) > 0.0, "{el:?}");
        }
    }

    #[test]
    fn display_names_the_line() {
        let e = GmshError::at(42, "bad");
        assert_eq!(e.to_string(), "line 42: bad");
        assert_eq!(GmshError::general("bad").to_string(), "bad");
    }

    #[test]
    fn q4_format_41_two_materials() {
        let m = read_msh(Q4_41, &["foam", "steel"]).unwrap();
        let expect = [
            [0.0, 0.0],
            [1.0, 0.0],
            [0.0, 1.0],
            [1.0, 1.0],
            [2.0, 0.0],
            [2.0, 1.0],
        ];
        assert_eq!(m.nodes, expect);
        assert_eq!(m.elements.len(), 2);
        assert_eq!(m.elements[0].nodes, [0, 1, 3, 2]);
        assert_eq!(m.elements[1].nodes, [1, 4, 5, 3]);
        assert!(m.elements.iter().all(|e| e.kind == ElementKind::Q4));
        assert_eq!(m.elements[0].material, 1);
        assert_eq!(m.elements[1].material, 0);
        assert!(m.elements.iter().all(|e| e.axes == Matrix3::identity()));
        assert!((m.area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn q8_format_22_sparse_tags() {
        let m = read_msh(Q8_22, &["steel"]).unwrap();
        assert_eq!(m.nodes.len(), 13);
        assert_eq!(m.nodes[12], [0.0, 0.5]);
        assert_eq!(m.elements.len(), 2);
        assert!(m
            .elements
            .iter()
            .all(|e| e.kind == ElementKind::Q8 && e.material == 0));
        assert_eq!(m.elements[0].nodes, [0, 1, 4, 3, 6, 8, 10, 12]);
        assert_mid_nodes(&m);
        assert!((m.area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn clockwise_q8_is_reoriented() {
        let cw = edit(
            Q8_22,
            "10 20 50 40 70 90 110 130",
            "10 40 50 20 130 110 90 70",
        );
        let m = read_msh(&cw, &["steel"]).unwrap();
        assert_eq!(m, read_msh(Q8_22, &["steel"]).unwrap());
    }

    #[test]
    fn t3_format_22_two_materials_one_clockwise() {
        let m = read_msh(T3_22, &["steel", "foam"]).unwrap();
        assert_eq!(m.nodes.len(), 6);
        assert!(m.elements.iter().all(|e| e.kind == ElementKind::T3));
        let materials: Vec<usize> = m.elements.iter().map(|e| e.material).collect();
        assert_eq!(materials, [0, 0, 1, 1]);
        assert_eq!(m.elements[1].nodes, [0, 4, 3]);
        assert_counter_clockwise(&m);
        assert!((m.area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn t6_format_41_clockwise_and_extra_group() {
        let m = read_msh(T6_41, &["foam", "steel"]).unwrap();
        assert_eq!(m.nodes.len(), 9);
        assert!(m
            .elements
            .iter()
            .all(|e| e.kind == ElementKind::T6 && e.material == 1));
        assert_eq!(m.elements[1].nodes, [0, 2, 3, 8, 6, 7]);
        assert_counter_clockwise(&m);
        assert_mid_nodes(&m);
        assert!((m.area() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn q9_becomes_q8_without_its_centre() {
        let m = read_msh(Q9_22, &["steel"]).unwrap();
        assert_eq!(m.nodes.len(), 8);
        assert_eq!(m.elements[0].kind, ElementKind::Q8);
        assert_eq!(m.elements[0].nodes, [0, 1, 2, 3, 4, 5, 6, 7]);
        assert!((m.area() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn format_22_copies_for_several_groups_merge() {
        let base = edit(T3_22, "2\n2 1 \"steel\"", "3\n2 3 \"all\"\n2 1 \"steel\"");
        let expect = read_msh(T3_22, &["steel", "foam"]).unwrap();
        for copy in ["5 2 2 3 1 1 2 5", "1 2 2 3 1 1 2 5"] {
            let text = edit(&base, "$Elements\n4\n", &format!("$Elements\n5\n{copy}\n"));
            assert_eq!(read_msh(&text, &["steel", "foam"]).unwrap(), expect);
        }
        // a copy in a second material group is ambiguous
        let text = edit(&base, "$Elements\n4\n", "$Elements\n5\n5 2 2 2 1 1 2 5\n");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "5 2 2 2 1 1 2 5")),
            &["several materials"],
        );
    }

    #[test]
    fn parametric_coordinates_are_skipped() {
        let mut text = edit(T6_41, "2 1 0 9", "2 1 1 9");
        for xyz in [
            "0 0 0", "1 0 0", "1 1 0", "0 1 0", "0.5 0 0", "1 0.5 0", "0.5 1 0",
        ] {
            text = text.replacen(&format!("\n{xyz}\n"), &format!("\n{xyz} 0.1 0.2\n"), 1);
        }
        text = edit(&text, "0 0.5 0\n", "0 0.5 0 0 0\n");
        text = edit(&text, "0.5 0.5 0\n", "0.5 0.5 0 0 0\n");
        let m = read_msh(&text, &["steel"]).unwrap();
        assert_eq!(m, read_msh(T6_41, &["steel"]).unwrap());
    }

    #[test]
    fn windows_line_ends_and_constant_z_are_accepted() {
        let crlf = Q4_41.replace('\n', "\r\n");
        let m = read_msh(&crlf, &["foam", "steel"]).unwrap();
        assert_eq!(m, read_msh(Q4_41, &["foam", "steel"]).unwrap());
        let lifted = T3_22.replace(" 0\n", " 5.5\n");
        let m = read_msh(&lifted, &["steel", "foam"]).unwrap();
        assert!((m.area() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn missing_physical_names() {
        let start = T3_22.find("$PhysicalNames").unwrap();
        let end = T3_22.find("$Nodes").unwrap();
        let text = format!("{}{}", &T3_22[..start], &T3_22[end..]);
        let e = error(&text, &["steel"]);
        assert_error(&e, None, &["no physical groups", "\"steel\""]);
        // only curve groups named
        let text = edit(
            T3_22,
            "2 1 \"steel\"\n2 2 \"foam\"",
            "1 1 \"steel\"\n1 2 \"foam\"",
        );
        assert_error(&error(&text, &["steel"]), None, &["no physical groups"]);
        // format 4.1 without $PhysicalNames
        let start = Q4_41.find("$PhysicalNames").unwrap();
        let end = Q4_41.find("$Entities").unwrap();
        let text = format!("{}{}", &Q4_41[..start], &Q4_41[end..]);
        assert_error(&error(&text, &["steel"]), None, &["no physical groups"]);
    }

    #[test]
    fn unknown_material() {
        let e = error(Q4_41, &["steel", "wood"]);
        let line = line_of(Q4_41, "\"foam\"");
        assert_error(
            &e,
            Some(line),
            &["\"foam\"", "element 2", "\"steel\", \"wood\""],
        );
    }

    #[test]
    fn unsupported_element_types() {
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 21 2 2 2 2 3 6 1 4 5 6 1 1 1");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "3 21 ")),
            &["type 21", "element 3", "order"],
        );
        let text = edit(Q4_41, "2 2 3 1\n", "2 2 20 1\n");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(Q4_41, "2 2 3 6 5")),
            &["type 20", "element 2"],
        );
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 4 2 2 2 2 3 6 5");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "3 4 2")),
            &["type 4", "3D", "element 3"],
        );
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 999 2 2 2 2 3 6");
        assert_error(
            &error(&text, &["steel"]),
            Some(line_of(&text, "3 999")),
            &["type 999", "unknown"],
        );
        let text = edit(Q4_41, "2 2 3 1\n", "3 2 4 1\n");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(Q4_41, "2 2 3 1")), &["3D", "type 4"]);
    }

    #[test]
    fn truncated_files() {
        let cut: String = Q4_41.lines().take(25).map(|l| format!("{l}\n")).collect();
        let e = error(&cut, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(Q4_41, "$Nodes")),
            &["$Nodes", "not closed"],
        );
        // a node line missing: the count is not met
        let text = edit(T3_22, "6 2 1 0\n", "");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(&text, "$EndNodes")), &["node 6 of 6"]);
        // no $Elements at all
        let end = T3_22.find("$Elements").unwrap();
        let e = error(&T3_22[..end], &["steel"]);
        assert_error(&e, None, &["no $Elements"]);
        let e = error("", &["steel"]);
        assert_error(&e, None, &["empty"]);
        let e = error("$MeshFormat\n", &["steel"]);
        assert_error(&e, Some(1), &["version line"]);
    }

    #[test]
    fn bad_numbers() {
        let text = edit(T3_22, "2 1 0 0", "2 1 x 0");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "2 1 x 0")),
            &["`x`", "y coordinate"],
        );
        let text = edit(T3_22, "2 1 0 0", "2 1 NaN 0");
        assert_error(
            &error(&text, &["steel"]),
            Some(line_of(&text, "NaN")),
            &["finite"],
        );
        let text = edit(Q4_41, "1 1 2 5 4", "1 1 2 -5 4");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(Q4_41, "1 1 2 5 4")), &["`-5`", "node tag"]);
        let text = edit(T3_22, "$Nodes\n6", "$Nodes\n18446744073709551616");
        let e = error(&text, &["steel"]);
        assert_error(
            &e,
            Some(line_of(&text, "1844674")),
            &["non-negative integer"],
        );
    }

    #[test]
    fn huge_and_wrong_counts() {
        let text = edit(T3_22, "$Nodes\n6", "$Nodes\n1000000000000");
        let e = error(&text, &["steel"]);
        assert_error(
            &e,
            Some(line_of(&text, "$EndNodes")),
            &["node 7 of 1000000000000"],
        );
        let text = edit(Q4_41, "2 6 1 6", "2 7 1 6");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "2 7 1 6")),
            &["declares 7 nodes", "hold 6"],
        );
        let text = edit(T3_22, "$Elements\n4", "$Elements\n3");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "4 2 2 2 2 2 6 5")),
            &["more records"],
        );
        let text = edit(Q4_41, "2 2 0 2", "2 2 0 99999999999");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_is(&text, "2 0 0")),
            &["node tag line", "1 field,"],
        );
        let text = edit(
            Q4_41,
            "1 0 0 0 1 1 0 1 1 0",
            "1 0 0 0 1 1 0 99999999999 1 0",
        );
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(13), &["99999999999 physical tags"]);
    }

    #[test]
    fn versions_and_binary_are_rejected() {
        let e = error(&edit(Q4_41, "4.1 0 8", "4.1 1 8"), &["steel"]);
        assert_error(&e, Some(2), &["binary", "ASCII"]);
        let e = error(&edit(Q4_41, "4.1 0 8", "4.0 0 8"), &["steel"]);
        assert_error(&e, Some(2), &["version 4.0 is not supported"]);
        let e = error(&edit(Q4_41, "4.1 0 8", "3 0 8"), &["steel"]);
        assert_error(&e, Some(2), &["version 3 is not supported"]);
        let e = error("solid cube\nfacet normal 0 0 1\n", &["steel"]);
        assert_error(&e, Some(1), &["not a Gmsh .msh file"]);
    }

    #[test]
    fn elements_without_group() {
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 0 2 2 3 6");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "3 2 2 0 2")),
            &["element 3", "no physical group"],
        );
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 0 2 3 6");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(&text, "3 2 0 2 3 6")), &["element 3"]);
        let text = edit(Q4_41, "2 1 0 0 2 1 0 1 2 0", "2 1 0 0 2 1 0 0 0");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(Q4_41, "2 2 3 6 5")),
            &["surface 2", "no physical group"],
        );
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 9 2 2 3 6");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(&text, "3 2 2 9")), &["group 9", "no name"]);
    }

    #[test]
    fn surface_in_two_material_groups() {
        let e = error(T6_41, &["steel", "all"]);
        let line = line_of(T6_41, "1 1 2 3 5 6 9");
        assert_error(&e, Some(line), &["several materials", "\"steel\", \"all\""]);
    }

    #[test]
    fn bad_node_references() {
        let text = edit(T3_22, "1 2 2 1 1 1 2 5", "1 2 2 1 1 1 2 99");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "2 99")),
            &["element 1", "node 99", "not in $Nodes"],
        );
        let text = edit(T3_22, "1 2 2 1 1 1 2 5", "1 2 2 1 1 1 2 1");
        let e = error(&text, &["steel", "foam"]);
        assert_error(&e, Some(line_of(&text, "1 1 2 1")), &["node 1 twice"]);
        let text = edit(T3_22, "2 1 0 0", "1 1 0 0");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "1 1 0 0")),
            &["node 1 is defined twice", "line 11"],
        );
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "1 2 2 2 2 2 3 6");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "1 2 2 2 2 2 3 6")),
            &["element 1 is defined twice"],
        );
    }

    #[test]
    fn non_planar_nodes() {
        let text = edit(T3_22, "5 1 1 0", "5 1 1 0.001");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "5 1 1 0.001")),
            &["node 5", "z = 0.001", "plane"],
        );
    }

    #[test]
    fn mesh_check_failures_name_tags() {
        // element 3 moved away from the rest: two parts
        let text = edit(T3_22, "3 2 2 2 2 2 3 6", "3 2 2 2 2 3 6 7");
        let text = edit(&text, "$Nodes\n6", "$Nodes\n7");
        let text = edit(&text, "6 2 1 0\n", "6 2 1 0\n7 3 1 0\n");
        let text = edit(&text, "4 2 2 2 2 2 6 5\n", "");
        let text = edit(&text, "$Elements\n4", "$Elements\n3");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "3 2 2 2 2 3 6 7")),
            &["2 parts", "element 3 lies apart from element 1"],
        );
        // collinear corners
        let text = edit(T3_22, "4 2 2 2 2 2 6 5", "4 2 2 2 2 1 2 3");
        let e = error(&text, &["steel", "foam"]);
        assert_error(
            &e,
            Some(line_of(&text, "4 2 2 2 2 1 2 3")),
            &["element 4", "degenerate"],
        );
    }

    #[test]
    fn malformed_structure() {
        let text = edit(T3_22, "2 1 \"steel\"", "2 1 steel");
        assert_error(&error(&text, &["steel"]), Some(6), &["double quotes"]);
        let text = edit(T3_22, "$Nodes\n", "hello\n$Nodes\n");
        assert_error(
            &error(&text, &["steel"]),
            Some(9),
            &["outside any $Section"],
        );
        let text = edit(T3_22, "$EndNodes\n", "");
        assert_error(
            &error(&text, &["steel"]),
            Some(17),
            &["$Elements", "$EndNodes"],
        );
        let text = edit(T3_22, "$Nodes\n", "$EndFoo\n$Nodes\n");
        assert_error(&error(&text, &["steel"]), Some(9), &["never opened"]);
        let text = format!("{T3_22}$Nodes\n0\n$EndNodes\n");
        let e = error(&text, &["steel"]);
        assert_error(&e, Some(T3_22.lines().count() + 1), &["second $Nodes"]);
        let text = edit(Q4_41, "$Entities", "$Foo\n$Entities");
        let text = edit(&text, "$Nodes", "$EndFoo\n$Nodes");
        assert!(read_msh(&text, &["steel", "foam"]).is_err());
        let start = Q4_41.find("$Entities").unwrap();
        let end = Q4_41.find("$Nodes").unwrap();
        let text = format!("{}{}", &Q4_41[..start], &Q4_41[end..]);
        assert_error(&error(&text, &["steel", "foam"]), None, &["no $Entities"]);
    }

    #[test]
    fn unknown_sections_are_skipped() {
        let text = format!(
            "{Q4_41}$Comments\n$odd text\n$EndComments\n$NodeData\n1\n\"u\"\n$EndNodeData\n"
        );
        assert!(read_msh(&text, &["steel", "foam"]).is_ok());
    }

    /// Meshes written by Gmsh 4.15 itself (tests/data/gmsh/generate.py).
    const GMSH_Q8_FLIPPED: &str =
        include_str!("../../tests/data/gmsh/two_squares_q8_flipped_v41.msh");
    const GMSH_T3_GROUPS: &str =
        include_str!("../../tests/data/gmsh/two_squares_t3_extra_group_v22.msh");
    const GMSH_Q9: &str = include_str!("../../tests/data/gmsh/two_squares_q9_v22.msh");
    const GMSH_DISK: &str = include_str!("../../tests/data/gmsh/disk_t6_v41.msh");

    /// Material 0 left of x2 = 1, material 1 right of it.
    fn assert_steel_left(mesh: &Mesh) {
        for el in &mesh.elements {
            let xy = mesh.element_coords(el);
            let x2 = xy.iter().map(|p| p[0]).sum::<f64>() / xy.len() as f64;
            assert_eq!(el.material, usize::from(x2 > 1.0), "{el:?}");
        }
    }

    #[test]
    fn gmsh_written_files() {
        let materials = ["steel", "foam"];
        // Gmsh wrote every element of the flipped squares clockwise
        let q8 = read_msh(GMSH_Q8_FLIPPED, &materials).unwrap();
        assert!(q8.elements.iter().all(|e| e.kind == ElementKind::Q8));
        assert!(q8
            .nodes
            .iter()
            .all(|p| p[1] <= 1e-12 && p[1] >= -1.0 - 1e-12));
        assert_counter_clockwise(&q8);
        assert_mid_nodes(&q8);
        assert_steel_left(&q8);
        assert!((q8.area() - 2.0).abs() < 1e-12);
        // format 2.2 repeats each element, under a new tag, for the group "section"
        let t3 = read_msh(GMSH_T3_GROUPS, &materials).unwrap();
        assert_eq!(t3.elements.len(), 28);
        assert!(t3.elements.iter().all(|e| e.kind == ElementKind::T3));
        assert_steel_left(&t3);
        assert!((t3.area() - 2.0).abs() < 1e-12);
        // 61 nodes in the file, of which 12 quadrangle centres are dropped
        let q9 = read_msh(GMSH_Q9, &materials).unwrap();
        assert_eq!(q9.nodes.len(), 61 - 12);
        assert!(q9.elements.iter().all(|e| e.kind == ElementKind::Q8));
        assert_steel_left(&q9);
        assert!((q9.area() - 2.0).abs() < 1e-12);
        // curved 6-node triangles: the area is close to the disk's
        let disk = read_msh(GMSH_DISK, &["steel"]).unwrap();
        assert!(disk.elements.iter().all(|e| e.kind == ElementKind::T6));
        assert!((disk.area() - std::f64::consts::PI / 4.0).abs() < 1e-3);
    }

    /// Truncation at every character and corruption of every field must give errors, never
    /// panics.
    #[test]
    fn no_panic_on_damaged_files() {
        let materials = ["steel", "foam", "all"];
        let check = |text: &str| {
            if let Err(GmshError { line: Some(l), .. }) = read_msh(text, &materials) {
                assert!(l >= 1 && l <= text.lines().count().max(1), "line {l}");
            }
        };
        for text in [Q4_41, Q8_22, T3_22, T6_41, Q9_22] {
            for (cut, _) in text.char_indices() {
                check(&text[..cut]);
            }
        }
        let files = [Q4_41, T3_22, T6_41, GMSH_Q8_FLIPPED, GMSH_T3_GROUPS];
        for (k, text) in files.into_iter().enumerate() {
            let lines: Vec<&str> = text.lines().collect();
            for i in 0..lines.len() {
                check(&lines[..i].join("\n"));
                let fields: Vec<&str> = lines[i].split_whitespace().collect();
                let mut variants = vec![String::new(), format!("{0}\n{0}", lines[i])];
                // every field of the small files (the Gmsh ones would take too long)
                for j in 0..if k < 3 { fields.len() } else { 0 } {
                    for bad in ["x", "-1", "0", "99999999999999", "1e300", "\"", "$"] {
                        let mut f = fields.clone();
                        f[j] = bad;
                        variants.push(f.join(" "));
                    }
                }
                for v in variants {
                    let mut damaged = lines.clone();
                    damaged[i] = &v;
                    check(&damaged.join("\n"));
                }
            }
        }
    }
}
