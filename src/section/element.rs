//! The element contributions to E, Dhε and Dlε (module [`super::vam`]) as shape-function
//! integrals times constant material blocks: D is constant within an element, so the
//! integrals over the element reduce to a few scalar integrals of the shape functions.
//!
//! For node k, Γh S_k = ∂2N_k P2 + ∂3N_k P3, where P_d (6×3) puts (w1, w2, w3) into the
//! strain rows r2 = (1, 3, 4) = (2ε12, ε22, 2ε23) for ∂2 and r3 = (2, 4, 5) =
//! (2ε13, 2ε23, ε33) for ∂3 ([`super::operators::gamma_h`]). The 3×3 node blocks of
//! E = ∫(ΓhS)ᵀD(ΓhS) are therefore
//!
//! `E_kl = Σ_{d,e ∈ {2,3}} G^{de}_kl D_de` with `G^{de}_kl = ∫∂dN_k ∂eN_l` and
//! `(D_de)_ij = D[r_d(i)][r_e(j)]`.
//!
//! Γε is affine in (x2, x3) and zero below row 3 ([`super::operators::gamma_eps`]), so
//! ∫f Γε = Γε(∫f, ∫f x2, ∫f x3), Γε evaluated on the moments of f; with
//! `(C_d)_ij = D[r_d(i)][j]`, j < 3, and `D00 = D[0..3][0..3]`, the node rows of
//! Dhε = ∫(ΓhS)ᵀDΓε and Dlε = ∫(ΓlS)ᵀDΓε are
//!
//! - `(Dhε)_k = Σ_d C_d Γε(∫∂dN_k, ∫∂dN_k x2, ∫∂dN_k x3)`,
//! - `(Dlε)_k = D00 Γε(∫N_k, ∫N_k x2, ∫N_k x3)`.
//!
//! A quadrature point thus adds 3n² + 9n scalars (n nodes) instead of the 3n(3n + 1)/2
//! entries of the element's E and the 12n of its Dhε; the sums are the same up to their
//! order (test `stiffness_and_mass_match_the_recorded_element_by_point_values`).

use super::operators::gamma_eps_affine;
use super::shape::{MappedPoint, MAX_NODES};
use nalgebra::Matrix6;

/// The strain rows that ∂2 (index 0) and ∂3 (index 1) of (w1, w2, w3) excite.
const ROWS: [[usize; 3]; 2] = [[1, 3, 4], [2, 4, 5]];

/// The constant blocks of an element's D that the integrals multiply.
pub struct MaterialBlocks {
    /// D_de for (d, e) = (2, 2), (2, 3), (3, 2), (3, 3).
    d: [[[f64; 3]; 3]; 4],
    /// C_d for d = 2, 3.
    c: [[[f64; 3]; 3]; 2],
    /// D00.
    d00: [[f64; 3]; 3],
}

impl MaterialBlocks {
    /// The blocks of the 6×6 stiffness D (internal strain order).
    pub fn new(d: &Matrix6<f64>) -> Self {
        let block = |rows: [usize; 3], cols: [usize; 3]| {
            let mut b = [[0.0; 3]; 3];
            for (i, &r) in rows.iter().enumerate() {
                for (j, &c) in cols.iter().enumerate() {
                    b[i][j] = d[(r, c)];
                }
            }
            b
        };
        let [r2, r3] = ROWS;
        MaterialBlocks {
            d: [block(r2, r2), block(r2, r3), block(r3, r2), block(r3, r3)],
            c: [block(r2, [0, 1, 2]), block(r3, [0, 1, 2])],
            d00: block([0, 1, 2], [0, 1, 2]),
        }
    }
}

/// The shape-function integrals of one element, summed over its quadrature points.
pub struct ShapeIntegrals {
    nodes: usize,
    /// G^{22}, G^{23}, G^{33}.
    g: [[[f64; MAX_NODES]; MAX_NODES]; 3],
    /// ∫∂dN_k (1, x2, x3) for d = 2, 3.
    dn_moments: [[[f64; 3]; 2]; MAX_NODES],
    /// ∫N_k (1, x2, x3).
    n_moments: [[f64; 3]; MAX_NODES],
}

