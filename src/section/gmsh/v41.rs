//! The sections of a format 4.1 file: `$Entities` (the physical groups of each surface),
//! `$Nodes` and `$Elements` in entity blocks.

use super::raw::*;
use super::records::*;
use super::{GmshError, Result};
use std::collections::HashMap;

/// Physical tags of each surface entity, and the line of its record.
pub(super) type Surfaces = HashMap<i64, (Vec<i64>, usize)>;

/// Reads a format 4.1 file's sections.
pub(super) fn parse_v41(sections: &Sections) -> Result<RawMesh> {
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
pub(super) fn parse_entities(section: &Section) -> Result<Surfaces> {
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
pub(super) fn parse_entity(r: &Record, dim: usize, what: &str) -> Result<(i64, Vec<i64>)> {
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
pub(super) fn block_counts(r: &Record, items: &str) -> Result<(usize, usize)> {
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
pub(super) fn check_total(
    header: &Record,
    items: &str,
    declared: usize,
    read: usize,
) -> Result<()> {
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
pub(super) fn parse_nodes_v41(section: &Section, raw: &mut RawMesh) -> Result<()> {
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
pub(super) fn parse_elements_v41(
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
pub(super) fn surface_groups(
    h: &Record,
    entity: i64,
    surfaces: Option<&Surfaces>,
) -> Result<Vec<i64>> {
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
