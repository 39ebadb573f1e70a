//! Mesh generators for the common section shapes: rectangles and layered rectangles.
//! Every generated section is centred on the reference line (PRECISIONS.md).

use super::material::ply_axes;
use super::mesh::{Element, Mesh};
use super::shape::ElementKind;

/// One layer of a layup: material index, thickness, elements through the thickness and
/// ply angle (radians) about the layer normal.
#[derive(Clone, Debug, PartialEq)]
pub struct Layer {
    /// Index into the material list.
    pub material: usize,
    /// Thickness (m), > 0.
    pub thickness: f64,
    /// Elements through the thickness, ≥ 1.
    pub elements: usize,
    /// Ply angle (radians): fibre turned from x1 towards the layer's in-plane tangent.
    pub angle: f64,
}

/// A structured grid of quadrilaterals (Q4 or Q8) on the tensor product of the break points
/// `x2` and `x3` (both increasing); `cell(j)` gives the material index and the ply angle of
/// the row of cells `j` along x3 (the layer plane is (x1, x2), normal +x3).
pub fn grid(
    x2: &[f64],
    x3: &[f64],
    kind: ElementKind,
    cell: impl Fn(usize) -> (usize, f64),
) -> Mesh {
    let quadratic = match kind {
        ElementKind::Q4 => false,
        ElementKind::Q8 => true,
        ElementKind::T3 | ElementKind::T6 => {
            // triangles: split each Q4/Q8 cell along its diagonal
            return split_into_triangles(&grid(x2, x3, kind.quadratic_quad(), cell), kind);
        }
    };
    let (nx, ny) = (x2.len() - 1, x3.len() - 1);
    let step = if quadratic { 2 } else { 1 };
    let (lx, ly) = (step * nx + 1, step * ny + 1);
    let mut index = vec![usize::MAX; lx * ly];
    let mut nodes = Vec::new();
    let coord = |b: &[f64], i: usize| {
        if i % step == 0 {
            b[i / step]
        } else {
            0.5 * (b[i / step] + b[i / step + 1])
        }
    };
    for j in 0..ly {
        for i in 0..lx {
            if quadratic && i % 2 == 1 && j % 2 == 1 {
                continue;
            }
            index[j * lx + i] = nodes.len();
            nodes.push([coord(x2, i), coord(x3, j)]);
        }
    }
    let id = |i: usize, j: usize| index[j * lx + i];
    let mut elements = Vec::with_capacity(nx * ny);
    for cj in 0..ny {
        let (material, angle) = cell(cj);
        let axes = ply_axes([1.0, 0.0], angle);
        for ci in 0..nx {
            let (i, j) = (step * ci, step * cj);
            let s = step;
            let mut n = vec![id(i, j), id(i + s, j), id(i + s, j + s), id(i, j + s)];
            if quadratic {
                n.extend([
                    id(i + 1, j),
                    id(i + 2, j + 1),
                    id(i + 1, j + 2),
                    id(i, j + 1),
                ]);
            }
            elements.push(Element {
                kind,
                nodes: n,
                material,
                axes,
            });
        }
    }
    Mesh { nodes, elements }
}

impl ElementKind {
    fn quadratic_quad(self) -> ElementKind {
        if self.is_quadratic() {
            ElementKind::Q8
        } else {
            ElementKind::Q4
        }
    }
}

/// Splits each quadrilateral of a grid mesh into two triangles (Q4 → 2 T3, Q8 → 2 T6 with the
/// diagonal's mid-node added).
fn split_into_triangles(quads: &Mesh, kind: ElementKind) -> Mesh {
    let mut nodes = quads.nodes.clone();
    let mut elements = Vec::with_capacity(2 * quads.elements.len());
    for q in &quads.elements {
        let n = &q.nodes;
        let tri = |nodes: Vec<usize>| Element {
            kind,
            nodes,
            material: q.material,
            axes: q.axes,
        };
        if kind == ElementKind::T3 {
            elements.push(tri(vec![n[0], n[1], n[2]]));
            elements.push(tri(vec![n[0], n[2], n[3]]));
        } else {
            let (a, b) = (quads.nodes[n[0]], quads.nodes[n[2]]);
            let mid = nodes.len();
            nodes.push([0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
            elements.push(tri(vec![n[0], n[1], n[2], n[4], n[5], mid]));
            elements.push(tri(vec![n[0], n[2], n[3], mid, n[6], n[7]]));
        }
    }
    Mesh { nodes, elements }
}

/// `n` equal intervals of [a, b] as break points.
pub fn breaks(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|i| a + (b - a) * i as f64 / n as f64).collect()
}

/// A homogeneous rectangle `width` (along x2) × `height` (along x3) centred on the origin,
/// with `nx` × `ny` elements.
pub fn rectangle(
    width: f64,
    height: f64,
    nx: usize,
    ny: usize,
    kind: ElementKind,
    material: usize,
) -> Mesh {
    grid(
        &breaks(-0.5 * width, 0.5 * width, nx),
        &breaks(-0.5 * height, 0.5 * height, ny),
        kind,
        |_| (material, 0.0),
    )
}

/// A rectangle of `width` along x2 with `nx` elements, made of `layers` stacked from the
/// bottom (−x3) to the top (+x3), centred on the origin.
pub fn layered_rectangle(width: f64, nx: usize, layers: &[Layer], kind: ElementKind) -> Mesh {
    let total: f64 = layers.iter().map(|l| l.thickness).sum();
    let mut x3 = vec![-0.5 * total];
    let mut rows = Vec::new();
    let mut z = -0.5 * total;
    for l in layers {
        for k in 1..=l.elements {
            x3.push(z + l.thickness * k as f64 / l.elements as f64);
            rows.push((l.material, l.angle));
        }
        z += l.thickness;
    }
    // the last break is exactly +total/2 up to rounding; pin it
    if let Some(last) = x3.last_mut() {
        *last = 0.5 * total;
    }
    grid(&breaks(-0.5 * width, 0.5 * width, nx), &x3, kind, |j| {
        rows[j]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_meshes_are_valid_with_exact_area() {
        for kind in [
            ElementKind::Q4,
            ElementKind::Q8,
            ElementKind::T3,
            ElementKind::T6,
        ] {
            let m = rectangle(2.0, 3.0, 4, 5, kind, 0);
            m.validate(1).unwrap();
            assert!((m.area() - 6.0).abs() < 1e-12, "{kind:?}");
        }
        let q8 = rectangle(1.0, 1.0, 2, 3, ElementKind::Q8, 0);
        // (2·2+1)(2·3+1) lattice minus 2·3 centres
        assert_eq!(q8.nodes.len(), 5 * 7 - 6);
    }

    #[test]
    fn layers_stack_bottom_to_top() {
        let layers = [
            Layer {
                material: 0,
                thickness: 0.5,
                elements: 2,
                angle: 0.0,
            },
            Layer {
                material: 1,
                thickness: 1.5,
                elements: 3,
                angle: 0.3,
            },
        ];
        let m = layered_rectangle(1.0, 2, &layers, ElementKind::Q8);
        m.validate(2).unwrap();
        assert!((m.area() - 2.0).abs() < 1e-12);
        let bottom = &m.elements[0];
        assert_eq!(bottom.material, 0);
        assert!(m.nodes[bottom.nodes[0]][1] + 1.0 < 1e-12);
        let top = m.elements.last().unwrap();
        assert_eq!(top.material, 1);
    }
}
