//! The strain operators of the section problem at one quadrature point (Wang 2015 eq. 16–18,
//! prismatic and untwisted: κ0 = 0, √g = 1), in the internal 3D strain order
//! `[ε11, 2ε12, 2ε13, ε22, 2ε23, ε33]`:
//!
//! ε = Γh w + Γε ε̄ + Γl w′, with the classical 1D strains ε̄ = [γ11, κ1, κ2, κ3] and
//! - Γh w = [0, w1,2, w1,3, w2,2, w2,3 + w3,2, w3,3]  (in-plane derivatives of the warping),
//! - Γε ε̄ = [γ11 + x3 κ2 − x2 κ3, −x3 κ1, x2 κ1, 0, 0, 0],
//! - Γl w′ = [w1′, w2′, w3′, 0, 0, 0]  (derivatives along the beam).
//!
//! With the warping interpolated as w = S V (3 unknowns a node), the element's columns are
//! ordered node by node: (w1, w2, w3) of node 0, then of node 1, … Each column of Γh S has
//! exactly two non-zero rows and each column of Γl S one; the kernels below use that.

use super::shape::{MappedPoint, MAX_NODES};
use nalgebra::SMatrix;

/// Largest number of element dofs.
pub const MAX_DOFS: usize = 3 * MAX_NODES;

/// 6×4 matrices (strain or stress per classical strain).
pub type M64 = SMatrix<f64, 6, 4>;

/// Γε at (x2, x3): a 6×4 matrix.
pub fn gamma_eps(x: [f64; 2]) -> M64 {
    let rows = gamma_eps_affine([1.0, x[0], x[1]]);
    M64::from_fn(|r, c| if r < 3 { rows[r][c] } else { 0.0 })
}

/// The non-zero rows 0..3 of Γε with its entries 1, x2, x3 replaced by `m` = (m0, m2, m3).
/// Γε is affine in (x2, x3), so `gamma_eps_affine([∫f, ∫f x2, ∫f x3])` = ∫f Γε; with
/// m = (1, x2, x3) it is Γε at the point.
pub fn gamma_eps_affine(m: [f64; 3]) -> [[f64; 4]; 3] {
    let [m0, m2, m3] = m;
    [
        [m0, 0.0, m3, -m2],
        [0.0, -m3, 0.0, 0.0],
        [0.0, m2, 0.0, 0.0],
    ]
}

/// The column of Γh S for one element dof: two rows and their values.
#[derive(Clone, Copy, Debug, Default)]
pub struct HColumn {
    /// Row indices.
    pub rows: [usize; 2],
    /// Values.
    pub vals: [f64; 2],
}

impl HColumn {
    /// (Γh S)ᵀ applied to a 6-vector given row by row: the column's dot product with `v(row)`.
    #[inline]
    pub fn dot(&self, v: impl Fn(usize) -> f64) -> f64 {
        self.vals[0] * v(self.rows[0]) + self.vals[1] * v(self.rows[1])
    }
}

/// The columns of Γh S at a point for an element of `n` nodes:
/// w1 → (2ε12, 2ε13) by (∂2, ∂3); w2 → (ε22, 2ε23); w3 → (2ε23, ε33).
pub fn gamma_h(p: &MappedPoint, n: usize) -> [HColumn; MAX_DOFS] {
    let mut cols = [HColumn::default(); MAX_DOFS];
    for k in 0..n {
        let [a, c] = p.dn[k];
        cols[3 * k] = HColumn {
            rows: [1, 2],
            vals: [a, c],
        };
        cols[3 * k + 1] = HColumn {
            rows: [3, 4],
            vals: [a, c],
        };
        cols[3 * k + 2] = HColumn {
            rows: [4, 5],
            vals: [a, c],
        };
    }
    cols
}

/// Γh S applied to element values `v` (dofs × 4): the 6×4 strain of the warping modes.
pub fn h_times(cols: &[HColumn], v: &[[f64; 4]]) -> M64 {
    let mut out = M64::zeros();
    for (c, row) in cols.iter().zip(v) {
        for (&r, &val) in c.rows.iter().zip(&c.vals) {
            for j in 0..4 {
                out[(r, j)] += val * row[j];
            }
        }
    }
    out
}

/// Γl S applied to element values `v` (dofs × 4): rows 0..3 carry Σ N_k v(k, i).
pub fn l_times(p: &MappedPoint, v: &[[f64; 4]]) -> M64 {
    let mut out = M64::zeros();
    for (dof, row) in v.iter().enumerate() {
        let (k, i) = (dof / 3, dof % 3);
        for j in 0..4 {
            out[(i, j)] += p.n[k] * row[j];
        }
    }
    out
}
