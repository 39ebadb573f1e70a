//! Isoparametric shape functions and quadrature rules of the section elements.
//!
//! Node orderings follow Gmsh (and most FE codes):
//! - Q4: corners counter-clockwise, (ξ, η) = (−1,−1), (1,−1), (1,1), (−1,1);
//! - Q8: the Q4 corners, then the mid-side nodes of edges 0–1, 1–2, 2–3, 3–0 (serendipity);
//! - T3: (0,0), (1,0), (0,1) in area coordinates (ξ, η);
//! - T6: the T3 corners, then mid-sides of edges 0–1, 1–2, 2–0.

/// The element families of the section mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementKind {
    /// 4-node bilinear quadrilateral.
    Q4,
    /// 8-node serendipity quadrilateral.
    Q8,
    /// 3-node linear triangle.
    T3,
    /// 6-node quadratic triangle.
    T6,
}

/// Maximum number of nodes of any element kind.
pub const MAX_NODES: usize = 8;

impl ElementKind {
    /// Number of nodes.
    pub fn node_count(self) -> usize {
        match self {
            ElementKind::Q4 => 4,
            ElementKind::Q8 => 8,
            ElementKind::T3 => 3,
            ElementKind::T6 => 6,
        }
    }

    /// Number of corner nodes (the first ones in the ordering).
    pub fn corner_count(self) -> usize {
        match self {
            ElementKind::Q4 | ElementKind::Q8 => 4,
            ElementKind::T3 | ElementKind::T6 => 3,
        }
    }

    /// Whether mid-side nodes are present (quadratic geometry and field).
    pub fn is_quadratic(self) -> bool {
        matches!(self, ElementKind::Q8 | ElementKind::T6)
    }

    /// Name as written in model files and messages.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Q4 => "Q4",
            ElementKind::Q8 => "Q8",
            ElementKind::T3 => "T3",
            ElementKind::T6 => "T6",
        }
    }

    /// The quadratic kind of the same family (Q4 → Q8, T3 → T6).
    pub fn quadratic(self) -> ElementKind {
        match self {
            ElementKind::Q4 | ElementKind::Q8 => ElementKind::Q8,
            ElementKind::T3 | ElementKind::T6 => ElementKind::T6,
        }
    }

    /// Reference coordinates of the nodes.
    pub fn reference_nodes(self) -> &'static [[f64; 2]] {
        match self {
            ElementKind::Q4 => &[[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]],
            ElementKind::Q8 => &[
                [-1.0, -1.0],
                [1.0, -1.0],
                [1.0, 1.0],
                [-1.0, 1.0],
                [0.0, -1.0],
                [1.0, 0.0],
                [0.0, 1.0],
                [-1.0, 0.0],
            ],
            ElementKind::T3 => &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
            ElementKind::T6 => &[
                [0.0, 0.0],
                [1.0, 0.0],
                [0.0, 1.0],
                [0.5, 0.0],
                [0.5, 0.5],
                [0.0, 0.5],
            ],
        }
    }

    /// Shape functions `n[i]` and their reference derivatives `d[i] = [∂N/∂ξ, ∂N/∂η]` at (ξ, η).
    /// Entries past `node_count()` are zero.
    #[inline(always)]
    pub fn eval(self, xi: f64, eta: f64) -> ([f64; MAX_NODES], [[f64; 2]; MAX_NODES]) {
        let mut n = [0.0; MAX_NODES];
        let mut d = [[0.0; 2]; MAX_NODES];
        match self {
            ElementKind::Q4 => {
                for (i, &[xa, ya]) in self.reference_nodes().iter().enumerate() {
                    n[i] = 0.25 * (1.0 + xa * xi) * (1.0 + ya * eta);
                    d[i] = [0.25 * xa * (1.0 + ya * eta), 0.25 * ya * (1.0 + xa * xi)];
                }
            }
            ElementKind::Q8 => {
                for (i, &[xa, ya]) in self.reference_nodes().iter().enumerate() {
                    if i < 4 {
                        // N = ¼(1+ξaξ)(1+ηaη)(ξaξ+ηaη−1)
                        let (p, q) = (1.0 + xa * xi, 1.0 + ya * eta);
                        let s = xa * xi + ya * eta - 1.0;
                        n[i] = 0.25 * p * q * s;
                        d[i] = [0.25 * xa * q * (s + p), 0.25 * ya * p * (s + q)];
                    } else if xa == 0.0 {
                        // N = ½(1−ξ²)(1+ηaη)
                        n[i] = 0.5 * (1.0 - xi * xi) * (1.0 + ya * eta);
                        d[i] = [-xi * (1.0 + ya * eta), 0.5 * ya * (1.0 - xi * xi)];
                    } else {
                        // N = ½(1+ξaξ)(1−η²)
                        n[i] = 0.5 * (1.0 + xa * xi) * (1.0 - eta * eta);
                        d[i] = [0.5 * xa * (1.0 - eta * eta), -eta * (1.0 + xa * xi)];
                    }
                }
            }
            ElementKind::T3 => {
                n[0] = 1.0 - xi - eta;
                n[1] = xi;
                n[2] = eta;
                d[0] = [-1.0, -1.0];
                d[1] = [1.0, 0.0];
                d[2] = [0.0, 1.0];
            }
            ElementKind::T6 => {
                let l = [1.0 - xi - eta, xi, eta];
                let dl = [[-1.0, -1.0], [1.0, 0.0], [0.0, 1.0]];
                for i in 0..3 {
                    n[i] = l[i] * (2.0 * l[i] - 1.0);
                    let f = 4.0 * l[i] - 1.0;
                    d[i] = [f * dl[i][0], f * dl[i][1]];
                }
                for (k, (a, b)) in [(0, 1), (1, 2), (2, 0)].into_iter().enumerate() {
                    n[3 + k] = 4.0 * l[a] * l[b];
                    d[3 + k] = [
                        4.0 * (dl[a][0] * l[b] + l[a] * dl[b][0]),
                        4.0 * (dl[a][1] * l[b] + l[a] * dl[b][1]),
                    ];
                }
            }
        }
        (n, d)
    }

    /// The default (full) quadrature rule: 2×2 Gauss for Q4, 3×3 for Q8, 3 points for T3
    /// (exact for quadratics, as the energy of a T3 with a linear field needs only 1,
    /// but the mass and offset integrals need 2nd order), 6 points for T6 (exact for degree 4).
    /// Each point is (ξ, η, weight).
    pub fn quadrature(self) -> &'static [(f64, f64, f64)] {
        match self {
            ElementKind::Q4 => &GAUSS_2X2,
            ElementKind::Q8 => &GAUSS_3X3,
            ElementKind::T3 => &TRI_3,
            ElementKind::T6 => &TRI_6,
        }
    }
}

