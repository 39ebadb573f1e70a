//! The building blocks of the generators: mapped structured blocks and grids, layer stacks
//! and their material axes, joining and welding blocks, splitting quadrilaterals into
//! triangles.

use super::*;

/// A structured block of elements on the tensor product of the parameter break points `u`
/// (ξ direction) and `v` (η direction), both increasing, mapped to the section plane by
/// `map(u, v) → (x2, x3)`; `cell(i, j)` gives the content of the cell between `u[i..=i+1]`
/// and `v[j..=j+1]`. Q8 mid-side nodes are mapped from the parameter mid-points, so they lie
/// on curved edges exactly. `map` must preserve orientation (counter-clockwise elements).
/// Triangles split each quadrilateral along its diagonal. Elements run along `u` first,
/// then `v`; unused nodes (around empty cells) are dropped.
pub(super) fn mapped_block(
    u: &[f64],
    v: &[f64],
    kind: ElementKind,
    map: impl Fn(f64, f64) -> [f64; 2],
    cell: impl Fn(usize, usize) -> Cell,
) -> Mesh {
    let quadratic = match kind {
        ElementKind::Q4 => false,
        ElementKind::Q8 => true,
        ElementKind::T3 | ElementKind::T6 => {
            let quads = mapped_block(u, v, kind.quadratic_quad(), map, cell);
            return split_into_triangles(&quads, kind);
        }
    };
    debug_assert!(
        [u, v]
            .iter()
            .all(|b| b.len() >= 2 && b.windows(2).all(|w| w[0] < w[1])),
        "break points must increase"
    );
    let (nx, ny) = (u.len() - 1, v.len() - 1);
    let step = if quadratic { 2 } else { 1 };
    let (lx, ly) = (step * nx + 1, step * ny + 1);
    let mut index = vec![usize::MAX; lx * ly];
    let mut nodes = Vec::new();
    let coord = |b: &[f64], i: usize| {
        if i.is_multiple_of(step) {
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
            nodes.push(map(coord(u, i), coord(v, j)));
        }
    }
    let id = |i: usize, j: usize| index[j * lx + i];
    let mut elements = Vec::with_capacity(nx * ny);
    for cj in 0..ny {
        for ci in 0..nx {
            let Some((material, axes)) = cell(ci, cj) else {
                continue;
            };
            let (i, j, s) = (step * ci, step * cj, step);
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
    let mut mesh = Mesh { nodes, elements };
    mesh.compact();
    mesh
}

/// A structured grid of quadrilaterals (Q4 or Q8; T3/T6 by splitting) on the tensor product of
/// the break points `x2` and `x3` (both increasing); `cell(j)` gives the material index and the
/// ply angle of the row of cells `j` along x3 (the layer plane is (x1, x2), normal +x3).
pub fn grid(
    x2: &[f64],
    x3: &[f64],
    kind: ElementKind,
    cell: impl Fn(usize) -> (usize, f64),
) -> Mesh {
    mapped_block(x2, x3, kind, identity, |_, j| {
        let (material, angle) = cell(j);
        Some((material, ply_axes(tangent(UP), angle)))
    })
}

pub(super) fn identity(x2: f64, x3: f64) -> [f64; 2] {
    [x2, x3]
}

pub(super) const UP: [f64; 2] = [0.0, 1.0];
pub(super) const DOWN: [f64; 2] = [0.0, -1.0];
pub(super) const RIGHT: [f64; 2] = [1.0, 0.0];
pub(super) const LEFT: [f64; 2] = [-1.0, 0.0];

/// The in-plane tangent `t = (n3, −n2)` of a layer with outward normal `n`, so that
/// `x1 × t = n` (module documentation).
fn tangent(normal: [f64; 2]) -> [f64; 2] {
    [normal[1], -normal[0]]
}

/// Material index and axes of an element in `layer` whose outward normal is `normal`.
pub(super) fn layer_cell(layer: &Layer, normal: [f64; 2]) -> Cell {
    Some((layer.material, ply_axes(tangent(normal), layer.angle)))
}

/// Total thickness of a layup.
pub(super) fn thickness(layers: &[Layer]) -> f64 {
    layers.iter().map(|l| l.thickness).sum()
}

/// Break points through a stack of layers laid from `start` up to `end` (`end − start` being
/// their total thickness; the last break is pinned to `end` against rounding), first layer at
/// `start`, and the layer of each cell between consecutive breaks.
pub(super) fn stack<'a>(
    start: f64,
    end: f64,
    layers: impl IntoIterator<Item = &'a Layer>,
) -> (Vec<f64>, Vec<&'a Layer>) {
    let mut at = vec![start];
    let mut cells = Vec::new();
    let mut z = start;
    for l in layers {
        debug_assert!(l.elements >= 1 && l.thickness > 0.0, "{l:?}");
        for k in 1..=l.elements {
            at.push(z + l.thickness * k as f64 / l.elements as f64);
            cells.push(l);
        }
        z += l.thickness;
    }
    debug_assert!((z - end).abs() <= 1e-9 * (start.abs() + end.abs() + z.abs()));
    if let Some(last) = at.last_mut() {
        *last = end;
    }
    (at, cells)
}

/// Concatenates break-point lists that meet end to start, keeping each meeting point once.
pub(super) fn chain(parts: &[&[f64]]) -> Vec<f64> {
    let mut out = parts[0].to_vec();
    for p in &parts[1..] {
        out.extend_from_slice(&p[1..]);
    }
    out
}

/// Places `b`'s nodes and elements after `a`'s (no node shared yet: see [`weld`]).
pub(super) fn join(mut a: Mesh, b: Mesh) -> Mesh {
    let offset = a.nodes.len();
    a.nodes.extend(b.nodes);
    a.elements.extend(b.elements.into_iter().map(|mut e| {
        e.nodes.iter_mut().for_each(|n| *n += offset);
        e
    }));
    a
}

/// Merges nodes that lie within `tolerance` of each other (blocks meeting along an edge, a
/// closed block's seam), keeping the first of each group, and drops the unused ones.
pub(super) fn weld(mut mesh: Mesh, tolerance: f64) -> Mesh {
    let key = |p: [f64; 2]| {
        (
            (p[0] / tolerance).floor() as i64,
            (p[1] / tolerance).floor() as i64,
        )
    };
    let mut buckets: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    let mut target = Vec::with_capacity(mesh.nodes.len());
    for (i, &p) in mesh.nodes.iter().enumerate() {
        let (kx, ky) = key(p);
        let close = |&&q: &&usize| {
            let r: [f64; 2] = mesh.nodes[q];
            (r[0] - p[0]).hypot(r[1] - p[1]) <= tolerance
        };
        let found = (-1..=1)
            .flat_map(|dx| (-1..=1).map(move |dy| (kx + dx, ky + dy)))
            .filter_map(|k| buckets.get(&k))
            .find_map(|b| b.iter().find(close).copied());
        target.push(found.unwrap_or_else(|| {
            buckets.entry((kx, ky)).or_default().push(i);
            i
        }));
    }
    for el in &mut mesh.elements {
        el.nodes.iter_mut().for_each(|n| *n = target[*n]);
    }
    mesh.compact();
    mesh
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

/// Splits each quadrilateral of a block into two triangles along the diagonal from its corner
/// 0 to corner 2: Q4 → 2 T3, Q8 → 2 T6, the diagonal's mid-node being the image of the Q8's
/// centre (the middle of a straight quadrilateral; on a curved one the T6 pair interpolates
/// the Q8's map at their nodes, which keeps thin curved elements valid).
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
            let mid = nodes.len();
            nodes.push(q.kind.map(&quads.element_coords(q), 0.0, 0.0).x);
            elements.push(tri(vec![n[0], n[1], n[2], n[4], n[5], mid]));
            elements.push(tri(vec![n[0], n[2], n[3], mid, n[6], n[7]]));
        }
    }
    Mesh { nodes, elements }
}
