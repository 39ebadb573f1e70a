//! Mesh generators for the common section shapes: rectangles, layered rectangles, circular
//! tubes, solid circles and thin-walled rectangular boxes. Every generated section is centred
//! on the reference line (docs/accuracy.md).
//!
//! # Layups
//!
//! A wall's layers are listed **from the inside of the wall outwards**: bottom to top for
//! [`layered_rectangle`], inner to outer radius for [`tube`], hollow to outer surface for
//! each wall of [`box_section`]. The wall's thickness is the sum of its layers' thicknesses.
//!
//! # Ply orientation
//!
//! Every layer has an outward unit normal `n` in the (x2, x3) plane and the in-plane tangent
//! `t = (n3, −n2)`, chosen so that `x1 × t = n`. The element's material axes are
//! [`ply_axes`]`(t, angle)`: the fibre turned from x1 towards `t` about `n`, the columns being
//! [fibre, in-plane transverse, normal]. Hence
//! - layered rectangle (normal +x3): `t = +x2`;
//! - tube at the polar angle φ (position `r (cos φ, sin φ)`): `n = (cos φ, sin φ)`,
//!   `t = (sin φ, −cos φ)` (clockwise around the section), evaluated at the element's centre
//!   angle; at the top (φ = 90°) `t = +x2`, the frame of the layered rectangle, and at the
//!   right (φ = 0) `t = −x3`;
//! - box: top wall `t = +x2`, right wall `t = −x3`, bottom wall `t = −x2`, left wall `t = +x3`
//!   (the tube's frames at φ = 90°, 0°, 270°, 180°).
//!
//! The generators are infallible: the model layer validates dimensions and counts before
//! calling them (positive radii, widths and layer thicknesses, counts ≥ 1; debug builds
//! assert this). Their meshes pass [`Mesh::validate`].

use super::material::ply_axes;
use super::mesh::{Element, Mesh};
use super::shape::ElementKind;
use nalgebra::Matrix3;
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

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

/// Material index and material axes of one cell of a block; `None` leaves the cell empty.
type Cell = Option<(usize, Matrix3<f64>)>;

/// Nodes closer than this fraction of the section's size are merged where blocks meet.
const WELD_TOLERANCE: f64 = 1e-9;

