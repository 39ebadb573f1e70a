//! From the file's contents to a section mesh: materials resolved from the physical
//! groups, elements oriented counter-clockwise, unused nodes dropped, the mesh checked and
//! its complaints restated with the file's tags and lines.

use super::raw::*;
use super::{GmshError, Result};
use crate::section::mesh::{Element, Mesh, MeshError};
use crate::section::shape::ElementKind;
use nalgebra::Matrix3;

/// Quoted, comma-separated material names for messages.
pub(super) fn known_materials(material_names: &[&str]) -> String {
    if material_names.is_empty() {
        return "(none)".to_string();
    }
    let quoted: Vec<String> = material_names.iter().map(|m| format!("\"{m}\"")).collect();
    quoted.join(", ")
}

/// Builds, orients, compacts and validates the section mesh.
pub(super) fn build(raw: &RawMesh, material_names: &[&str]) -> Result<Mesh> {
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
pub(super) fn resolve_material(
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
pub(super) fn no_material(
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
pub(super) fn node_indices(el: &RawElement, raw: &RawMesh) -> Result<Vec<usize>> {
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
pub(super) fn corner_area2(el: &Element, coords: &[[f64; 2]]) -> f64 {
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
pub(super) fn orient_counter_clockwise(el: &mut Element, coords: &[[f64; 2]]) {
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
pub(super) fn check_planar(mesh: &Mesh, raw: &RawMesh) -> Result<()> {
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
pub(super) fn used_nodes(mesh: &Mesh) -> Vec<usize> {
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
pub(super) fn is_flat(el: &Element, coords: &[[f64; 2]]) -> bool {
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
pub(super) fn mesh_error(e: MeshError, raw: &RawMesh, mesh: &Mesh, used: &[usize]) -> GmshError {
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
        // not met from a file: the reader drops the nodes no element uses before the check
        MeshError::UnusedNode { node } => match used.get(node).and_then(|&i| raw.nodes.get(i)) {
            Some(n) => GmshError::at(n.line, format!("node {} belongs to no element", n.tag)),
            None => GmshError::general(format!("node #{node} belongs to no element")),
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
