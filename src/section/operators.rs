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
//! ordered node by node: (w1, w2, w3) of node 0, then of node 1, …

use super::shape::MappedPoint;
use nalgebra::{DMatrix, SMatrix};

/// Γε at (x2, x3): a 6×4 matrix.
pub fn gamma_eps(x: [f64; 2]) -> SMatrix<f64, 6, 4> {
    let [x2, x3] = x;
    let mut g = SMatrix::<f64, 6, 4>::zeros();
    g[(0, 0)] = 1.0;
    g[(0, 2)] = x3;
    g[(0, 3)] = -x2;
    g[(1, 1)] = -x3;
    g[(2, 1)] = x2;
    g
}

/// Γh S: 6 × 3n for an element of n nodes, written into `b` (resized as needed).
pub fn gamma_h(p: &MappedPoint, n: usize, b: &mut DMatrix<f64>) {
    b.resize_mut(6, 3 * n, 0.0);
    b.fill(0.0);
    for k in 0..n {
        let [a, c] = p.dn[k];
        let j = 3 * k;
        b[(1, j)] = a; // 2ε12 ← w1,2
        b[(2, j)] = c; // 2ε13 ← w1,3
        b[(3, j + 1)] = a; // ε22 ← w2,2
        b[(4, j + 1)] = c; // 2ε23 ← w2,3
        b[(4, j + 2)] = a; //      + w3,2
        b[(5, j + 2)] = c; // ε33 ← w3,3
    }
}

/// Γl S: 6 × 3n, the shape functions placing w′ into the axial and transverse shear rows.
pub fn gamma_l(p: &MappedPoint, n: usize, l: &mut DMatrix<f64>) {
    l.resize_mut(6, 3 * n, 0.0);
    l.fill(0.0);
    for k in 0..n {
        for i in 0..3 {
            l[(i, 3 * k + i)] = p.n[k];
        }
    }
}