/// A structured block of elements on the tensor product of the parameter break points `u`
/// (ξ direction) and `v` (η direction), both increasing, mapped to the section plane by
/// `map(u, v) → (x2, x3)`; `cell(i, j)` gives the content of the cell between `u[i..=i+1]`
/// and `v[j..=j+1]`. Q8 mid-side nodes are mapped from the parameter mid-points, so they lie
/// on curved edges exactly. `map` must preserve orientation (counter-clockwise elements).
/// Triangles split each quadrilateral along its diagonal. Elements run along `u` first,
/// then `v`; unused nodes (around empty cells) are dropped.
fn mapped_block(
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

fn identity(x2: f64, x3: f64) -> [f64; 2] {
    [x2, x3]
}

const UP: [f64; 2] = [0.0, 1.0];
const DOWN: [f64; 2] = [0.0, -1.0];
const RIGHT: [f64; 2] = [1.0, 0.0];
const LEFT: [f64; 2] = [-1.0, 0.0];

/// The in-plane tangent `t = (n3, −n2)` of a layer with outward normal `n`, so that
/// `x1 × t = n` (module documentation).
fn tangent(normal: [f64; 2]) -> [f64; 2] {
    [normal[1], -normal[0]]
}

/// Material index and axes of an element in `layer` whose outward normal is `normal`.
fn layer_cell(layer: &Layer, normal: [f64; 2]) -> Cell {
    Some((layer.material, ply_axes(tangent(normal), layer.angle)))
}

/// Total thickness of a layup.
fn thickness(layers: &[Layer]) -> f64 {
    layers.iter().map(|l| l.thickness).sum()
}

/// Break points through a stack of layers laid from `start` up to `end` (`end − start` being
/// their total thickness; the last break is pinned to `end` against rounding), first layer at
/// `start`, and the layer of each cell between consecutive breaks.
fn stack<'a>(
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
fn chain(parts: &[&[f64]]) -> Vec<f64> {
    let mut out = parts[0].to_vec();
    for p in &parts[1..] {
        out.extend_from_slice(&p[1..]);
    }
    out
}

/// Places `b`'s nodes and elements after `a`'s (no node shared yet: see [`weld`]).
fn join(mut a: Mesh, b: Mesh) -> Mesh {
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
fn weld(mut mesh: Mesh, tolerance: f64) -> Mesh {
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

/// `n` equal intervals of [a, b] as break points (the end points exactly `a` and `b`).
pub fn breaks(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            let s = i as f64 / n as f64;
            (1.0 - s) * a + s * b
        })
        .collect()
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
/// bottom (−x3) to the top (+x3), centred on the origin. Layer normal +x3, tangent +x2.
pub fn layered_rectangle(width: f64, nx: usize, layers: &[Layer], kind: ElementKind) -> Mesh {
    let total = thickness(layers);
    let (x3, cells) = stack(-0.5 * total, 0.5 * total, layers);
    let x2 = breaks(-0.5 * width, 0.5 * width, nx);
    mapped_block(&x2, &x3, kind, identity, |_, j| layer_cell(cells[j], UP))
}

/// Polar coordinates (r, φ) → (x2, x3).
fn polar(r: f64, phi: f64) -> [f64; 2] {
    let (s, c) = phi.sin_cos();
    [r * c, r * s]
}

/// A circular tube of inner radius `inner_radius` (> 0) centred on the origin, its wall made
/// of `layers` from the inner surface outwards (outer radius = inner radius + total
/// thickness), with `layers[k].elements` elements through layer k and `circumferential`
/// elements around.
///
/// Element j (j = 0 … circumferential − 1) of each ring spans the polar angles
/// φ ∈ (2π/N)·[j − ½, j + ½]: element 0 is centred on +x2 (φ = 0), and with N a multiple
/// of 4 the mesh is symmetric about both axes. Elements run through the wall (inner layer
/// first) at one angle, then around counter-clockwise. Corner nodes lie on the exact radii;
/// Q8 mid-side nodes lie on the arcs (exact radius, mid-angle), so the Q8 boundary deviates
/// from the circle by only O((π/N)⁴ r). Q4 edges are chords (the section is the polygon,
/// area error O((π/N)²)). T3/T6 split each quadrilateral along a diagonal.
///
/// Orientation (module documentation): normal `n = (cos φ, sin φ)` outward, tangent
/// `t = (sin φ, −cos φ)`, axes = `ply_axes(t, layer.angle)` at the element's centre angle
/// φ = 2πj/N: at the top (φ = 90°) `t = +x2`, as for the top layer of
/// [`layered_rectangle`]; at the right (φ = 0) `t = −x3`.
pub fn tube(
    inner_radius: f64,
    layers: &[Layer],
    circumferential: usize,
    kind: ElementKind,
) -> Mesh {
    debug_assert!(inner_radius > 0.0 && circumferential >= 3);
    let outer = inner_radius + thickness(layers);
    let (r, cells) = stack(inner_radius, outer, layers);
    let pitch = 2.0 * PI / circumferential as f64;
    let phi = breaks(-0.5 * pitch, 2.0 * PI - 0.5 * pitch, circumferential);
    let ring = mapped_block(&r, &phi, kind, polar, |i, j| {
        layer_cell(cells[i], polar(1.0, pitch * j as f64))
    });
    // close the seam at φ = −π/N ≡ 2π − π/N
    weld(ring, WELD_TOLERANCE * outer)
}

/// A solid disk of `radius` centred on the origin, homogeneous (`material`, material axes
/// along the section axes), meshed with quadrilaterals only (T3/T6: each split in two):
///
/// - a square core `[−a, a]²` of n × n elements, n = ⌈circumferential / 4⌉ (the count around
///   is rounded up to a multiple of 4), and
/// - an O-grid ring of 4n elements around × `radial` elements across, from the core's
///   boundary to the circle: the point at the fraction s ∈ [0, 1] across, on the i-th of the
///   4n perimeter divisions, is `(1 − s)·S + s·C`, S being evenly spaced along the square's
///   sides and C evenly spaced in angle on the circle (the square's corners face the angles
///   ±45°, ±135°).
///
/// The core's half side a = r·n/(n + 2·radial), clamped to [0.3 r, 0.6 r], makes the core's
/// element size match the ring's radial size. The nodes on the boundary lie exactly on the
/// circle, Q8 mid-side nodes at the mid-angles (so the Q8 boundary is within O((π/N)⁴ r) of
/// the circle; Q4: the inscribed polygon).
pub fn solid_circle(
    radius: f64,
    circumferential: usize,
    radial: usize,
    kind: ElementKind,
    material: usize,
) -> Mesh {
    debug_assert!(radius > 0.0 && radial >= 1);
    let n = circumferential.div_ceil(4).max(1);
    let ratio = n as f64 / (n + 2 * radial) as f64;
    let a = radius * ratio.clamp(0.3, 0.6);
    let core = rectangle(2.0 * a, 2.0 * a, n, n, kind, material);
    let across = breaks(0.0, 1.0, radial);
    let around = breaks(0.0, 4.0, 4 * n);
    let ring = mapped_block(
        &across,
        &around,
        kind,
        |s, p| o_grid(a, radius, s, p),
        |_, _| Some((material, Matrix3::identity())),
    );
    weld(join(core, ring), WELD_TOLERANCE * radius)
}

/// The O-grid ring map of [`solid_circle`]: `s` ∈ [0, 1] from the square `[−a, a]²` to the
/// circle of `radius`, `p` ∈ [0, 4] counter-clockwise around, one unit per side, starting at
/// the square's corner (a, −a) and the circle's point at −45°.
fn o_grid(a: f64, radius: f64, s: f64, p: f64) -> [f64; 2] {
    const CORNERS: [[f64; 2]; 5] = [
        [1.0, -1.0],
        [1.0, 1.0],
        [-1.0, 1.0],
        [-1.0, -1.0],
        [1.0, -1.0],
    ];
    let side = (p.floor() as usize).min(3);
    let f = p - side as f64;
    let (c0, c1) = (CORNERS[side], CORNERS[side + 1]);
    let square = [
        a * ((1.0 - f) * c0[0] + f * c1[0]),
        a * ((1.0 - f) * c0[1] + f * c1[1]),
    ];
    let circle = polar(radius, -FRAC_PI_4 + FRAC_PI_2 * p);
    [
        (1.0 - s) * square[0] + s * circle[0],
        (1.0 - s) * square[1] + s * circle[1],
    ]
}

/// The walls of a thin-walled rectangular [`box_section`]. Each wall's layers are listed from
/// the hollow outwards; the wall's thickness is the sum of its layers' thicknesses.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxWalls {
    /// Top wall (+x3), layers from the hollow up to the outer surface.
    pub top: Vec<Layer>,
    /// Bottom wall (−x3), layers from the hollow down to the outer surface.
    pub bottom: Vec<Layer>,
    /// Left wall (−x2), layers from the hollow to the outer surface.
    pub left: Vec<Layer>,
    /// Right wall (+x2), layers from the hollow to the outer surface.
    pub right: Vec<Layer>,
    /// Elements along the top and bottom walls between the corners.
    pub along_width: usize,
    /// Elements along the left and right walls between the corners.
    pub along_height: usize,
}

/// A thin-walled rectangular box of outer `width` (x2) × `height` (x3) centred on the origin.
///
/// ```text
///  x3 ↑   ┌─────┬────────────────┬─────┐ +h/2
///         │  C  │      top       │  C  │
///         ├─────┼────────────────┼─────┤
///         │left │     hollow     │right│
///         ├─────┼────────────────┼─────┤
///         │  C  │     bottom     │  C  │
///         └─────┴────────────────┴─────┘ −h/2 → x2
///       −w/2                            +w/2
/// ```
///
/// The mesh is one structured grid with the hollow cut out, hence conforming: its x2 breaks
/// are the left wall's through-thickness divisions, `along_width` equal divisions and the
/// right wall's divisions; its x3 breaks likewise with the bottom wall, `along_height` and the
/// top wall. A corner block C is the tensor product of the vertical wall's through-thickness
/// divisions and the horizontal wall's, and belongs to the horizontal wall: its rows take the
/// material and orientation of the top (or bottom) wall's layers, so the horizontal walls run
/// the full width and the vertical walls fit between them.
///
/// Orientation (module documentation): outward wall normals ±x3, ±x2, tangents
/// `t = (n3, −n2)`: top `+x2`, right `−x3`, bottom `−x2`, left `+x3`, axes =
/// `ply_axes(t, layer.angle)`. The top wall is thus laid out like [`layered_rectangle`].
/// Elements run along x2 first, then x3, from the outer bottom-left corner.
pub fn box_section(width: f64, height: f64, walls: &BoxWalls, kind: ElementKind) -> Mesh {
    let (w, h) = (0.5 * width, 0.5 * height);
    let left = stack(-w, -w + thickness(&walls.left), walls.left.iter().rev());
    let right = stack(w - thickness(&walls.right), w, &walls.right);
    let bottom = stack(-h, -h + thickness(&walls.bottom), walls.bottom.iter().rev());
    let top = stack(h - thickness(&walls.top), h, &walls.top);
    let span = |a: &[f64], b: &[f64], n| breaks(a[a.len() - 1], b[0], n);
    let x2 = chain(&[
        &left.0,
        &span(&left.0, &right.0, walls.along_width),
        &right.0,
    ]);
    let x3 = chain(&[
        &bottom.0,
        &span(&bottom.0, &top.0, walls.along_height),
        &top.0,
    ]);
    // first column of the right wall, first row of the top wall
    let right_from = left.1.len() + walls.along_width;
    let top_from = bottom.1.len() + walls.along_height;
    mapped_block(&x2, &x3, kind, identity, |i, j| {
        if j < bottom.1.len() {
            layer_cell(bottom.1[j], DOWN)
        } else if j >= top_from {
            layer_cell(top.1[j - top_from], UP)
        } else if i < left.1.len() {
            layer_cell(left.1[i], LEFT)
        } else if i >= right_from {
            layer_cell(right.1[i - right_from], RIGHT)
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    const KINDS: [ElementKind; 4] = [
        ElementKind::Q4,
        ElementKind::Q8,
        ElementKind::T3,
        ElementKind::T6,
    ];

    fn ply(material: usize, thickness: f64, elements: usize, angle: f64) -> Layer {
        Layer {
            material,
            thickness,
            elements,
            angle,
        }
    }

    /// ∫ f dA over the mesh with the elements' own quadrature.
    fn integral(m: &Mesh, f: impl Fn([f64; 2]) -> f64) -> f64 {
        m.elements
            .iter()
            .map(|el| {
                let xy = m.element_coords(el);
                el.kind
                    .quadrature()
                    .iter()
                    .map(|&(xi, eta, w)| {
                        let p = el.kind.map(&xy, xi, eta);
                        w * p.det * f(p.x)
                    })
                    .sum::<f64>()
            })
            .sum()
    }

    /// Image of the reference element's centroid.
    fn centre(m: &Mesh, el: &Element) -> [f64; 2] {
        let c = if el.kind.corner_count() == 4 {
            0.0
        } else {
            1.0 / 3.0
        };
        el.kind.map(&m.element_coords(el), c, c).x
    }

    /// Corner-to-corner edges used by exactly one element (the boundary of a conforming mesh),
    /// as pairs of node coordinates.
    fn free_edges(m: &Mesh) -> Vec<[[f64; 2]; 2]> {
        let mut count: HashMap<(usize, usize), usize> = HashMap::new();
        for el in &m.elements {
            let k = el.kind.corner_count();
            for i in 0..k {
                let (a, b) = (el.nodes[i], el.nodes[(i + 1) % k]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        count
            .into_iter()
            .filter(|&(_, c)| c == 1)
            .map(|((a, b), _)| [m.nodes[a], m.nodes[b]])
            .collect()
    }

    fn length(edges: &[[[f64; 2]; 2]]) -> f64 {
        edges
            .iter()
            .map(|[p, q]| (p[0] - q[0]).hypot(p[1] - q[1]))
            .sum()
    }

    fn relative_error(value: f64, exact: f64) -> f64 {
        (value / exact - 1.0).abs()
    }

    #[test]
    fn generated_meshes_are_valid_with_exact_area() {
        for kind in KINDS {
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
        let layers = [ply(0, 0.5, 2, 0.0), ply(1, 1.5, 3, 0.3)];
        let m = layered_rectangle(1.0, 2, &layers, ElementKind::Q8);
        m.validate(2).unwrap();
        assert!((m.area() - 2.0).abs() < 1e-12);
        let bottom = &m.elements[0];
        assert_eq!(bottom.material, 0);
        assert!(m.nodes[bottom.nodes[0]][1] + 1.0 < 1e-12);
        let top = m.elements.last().unwrap();
        assert_eq!(top.material, 1);
        assert!((top.axes - ply_axes([1.0, 0.0], 0.3)).norm() < 1e-15);
    }

    const RI: f64 = 0.1;

    fn tube_layers() -> [Layer; 2] {
        [ply(0, 0.01, 2, 0.0), ply(1, 0.02, 3, 0.4)]
    }

    #[test]
    fn tube_is_valid_and_closed() {
        for kind in KINDS {
            let m = tube(RI, &tube_layers(), 24, kind);
            m.validate(2).unwrap();
            // the seam is welded: the only free edges are the chords of the two circles
            let free = free_edges(&m);
            assert_eq!(free.len(), 2 * 24, "{kind:?}");
            for [p, _] in free {
                let r = p[0].hypot(p[1]);
                assert!((r - RI).abs() < 1e-14 || (r - RI - 0.03).abs() < 1e-14);
            }
        }
        // Q8: (2·5 + 1) node rings of 2·24, less the 5·24 element centres
        let q8 = tube(RI, &tube_layers(), 24, ElementKind::Q8);
        assert_eq!(q8.nodes.len(), 11 * 48 - 5 * 24);
        // corner and mid-side nodes on the exact radii of the (doubled) through-wall lattice
        let radii: Vec<f64> = breaks(RI, RI + 0.01, 4)
            .into_iter()
            .chain(breaks(RI + 0.01, RI + 0.03, 6))
            .collect();
        assert!(q8.nodes.iter().all(|p| {
            let r = p[0].hypot(p[1]);
            radii.iter().any(|&b| (r - b).abs() < 1e-15)
        }));
    }

    #[test]
    fn tube_area_and_second_moment_converge() {
        let ro = RI + 0.03;
        let area = PI * (ro * ro - RI * RI);
        let inertia = 0.25 * PI * (ro.powi(4) - RI.powi(4));
        let errors = |kind, n| {
            let m = tube(RI, &tube_layers(), n, kind);
            let i = integral(&m, |x| x[1] * x[1]);
            (relative_error(m.area(), area), relative_error(i, inertia))
        };
        // Q8: the parabola through three points of an arc of half-angle α = π/N lies inside it
        // by r α⁴ η²(1 − η²)/8, hence an area error of α⁴/30 (3.1e-6 at N = 32), 4th order
        let (a32, i32) = errors(ElementKind::Q8, 32);
        let (a64, i64) = errors(ElementKind::Q8, 64);
        assert!(
            relative_error(a32, (PI / 32.0).powi(4) / 30.0) < 0.01,
            "{a32:e}"
        );
        assert!(
            a32 < 4e-6 && a64 < 2.5e-7 && i32 < 1e-5,
            "{a32:e} {a64:e} {i32:e}"
        );
        assert!((a32 / a64 - 16.0).abs() < 0.2 && (i32 / i64 - 16.0).abs() < 0.2);
        // Q4: inscribed polygons, 2nd order
        let (a32, i32) = errors(ElementKind::Q4, 32);
        let (a64, i64) = errors(ElementKind::Q4, 64);
        assert!((a32 / a64 - 4.0).abs() < 0.05, "{}", a32 / a64);
        assert!((i32 / i64 - 4.0).abs() < 0.05, "{}", i32 / i64);
    }

    #[test]
    fn tube_layers_and_orientation_follow_the_convention() {
        let layers = tube_layers();
        let (n, through) = (24, 5);
        let m = tube(RI, &layers, n, ElementKind::Q8);
        assert_eq!(m.elements.len(), n * through);
        for el in &m.elements {
            let c = centre(&m, el);
            let (r, phi) = (c[0].hypot(c[1]), c[1].atan2(c[0]));
            let layer = if r < RI + 0.01 {
                &layers[0]
            } else {
                &layers[1]
            };
            assert_eq!(el.material, layer.material);
            let t = [phi.sin(), -phi.cos()];
            assert!((el.axes - ply_axes(t, layer.angle)).norm() < 1e-12);
            // the layer normal is the outward radial direction
            let normal = Vector3::new(0.0, phi.cos(), phi.sin());
            assert!((el.axes.column(2) - normal).norm() < 1e-12);
        }
        // element 0: inner layer (angle 0) centred at φ = 0, t = (sin 0, −cos 0) = −x3
        let e0 = &m.elements[0];
        assert!((e0.axes.column(1) - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
        assert!((e0.axes.column(2) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        // at the top (φ = 90°) each layer has the frame of the layered rectangle's
        let rect = layered_rectangle(1.0, 1, &layers, ElementKind::Q8);
        for (k, flat) in rect.elements.iter().enumerate() {
            let top = &m.elements[n / 4 * through + k];
            assert_eq!(top.material, flat.material);
            assert!((top.axes - flat.axes).norm() < 1e-15);
        }
    }

    const W: f64 = 0.3;
    const H: f64 = 0.2;

    /// Walls of different thicknesses and layer counts; hollow x2 ∈ [−0.143, 0.142],
    /// x3 ∈ [−0.088, 0.09].
    fn walls() -> BoxWalls {
        BoxWalls {
            top: vec![ply(0, 0.004, 1, 0.2), ply(1, 0.006, 2, -0.3)],
            bottom: vec![ply(2, 0.012, 3, 0.5)],
            left: vec![ply(3, 0.002, 1, 0.0), ply(4, 0.005, 2, 0.7)],
            right: vec![ply(5, 0.008, 2, -0.1)],
            along_width: 6,
            along_height: 4,
        }
    }

    const HOLLOW: [[f64; 2]; 2] = [[-0.143, 0.142], [-0.088, 0.09]];

    #[test]
    fn box_is_valid_and_conforming() {
        let [[x0, x1], [y0, y1]] = HOLLOW;
        for kind in KINDS {
            let m = box_section(W, H, &walls(), kind);
            m.validate(6).unwrap();
            // no hanging nodes: the free edges are exactly the two rectangles' sides,
            // 2·(3 + 6 + 2) + 2·(3 + 4 + 3) outside and 2·6 + 2·4 inside
            let free = free_edges(&m);
            assert_eq!(free.len(), 62, "{kind:?}");
            let perimeters = 2.0 * (W + H) + 2.0 * (x1 - x0 + y1 - y0);
            assert!(relative_error(length(&free), perimeters) < 1e-14);
        }
    }

    #[test]
    fn box_area_and_second_moments_are_exact() {
        let [[x0, x1], [y0, y1]] = HOLLOW;
        let cube = |a: f64, b: f64| (b.powi(3) - a.powi(3)) / 3.0;
        for kind in KINDS {
            let m = box_section(W, H, &walls(), kind);
            let area = W * H - (x1 - x0) * (y1 - y0);
            assert!(relative_error(m.area(), area) < 1e-12, "{kind:?}");
            let i22 = W * H.powi(3) / 12.0 - (x1 - x0) * cube(y0, y1);
            let i33 = H * W.powi(3) / 12.0 - (y1 - y0) * cube(x0, x1);
            assert!(relative_error(integral(&m, |x| x[1] * x[1]), i22) < 1e-12);
            assert!(relative_error(integral(&m, |x| x[0] * x[0]), i33) < 1e-12);
        }
        // centred hollow: ∫x3² dA = (b h³ − bᵢ hᵢ³)/12
        let wall = vec![ply(0, 0.01, 2, 0.0)];
        let even = BoxWalls {
            top: wall.clone(),
            bottom: wall.clone(),
            left: vec![ply(0, 0.005, 1, 0.0)],
            right: vec![ply(0, 0.005, 1, 0.0)],
            along_width: 5,
            along_height: 3,
        };
        let m = box_section(W, H, &even, ElementKind::Q8);
        let (bi, hi) = (W - 0.01, H - 0.02);
        let i22 = (W * H.powi(3) - bi * hi.powi(3)) / 12.0;
        assert!(relative_error(integral(&m, |x| x[1] * x[1]), i22) < 1e-12);
    }

    /// The layer of a wall `depth` away from the hollow (layers listed from the hollow out).
    fn layer_at(layers: &[Layer], depth: f64) -> &Layer {
        let mut z = 0.0;
        layers
            .iter()
            .find(|l| {
                z += l.thickness;
                depth < z
            })
            .unwrap()
    }

    #[test]
    fn box_walls_take_their_layers_outwards_and_corners_from_top_and_bottom() {
        let [[x0, x1], [y0, y1]] = HOLLOW;
        let w = walls();
        let m = box_section(W, H, &w, ElementKind::Q8);
        for el in &m.elements {
            let [c2, c3] = centre(&m, el);
            // corners (|x2| beyond the hollow too) belong to the top and bottom walls
            let (layer, t) = if c3 > y1 {
                (layer_at(&w.top, c3 - y1), [1.0, 0.0])
            } else if c3 < y0 {
                (layer_at(&w.bottom, y0 - c3), [-1.0, 0.0])
            } else if c2 < x0 {
                (layer_at(&w.left, x0 - c2), [0.0, 1.0])
            } else {
                assert!(c2 > x1, "element in the hollow at {c2}, {c3}");
                (layer_at(&w.right, c2 - x1), [0.0, -1.0])
            };
            assert_eq!(el.material, layer.material, "at {c2}, {c3}");
            assert!((el.axes - ply_axes(t, layer.angle)).norm() < 1e-15);
        }
        // the outer bottom-left corner element is the bottom wall's (material 2), the outer
        // top-right one the top wall's outer layer (material 1)
        assert_eq!(m.elements[0].material, 2);
        assert_eq!(m.elements.last().unwrap().material, 1);
    }

    #[test]
    fn solid_circle_is_valid_and_bounded_by_the_circle() {
        let r = 0.5;
        for kind in KINDS {
            for (around, radial) in [(4, 1), (30, 2), (32, 4), (64, 3), (16, 12)] {
                let m = solid_circle(r, around, radial, kind, 0);
                if let Err(e) = m.validate(1) {
                    panic!("{kind:?} {around} {radial}: {e}");
                }
                let free = free_edges(&m);
                assert_eq!(free.len(), 4 * around.div_ceil(4), "{kind:?} {around}");
                for p in free.iter().flatten() {
                    assert!((p[0].hypot(p[1]) - r).abs() < 1e-15);
                }
            }
        }
    }

    #[test]
    fn solid_circle_area_and_second_moment_converge() {
        let r = 0.5;
        let (area, inertia) = (PI * r * r, 0.25 * PI * r.powi(4));
        let errors = |kind, around| {
            let m = solid_circle(r, around, 4, kind, 0);
            let i = integral(&m, |x| x[1] * x[1]);
            (relative_error(m.area(), area), relative_error(i, inertia))
        };
        // Q8: outer mid-side nodes on the circle, α⁴/30 as for the tube
        let (a, i) = errors(ElementKind::Q8, 32);
        assert!(a < 4e-6 && i < 1e-5, "{a:e} {i:e}");
        let (a64, _) = errors(ElementKind::Q8, 64);
        assert!((a / a64 - 16.0).abs() < 0.2);
        // Q4: inscribed polygon, 2nd order
        let (a32, i32) = errors(ElementKind::Q4, 32);
        let (a64, i64) = errors(ElementKind::Q4, 64);
        assert!((a32 / a64 - 4.0).abs() < 0.05 && (i32 / i64 - 4.0).abs() < 0.05);
    }
}