/// An element's shape functions mapped to physical coordinates at one reference point.
#[derive(Clone, Copy, Debug)]
pub struct MappedPoint {
    /// Shape function values.
    pub n: [f64; MAX_NODES],
    /// Physical derivatives `[∂N/∂x2, ∂N/∂x3]`.
    pub dn: [[f64; 2]; MAX_NODES],
    /// Jacobian determinant of (ξ, η) → (x2, x3).
    pub det: f64,
    /// Physical position (x2, x3).
    pub x: [f64; 2],
}

impl ElementKind {
    /// Maps the reference point (ξ, η) of an element with node coordinates `xy`.
    /// With a non-positive determinant the derivatives are not meaningful (the mesh check
    /// rejects such elements before any analysis).
    #[inline(always)]
    pub fn map(self, xy: &[[f64; 2]], xi: f64, eta: f64) -> MappedPoint {
        let (n, d) = self.eval(xi, eta);
        let (mut j11, mut j12, mut j21, mut j22) = (0.0, 0.0, 0.0, 0.0);
        let mut x = [0.0; 2];
        for (k, p) in xy.iter().enumerate() {
            j11 += d[k][0] * p[0];
            j12 += d[k][0] * p[1];
            j21 += d[k][1] * p[0];
            j22 += d[k][1] * p[1];
            x[0] += n[k] * p[0];
            x[1] += n[k] * p[1];
        }
        let det = j11 * j22 - j12 * j21;
        let inv = if det != 0.0 { 1.0 / det } else { 0.0 };
        let mut dn = [[0.0; 2]; MAX_NODES];
        for k in 0..xy.len() {
            // [∂/∂x2, ∂/∂x3] = J⁻¹ [∂/∂ξ, ∂/∂η], J = [[∂x2/∂ξ, ∂x3/∂ξ], [∂x2/∂η, ∂x3/∂η]]
            dn[k] = [
                inv * (j22 * d[k][0] - j12 * d[k][1]),
                inv * (-j21 * d[k][0] + j11 * d[k][1]),
            ];
        }
        MappedPoint { n, dn, det, x }
    }
}

