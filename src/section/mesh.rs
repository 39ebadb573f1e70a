//! The 2D section mesh: nodes in the (x2, x3) plane, elements with a material and a material
//! orientation each; checks for inverted or degenerate elements and disconnected parts.

use super::shape::ElementKind;
use nalgebra::Matrix3;
use std::fmt;

/// One element of the section mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// Family and order.
    pub kind: ElementKind,
    /// Node indices in the ordering of [`ElementKind`].
    pub nodes: Vec<usize>,
    /// Index into the material list the mesh is analysed with.
    pub material: usize,
    /// Material axes as columns, in section coordinates (x1, x2, x3): the element-wise
    /// material orientation (identity: material axes along the section axes).
    pub axes: Matrix3<f64>,
}

/// A cross-section mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Node coordinates (x2, x3).
    pub nodes: Vec<[f64; 2]>,
    /// Elements.
    pub elements: Vec<Element>,
}

/// What is wrong with a mesh. Element and node ids are 0-based positions in the mesh
/// (a Gmsh reader maps them back to the file's tags in its own messages).
#[derive(Clone, Debug, PartialEq)]
pub enum MeshError {
    /// No elements at all.
    Empty,
    /// An element refers to a node that does not exist, or repeats a node.
    BadConnectivity {
        /// Element index.
        element: usize,
        /// Detail.
        detail: String,
    },
    /// The Jacobian determinant is ≤ 0 (inverted) or tiny (degenerate) somewhere in the element.
    Inverted {
        /// Element index.
        element: usize,
        /// Smallest Jacobian determinant found relative to the element's size.
        relative_jacobian: f64,
    },
    /// A node coordinate is NaN or infinite.
    BadNode {
        /// Node index.
        node: usize,
    },
    /// A node belongs to no element: its warping would be free (E singular).
    UnusedNode {
        /// Node index.
        node: usize,
    },
    /// The mesh falls into several parts that share no node.
    Disconnected {
        /// Number of parts.
        parts: usize,
        /// One element of each part beyond the first.
        examples: Vec<usize>,
    },
    /// An element's material index is out of range.
    UnknownMaterial {
        /// Element index.
        element: usize,
        /// Material index.
        material: usize,
    },
}

impl fmt::Display for MeshError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MeshError::Empty => write!(f, "the section mesh has no elements"),
            MeshError::BadConnectivity { element, detail } => {
                write!(f, "element {element}: {detail}")
            }
            MeshError::Inverted {
                element,
                relative_jacobian,
            } => {
                if *relative_jacobian <= 0.0 {
                    write!(
                        f,
                        "element {element} is inverted (Jacobian determinant {relative_jacobian:.3e} \
                         relative to its size; nodes must run counter-clockwise)"
                    )
                } else {
                    write!(
                        f,
                        "element {element} is degenerate (Jacobian determinant \
                         {relative_jacobian:.3e} relative to its size)"
                    )
                }
            }
            MeshError::BadNode { node } => write!(f, "node {node} has a non-finite coordinate"),
            MeshError::UnusedNode { node } => write!(
                f,
                "node {node} belongs to no element (its warping would be undetermined); drop \
                 the nodes that no element uses (Mesh::compact)"
            ),
            MeshError::Disconnected { parts, examples } => write!(
                f,
                "the section mesh has {parts} disconnected parts (elements {examples:?} lie in \
                 parts apart from element 0's); a section must be one connected region"
            ),
            MeshError::UnknownMaterial { element, material } => {
                write!(
                    f,
                    "element {element} refers to material #{material}, which does not exist"
                )
            }
        }
    }
}

impl std::error::Error for MeshError {}

/// Relative Jacobian below which an element counts as degenerate.
const DEGENERATE: f64 = 1e-10;

