//! What both formats are read into: nodes, 2D elements and physical names as the file
//! gives them, and what the reader does with each Gmsh element type.

use super::records::*;
use super::{GmshError, Result};
use crate::section::shape::ElementKind;
use std::collections::HashMap;

/// A node of the file.
#[derive(Debug)]
pub(super) struct RawNode {
    pub(super) tag: u64,
    pub(super) xyz: [f64; 3],
    pub(super) line: usize,
}

/// A 2D element of the file, before materials are assigned.
#[derive(Debug)]
pub(super) struct RawElement {
    pub(super) tag: u64,
    pub(super) line: usize,
    /// The kind it becomes.
    pub(super) kind: ElementKind,
    /// Node tags as in the file (a 9-node quadrangle keeps its centre node here).
    pub(super) nodes: Vec<u64>,
    /// Physical tags of the groups it belongs to.
    pub(super) groups: Vec<i64>,
    /// Its surface entity (format 4.1), for messages.
    pub(super) surface: Option<i64>,
}

impl RawElement {
    /// "element 7" or "element 7 (surface 2)", for messages.
    pub(super) fn describe(&self) -> String {
        match self.surface {
            Some(s) => format!("element {} (surface {s})", self.tag),
            None => format!("element {}", self.tag),
        }
    }
}

/// A physical group name and the line it was given at.
#[derive(Debug)]
pub(super) struct PhysicalName {
    pub(super) name: String,
    pub(super) line: usize,
}

/// Physical names by (dimension, physical tag).
pub(super) type PhysicalNames = HashMap<(u64, i64), PhysicalName>;

/// The nodes, 2D elements and physical names of a file, in either format.
#[derive(Debug, Default)]
pub(super) struct RawMesh {
    pub(super) nodes: Vec<RawNode>,
    pub(super) node_index: HashMap<u64, usize>,
    pub(super) elements: Vec<RawElement>,
    pub(super) element_index: HashMap<u64, usize>,
    pub(super) element_by_nodes: HashMap<(ElementKind, Vec<u64>), usize>,
    pub(super) names: PhysicalNames,
}

impl RawMesh {
    /// Adds a node; a tag given twice is an error.
    pub(super) fn add_node(&mut self, tag: u64, xyz: [f64; 3], line: usize) -> Result<()> {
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
    pub(super) fn add_element(&mut self, el: RawElement) -> Result<()> {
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
pub(super) fn parse_physical_names(section: &Section) -> Result<PhysicalNames> {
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
pub(super) fn physical_names(sections: &Sections) -> Result<PhysicalNames> {
    match sections.find("PhysicalNames")? {
        Some(s) => parse_physical_names(s),
        None => Ok(PhysicalNames::new()),
    }
}

/// Checks that `$MeshFormat` holds only its version line.
pub(super) fn check_format_section(sections: &Sections) -> Result<()> {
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
pub(super) enum TypeClass {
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
pub(super) const SUPPORTED: &str =
    "supported 2D types: 2 (3-node triangle), 3 (4-node quadrangle), \
    9 (6-node triangle), 10 (9-node quadrangle, read as 8-node), 16 (8-node quadrangle); \
    mesh with Mesh.ElementOrder = 1 or 2";

/// Classifies a Gmsh element type number (numbering of Gmsh's element type list).
pub(super) fn classify(gmsh_type: u64) -> TypeClass {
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
pub(super) fn type_error(line: usize, tag: u64, gmsh_type: u64) -> GmshError {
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
pub(super) fn element_nodes(r: &Record, first: usize, count: usize) -> Result<Vec<u64>> {
    r.expect_len(
        first.saturating_add(count),
        &format!("an element with {count} nodes"),
    )?;
    (first..first + count)
        .map(|i| r.uint(i, "a node tag"))
        .collect()
}