impl ShapeIntegrals {
    /// Zero integrals for an element of `nodes` nodes.
    pub fn new(nodes: usize) -> Self {
        ShapeIntegrals {
            nodes,
            g: [[[0.0; MAX_NODES]; MAX_NODES]; 3],
            dn_moments: [[[0.0; 3]; 2]; MAX_NODES],
            n_moments: [[0.0; 3]; MAX_NODES],
        }
    }

    /// Adds the quadrature point `p` with weight `w` (rule weight × Jacobian determinant).
    /// The shape functions past the element's nodes are zero in `p`, so the inner loops run
    /// over all `MAX_NODES` (and vectorize).
    #[inline(always)]
    pub fn add(&mut self, p: &MappedPoint, w: f64) {
        let d2: [f64; MAX_NODES] = std::array::from_fn(|k| p.dn[k][0]);
        let d3: [f64; MAX_NODES] = std::array::from_fn(|k| p.dn[k][1]);
        let phi = [1.0, p.x[0], p.x[1]];
        for k in 0..self.nodes {
            let (w2, w3) = (w * d2[k], w * d3[k]);
            for l in 0..MAX_NODES {
                self.g[0][k][l] += w2 * d2[l];
                self.g[1][k][l] += w2 * d3[l];
                self.g[2][k][l] += w3 * d3[l];
            }
            let wn = w * p.n[k];
            for (m, &f) in phi.iter().enumerate() {
                self.dn_moments[k][0][m] += w2 * f;
                self.dn_moments[k][1][m] += w3 * f;
                self.n_moments[k][m] += wn * f;
            }
        }
    }

    /// ∫N_k (1, x2, x3) of element node k.
    pub fn n_moments(&self, k: usize) -> [f64; 3] {
        self.n_moments[k]
    }

    /// The block E_kl (rows: the dofs of element node k, columns: those of node l).
    #[inline(always)]
    pub fn energy_block(&self, m: &MaterialBlocks, k: usize, l: usize) -> [[f64; 3]; 3] {
        let g = [
            self.g[0][k][l],
            self.g[1][k][l],
            self.g[1][l][k], // G^{32}_kl = G^{23}_lk
            self.g[2][k][l],
        ];
        let mut e = [[0.0; 3]; 3];
        for (i, row) in e.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = g[0] * m.d[0][i][j]
                    + g[1] * m.d[1][i][j]
                    + g[2] * m.d[2][i][j]
                    + g[3] * m.d[3][i][j];
            }
        }
        e
    }

    /// The rows (Dhε)_k of element node k (3×4).
    #[inline(always)]
    pub fn d_h_eps(&self, m: &MaterialBlocks, k: usize) -> [[f64; 4]; 3] {
        let mut out = [[0.0; 4]; 3];
        for (c, moments) in m.c.iter().zip(&self.dn_moments[k]) {
            add_product(&mut out, c, &gamma_eps_affine(*moments));
        }
        out
    }

    /// The rows (Dlε)_k of element node k (3×4).
    #[inline(always)]
    pub fn d_l_eps(&self, m: &MaterialBlocks, k: usize) -> [[f64; 4]; 3] {
        let mut out = [[0.0; 4]; 3];
        add_product(&mut out, &m.d00, &gamma_eps_affine(self.n_moments[k]));
        out
    }
}

/// out += a b for a 3×3 `a` and a 3×4 `b`.
fn add_product(out: &mut [[f64; 4]; 3], a: &[[f64; 3]; 3], b: &[[f64; 4]; 3]) {
    for (o, ar) in out.iter_mut().zip(a) {
        for (j, v) in o.iter_mut().enumerate() {
            *v += ar[0] * b[0][j] + ar[1] * b[1][j] + ar[2] * b[2][j];
        }
    }
}
