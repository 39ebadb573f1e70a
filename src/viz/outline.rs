//! The outline of a section mesh: the element edges that belong to one element only
//! (boundary edges), chained into loops. Elements run counter-clockwise (the mesh checks
//! enforce it), so the outer boundary comes out counter-clockwise and holes clockwise.
//! Quadratic elements contribute their mid-side nodes, so curved edges stay curved.

use crate::section::{ElementKind, Mesh};
use std::collections::HashMap;

/// The nodes of an element in order around its perimeter (corners and mid-sides; the
/// orderings of [`ElementKind`]).
pub fn perimeter(kind: ElementKind) -> &'static [usize] {
    match kind {
        ElementKind::Q4 => &[0, 1, 2, 3],
        ElementKind::Q8 => &[0, 4, 1, 5, 2, 6, 3, 7],
        ElementKind::T3 => &[0, 1, 2],
        ElementKind::T6 => &[0, 3, 1, 4, 2, 5],
    }
}

/// One boundary loop (or, in a mesh with hanging nodes, an open chain) of mesh nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct Loop {
    /// Mesh node indices in order along the boundary (the first is not repeated at the end).
    pub nodes: Vec<usize>,
    /// Whether the last node connects back to the first.
    pub closed: bool,
}

impl Loop {
    /// The consecutive node pairs along the loop (including the closing pair).
    pub fn segments(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let n = self.nodes.len();
        let count = if self.closed { n } else { n.saturating_sub(1) };
        (0..count).map(move |i| (i, (i + 1) % n))
    }
}

/// A directed boundary edge: the mesh nodes from one corner to the next.
struct Edge {
    nodes: Vec<usize>,
}

/// The boundary loops of `mesh`, in a deterministic order (by first element).
pub fn outline(mesh: &Mesh) -> Vec<Loop> {
    let mut edges = Vec::new();
    for el in &mesh.elements {
        let per = perimeter(el.kind);
        let step = if el.kind.is_quadratic() { 2 } else { 1 };
        for k in (0..per.len()).step_by(step) {
            let nodes: Vec<usize> = (0..=step)
                .map(|j| el.nodes[per[(k + j) % per.len()]])
                .collect();
            edges.push(Edge { nodes });
        }
    }
    let key = |e: &Edge| {
        let (a, b) = (e.nodes[0], *e.nodes.last().unwrap_or(&e.nodes[0]));
        (a.min(b), a.max(b))
    };
    let mut count: HashMap<(usize, usize), usize> = HashMap::new();
    for e in &edges {
        *count.entry(key(e)).or_default() += 1;
    }
    let boundary: Vec<Edge> = edges.into_iter().filter(|e| count[&key(e)] == 1).collect();
    let mut from: HashMap<usize, Vec<usize>> = HashMap::new();
    for (i, e) in boundary.iter().enumerate() {
        from.entry(e.nodes[0]).or_default().push(i);
    }
    let mut used = vec![false; boundary.len()];
    let mut loops = Vec::new();
    for first in 0..boundary.len() {
        if used[first] {
            continue;
        }
        let start = boundary[first].nodes[0];
        let mut nodes = Vec::new();
        let mut current = first;
        let closed = loop {
            used[current] = true;
            let e = &boundary[current].nodes;
            nodes.extend_from_slice(&e[..e.len() - 1]);
            let end = e[e.len() - 1];
            if end == start {
                break true;
            }
            let next = from
                .get(&end)
                .and_then(|list| list.iter().copied().find(|&i| !used[i]));
            match next {
                Some(i) => current = i,
                None => {
                    nodes.push(end);
                    break false;
                }
            }
        };
        loops.push(Loop { nodes, closed });
    }
    loops
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::section::generate;

    /// Signed area of a closed loop (shoelace).
    fn area(mesh: &Mesh, l: &Loop) -> f64 {
        l.segments()
            .map(|(i, j)| {
                let (p, q) = (mesh.nodes[l.nodes[i]], mesh.nodes[l.nodes[j]]);
                0.5 * (p[0] * q[1] - q[0] * p[1])
            })
            .sum()
    }

    #[test]
    fn rectangle_outline_is_one_counter_clockwise_loop_through_every_boundary_node() {
        for kind in [ElementKind::Q4, ElementKind::Q8] {
            let mesh = generate::rectangle(0.04, 0.01, 8, 2, kind, 0);
            let loops = outline(&mesh);
            assert_eq!(loops.len(), 1);
            let l = &loops[0];
            assert!(l.closed);
            // boundary nodes: 2 (nx + ny) corners, as many mid-sides for Q8
            let per_side = if kind == ElementKind::Q8 { 2 } else { 1 };
            assert_eq!(l.nodes.len(), 2 * (8 + 2) * per_side);
            // the enclosed area is the rectangle's, counter-clockwise (exact: straight edges)
            assert!((area(&mesh, l) - 0.04 * 0.01).abs() < 1e-18);
        }
    }

    #[test]
    fn tube_outline_has_an_outer_counter_clockwise_and_an_inner_clockwise_loop() {
        let layers = [generate::Layer {
            material: 0,
            thickness: 0.002,
            elements: 2,
            angle: 0.0,
        }];
        let mesh = generate::tube(0.01, &layers, 16, ElementKind::Q8);
        let loops = outline(&mesh);
        assert_eq!(loops.len(), 2);
        let mut areas: Vec<f64> = loops.iter().map(|l| area(&mesh, l)).collect();
        areas.sort_by(f64::total_cmp);
        // polygons through the Q8 boundary nodes (32 per circle) of radii 10 and 12 mm:
        // n r² sin(2π/n) / 2, clockwise (negative) inside
        let polygon = |r: f64| 0.5 * 32.0 * r * r * (2.0 * std::f64::consts::PI / 32.0).sin();
        assert!((areas[0] + polygon(0.01)).abs() < 1e-15, "{areas:?}");
        assert!((areas[1] - polygon(0.012)).abs() < 1e-15, "{areas:?}");
        assert!(loops.iter().all(|l| l.closed && l.nodes.len() == 32));
    }
}
