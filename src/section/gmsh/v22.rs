//! The sections of a format 2.2 file: `$Nodes` and `$Elements` with the physical group
//! as the first tag of each element.

use super::raw::*;
use super::records::*;
use super::Result;

/// Reads a format 2.2 file's sections.
pub(super) fn parse_v22(sections: &Sections) -> Result<RawMesh> {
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
pub(super) fn parse_nodes_v22(section: &Section, raw: &mut RawMesh) -> Result<()> {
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
pub(super) fn parse_elements_v22(section: &Section, raw: &mut RawMesh) -> Result<()> {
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
