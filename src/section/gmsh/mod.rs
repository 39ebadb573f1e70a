//! Reader for Gmsh `.msh` section meshes, ASCII formats 4.1 and 2.2 (detected from
//! `$MeshFormat`; binary files and other versions are rejected).
//!
//! What is read, and how it maps onto a [`Mesh`]:
//! - Node coordinates: Gmsh x → section x2, y → x3. Every node used by a 2D element must
//!   have the same z (within 1e-9 of the mesh's in-plane size); z itself is discarded.
//! - 2D elements by Gmsh type: 2 (3-node triangle) → T3, 3 (4-node quadrangle) → Q4,
//!   9 (6-node triangle) → T6, 16 (8-node quadrangle) → Q8; Gmsh's node orders are ours
//!   (see [`ElementKind`](super::shape::ElementKind)). Type 10 (9-node quadrangle) is read
//!   as a Q8: its ninth (centre) node is dropped, so geometry and field become serendipity
//!   ones. Other 2D types (cubic and higher triangles and quadrangles, polygons) and all 3D
//!   elements are errors; 0D and 1D elements (points, lines) are ignored.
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
//!
//! The reading goes in layers, one file each: `records.rs` splits the text into lines,
//! `$Name` … `$EndName` sections and whitespace-separated records; `v22.rs` and `v41.rs`
//! parse the sections of each format into the same raw nodes, elements and physical names
//! (`raw.rs`, with the element type table); `build.rs` turns those into the section mesh.

mod build;
mod raw;
mod records;
#[cfg(test)]
mod tests;
mod v22;
mod v41;

use super::mesh::Mesh;
use build::build;
use records::{read_format, Line, Sections, Version};
use std::fmt;
use v22::parse_v22;
use v41::parse_v41;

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
    pub(super) fn at(line: usize, message: impl Into<String>) -> Self {
        GmshError {
            line: Some(line),
            message: message.into(),
        }
    }

    /// An error about the file as a whole.
    pub(super) fn general(message: impl Into<String>) -> Self {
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

pub(super) type Result<T> = std::result::Result<T, GmshError>;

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