const G2: f64 = 0.577_350_269_189_625_8; // 1/√3
static GAUSS_2X2: [(f64, f64, f64); 4] = [
    (-G2, -G2, 1.0),
    (G2, -G2, 1.0),
    (G2, G2, 1.0),
    (-G2, G2, 1.0),
];

const G3: f64 = 0.774_596_669_241_483_4; // √(3/5)
const W3A: f64 = 5.0 / 9.0;
const W3B: f64 = 8.0 / 9.0;
static GAUSS_3X3: [(f64, f64, f64); 9] = [
    (-G3, -G3, W3A * W3A),
    (0.0, -G3, W3B * W3A),
    (G3, -G3, W3A * W3A),
    (-G3, 0.0, W3A * W3B),
    (0.0, 0.0, W3B * W3B),
    (G3, 0.0, W3A * W3B),
    (-G3, G3, W3A * W3A),
    (0.0, G3, W3B * W3A),
    (G3, G3, W3A * W3A),
];

/// Interior 3-point rule (degree 2), weights sum to ½.
static TRI_3: [(f64, f64, f64); 3] = [
    (1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0),
    (2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0),
    (1.0 / 6.0, 2.0 / 3.0, 1.0 / 6.0),
];

/// Dunavant 6-point rule (degree 4), weights sum to ½.
const TA: f64 = 0.445_948_490_915_965;
const TB: f64 = 0.091_576_213_509_771;
const TWA: f64 = 0.223_381_589_678_011 / 2.0;
const TWB: f64 = 0.109_951_743_655_322 / 2.0;
static TRI_6: [(f64, f64, f64); 6] = [
    (TA, TA, TWA),
    (1.0 - 2.0 * TA, TA, TWA),
    (TA, 1.0 - 2.0 * TA, TWA),
    (TB, TB, TWB),
    (1.0 - 2.0 * TB, TB, TWB),
    (TB, 1.0 - 2.0 * TB, TWB),
];

#[cfg(test)]
mod tests {
    use super::*;

    const KINDS: [ElementKind; 4] = [
        ElementKind::Q4,
        ElementKind::Q8,
        ElementKind::T3,
        ElementKind::T6,
    ];

    #[test]
    fn kronecker_delta_at_nodes() {
        for kind in KINDS {
            for (a, &[x, y]) in kind.reference_nodes().iter().enumerate() {
                let (n, _) = kind.eval(x, y);
                for (b, &v) in n.iter().enumerate().take(kind.node_count()) {
                    let expect = if a == b { 1.0 } else { 0.0 };
                    assert!((v - expect).abs() < 1e-14, "{kind:?} N{b}({a})");
                }
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        for kind in KINDS {
            let (x, y) = (0.21, 0.13);
            let (_, d) = kind.eval(x, y);
            let (np, _) = kind.eval(x + h, y);
            let (nm, _) = kind.eval(x - h, y);
            let (nq, _) = kind.eval(x, y + h);
            let (nr, _) = kind.eval(x, y - h);
            for i in 0..kind.node_count() {
                assert!((d[i][0] - (np[i] - nm[i]) / (2.0 * h)).abs() < 1e-8);
                assert!((d[i][1] - (nq[i] - nr[i]) / (2.0 * h)).abs() < 1e-8);
            }
        }
    }

    #[test]
    fn quadrature_integrates_polynomials() {
        // ∫ξ²η² over the square = 4/9; ∫ξ²η over the unit triangle = 1/60.
        for kind in [ElementKind::Q4, ElementKind::Q8] {
            let s: f64 = kind
                .quadrature()
                .iter()
                .map(|&(x, y, w)| w * x * x * y * y)
                .sum();
            assert!((s - 4.0 / 9.0).abs() < 1e-14);
        }
        let s: f64 = TRI_6.iter().map(|&(x, y, w)| w * x * x * y).sum();
        assert!((s - 1.0 / 60.0).abs() < 1e-12);
        let s: f64 = TRI_3.iter().map(|&(x, y, w)| w * x * y).sum();
        assert!((s - 1.0 / 24.0).abs() < 1e-14);
    }
}