impl Mesh {
    /// Checks coordinates, connectivity, orientation (positive Jacobian at every quadrature
    /// point and corner), material indices (`< material_count`), that every node belongs to
    /// an element, and connectedness.
    pub fn validate(&self, material_count: usize) -> Result<(), MeshError> {
        if self.elements.is_empty() {
            return Err(MeshError::Empty);
        }
        if let Some(node) = self
            .nodes
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(MeshError::BadNode { node });
        }
        for (id, el) in self.elements.iter().enumerate() {
            if el.nodes.len() != el.kind.node_count() {
                return Err(MeshError::BadConnectivity {
                    element: id,
                    detail: format!(
                        "a {} element needs {} nodes, got {}",
                        el.kind.name(),
                        el.kind.node_count(),
                        el.nodes.len()
                    ),
                });
            }
            if let Some(&n) = el.nodes.iter().find(|&&n| n >= self.nodes.len()) {
                return Err(MeshError::BadConnectivity {
                    element: id,
                    detail: format!("node {n} does not exist ({} nodes)", self.nodes.len()),
                });
            }
            for (a, &na) in el.nodes.iter().enumerate() {
                if el.nodes[..a].contains(&na) {
                    return Err(MeshError::BadConnectivity {
                        element: id,
                        detail: format!("node {na} appears twice"),
                    });
                }
            }
            if el.material >= material_count {
                return Err(MeshError::UnknownMaterial {
                    element: id,
                    material: el.material,
                });
            }
            let rel = self.min_relative_jacobian(id);
            if rel <= DEGENERATE {
                return Err(MeshError::Inverted {
                    element: id,
                    relative_jacobian: rel,
                });
            }
        }
        let mut used = vec![false; self.nodes.len()];
        for el in &self.elements {
            for &n in &el.nodes {
                used[n] = true;
            }
        }
        if let Some(node) = used.iter().position(|&u| !u) {
            return Err(MeshError::UnusedNode { node });
        }
        self.check_connected()
    }

    /// Coordinates of an element's nodes.
    pub fn element_coords(&self, el: &Element) -> Vec<[f64; 2]> {
        el.nodes.iter().map(|&n| self.nodes[n]).collect()
    }

    /// Smallest Jacobian determinant over the quadrature points and the corners, divided
    /// by the element's reference-area-scaled size (area of the corner polygon / reference area).
    fn min_relative_jacobian(&self, id: usize) -> f64 {
        let el = &self.elements[id];
        let xy = self.element_coords(el);
        let corners = el.kind.corner_count();
        // shoelace area of the corner polygon as the size scale
        let mut area = 0.0;
        for i in 0..corners {
            let (p, q) = (xy[i], xy[(i + 1) % corners]);
            area += 0.5 * (p[0] * q[1] - q[0] * p[1]);
        }
        let ref_area = match el.kind {
            ElementKind::Q4 | ElementKind::Q8 => 4.0,
            ElementKind::T3 | ElementKind::T6 => 0.5,
        };
        let scale = area.abs().max(f64::MIN_POSITIVE) / ref_area;
        let points = el
            .kind
            .quadrature()
            .iter()
            .map(|&(x, y, _)| [x, y])
            .chain(el.kind.reference_nodes().iter().take(corners).copied());
        let mut min = f64::INFINITY;
        for [xi, eta] in points {
            min = min.min(el.kind.map(&xy, xi, eta).det / scale);
        }
        if area <= 0.0 {
            min.min(area)
        } else {
            min
        }
    }

    fn check_connected(&self) -> Result<(), MeshError> {
        let mut parent: Vec<usize> = (0..self.nodes.len()).collect();
        fn find(p: &mut [usize], mut i: usize) -> usize {
            while p[i] != i {
                p[i] = p[p[i]];
                i = p[i];
            }
            i
        }
        for el in &self.elements {
            let r0 = find(&mut parent, el.nodes[0]);
            for &n in &el.nodes[1..] {
                let r = find(&mut parent, n);
                parent[r] = r0;
            }
        }
        let root0 = find(&mut parent, self.elements[0].nodes[0]);
        let mut roots = vec![root0];
        let mut examples = Vec::new();
        for (id, el) in self.elements.iter().enumerate() {
            let r = find(&mut parent, el.nodes[0]);
            if !roots.contains(&r) {
                roots.push(r);
                examples.push(id);
            }
        }
        if roots.len() > 1 {
            return Err(MeshError::Disconnected {
                parts: roots.len(),
                examples,
            });
        }
        Ok(())
    }

    /// Drops nodes that no element uses and renumbers the rest, keeping their order.
    pub fn compact(&mut self) {
        let mut used = vec![usize::MAX; self.nodes.len()];
        for el in &self.elements {
            for &n in &el.nodes {
                if n < used.len() {
                    used[n] = 0;
                }
            }
        }
        let mut next = 0;
        let mut nodes = Vec::with_capacity(self.nodes.len());
        for (i, u) in used.iter_mut().enumerate() {
            if *u == 0 {
                *u = next;
                next += 1;
                nodes.push(self.nodes[i]);
            }
        }
        for el in &mut self.elements {
            for n in &mut el.nodes {
                if *n < used.len() {
                    *n = used[*n];
                }
            }
        }
        self.nodes = nodes;
    }

    /// Area of the section (sum of the elements' integrated areas).
    pub fn area(&self) -> f64 {
        self.elements
            .iter()
            .map(|el| {
                let xy = self.element_coords(el);
                el.kind
                    .quadrature()
                    .iter()
                    .map(|&(xi, eta, w)| w * el.kind.map(&xy, xi, eta).det)
                    .sum::<f64>()
            })
            .sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::generate::rectangle;

    #[test]
    fn inverted_element_is_named() {
        let mut m = rectangle(2.0, 1.0, 2, 1, ElementKind::Q4, 0);
        m.elements[1].nodes.reverse(); // clockwise
        match m.validate(1) {
            Err(MeshError::Inverted {
                element,
                relative_jacobian,
            }) => {
                assert_eq!(element, 1);
                assert!(relative_jacobian < 0.0);
            }
            other => panic!("{other:?}"),
        }
        let msg = m.validate(1).unwrap_err().to_string();
        assert!(
            msg.contains("element 1") && msg.contains("inverted"),
            "{msg}"
        );
    }

    #[test]
    fn degenerate_element_is_named() {
        let mut m = rectangle(2.0, 1.0, 2, 1, ElementKind::Q4, 0);
        // collapse element 0 onto a line: move its top nodes onto the bottom edge
        let top: Vec<usize> = m.elements[0].nodes[2..].to_vec();
        for n in top {
            m.nodes[n][1] = -0.5;
        }
        let msg = m.validate(1).unwrap_err().to_string();
        assert!(msg.contains("element 0"), "{msg}");
    }

    #[test]
    fn disconnected_parts_are_reported() {
        let mut a = rectangle(1.0, 1.0, 1, 1, ElementKind::Q4, 0);
        let b = rectangle(1.0, 1.0, 1, 1, ElementKind::Q4, 0);
        let offset = a.nodes.len();
        a.nodes.extend(b.nodes.iter().map(|p| [p[0] + 3.0, p[1]]));
        a.elements.extend(b.elements.iter().map(|e| Element {
            nodes: e.nodes.iter().map(|n| n + offset).collect(),
            ..e.clone()
        }));
        assert_eq!(
            a.validate(1),
            Err(MeshError::Disconnected {
                parts: 2,
                examples: vec![1]
            })
        );
    }

    #[test]
    fn bad_connectivity_and_materials_are_reported() {
        let mut m = rectangle(1.0, 1.0, 1, 1, ElementKind::Q4, 0);
        assert!(matches!(
            m.validate(0),
            Err(MeshError::UnknownMaterial {
                element: 0,
                material: 0
            })
        ));
        m.elements[0].nodes[2] = 99;
        assert!(matches!(
            m.validate(1),
            Err(MeshError::BadConnectivity { element: 0, .. })
        ));
        m.nodes[0][0] = f64::NAN;
        assert_eq!(m.validate(1), Err(MeshError::BadNode { node: 0 }));
        assert_eq!(Mesh::default().validate(1), Err(MeshError::Empty));
    }

    #[test]
    fn a_node_of_no_element_is_named_and_compact_drops_it() {
        // E would have a zero row there: the node named, at the front and in the middle
        let mut m = rectangle(1.0, 1.0, 2, 1, ElementKind::Q8, 0);
        m.nodes.insert(0, [5.0, 5.0]);
        for el in &mut m.elements {
            for n in &mut el.nodes {
                *n += 1;
            }
        }
        assert_eq!(m.validate(1), Err(MeshError::UnusedNode { node: 0 }));
        m.nodes.push([0.1, 0.2]);
        m.compact();
        assert_eq!(m.validate(1), Ok(()));
        m.nodes.insert(3, [0.3, 0.3]);
        for el in &mut m.elements {
            for n in &mut el.nodes {
                if *n >= 3 {
                    *n += 1;
                }
            }
        }
        let e = m.validate(1).unwrap_err();
        assert_eq!(e, MeshError::UnusedNode { node: 3 });
        assert!(
            e.to_string().contains("node 3 belongs to no element"),
            "{e}"
        );
    }
}
