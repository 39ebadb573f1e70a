//! The constrained warping solve `E V = F` of the section problem.
//!
//! The section energy matrix E = ∫(Γh S)ᵀ D (Γh S) is singular: the three rigid translations
//! and the rigid rotation about x1 (the columns of Ψ) strain nothing. Yu's method constrains
//! the warping to be orthogonal to them, Ψᵀ H V = 0 with H = ∫Sᵀ S, which fixes the 1D
//! displacement and twist as section averages. With Lagrange multipliers λ the system
//! [E HΨ; (HΨ)ᵀ 0][V; λ] = [F; 0] is equivalent to
//!   1. F̃ = F − HΨ (ΨᵀHΨ)⁻¹ Ψᵀ F   (the multipliers remove the load's rigid-mode content),
//!   2. E V = F̃ solved with four dofs pinned (F̃ ⊥ ker E, so the pins carry no reaction),
//!   3. V ← V − Ψ (ΨᵀHΨ)⁻¹ (HΨ)ᵀ V (the unique solution satisfying the constraints).
//!
//! The pinned E is symmetric positive definite and factored once by faer's sparse Cholesky.

use super::operators::MAX_DOFS;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};
use nalgebra::{DMatrix, Matrix4};

/// Why the warping system could not be solved.
#[derive(Clone, Debug, PartialEq)]
pub struct WarpingError(pub String);

/// The factored, constrained warping system.
pub struct WarpingSolver {
    /// Free-dof number of each dof, or `usize::MAX` for the four pinned ones.
    free: Vec<usize>,
    n_free: usize,
    symbolic: SymbolicCholesky<usize>,
    /// Numeric values of the Cholesky factor.
    factor: Vec<f64>,
    /// Nodal values of the rigid modes Ψ (dofs × 4).
    psi: DMatrix<f64>,
    /// HΨ (dofs × 4).
    h_psi: DMatrix<f64>,
    /// (ΨᵀHΨ)⁻¹.
    gram_inv: Matrix4<f64>,
}

/// Assembles the lower triangle of E over the free dofs directly into its compressed-column
/// pattern (computed once from the mesh's node adjacency).
pub struct EnergyAssembly {
    free: Vec<usize>,
    n_free: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

/// The four dofs pinned to remove the rigid modes: all of node `a`, and at node `b` (the
/// node farthest from `a`) the in-plane component that the rotation about `a` moves most.
fn pinned_dofs(nodes: &[[f64; 2]]) -> [usize; 4] {
    let a = 0;
    let pa = nodes[a];
    let d2 = |p: &[f64; 2]| (p[0] - pa[0]).powi(2) + (p[1] - pa[1]).powi(2);
    let (b, pb) =
        nodes.iter().enumerate().fold(
            (a, pa),
            |best, (i, p)| if d2(p) > d2(&best.1) { (i, *p) } else { best },
        );
    // rotation θ about a moves node b by θ (−(x3b − x3a), x2b − x2a)
    let dof_b = if (pb[0] - pa[0]).abs() >= (pb[1] - pa[1]).abs() {
        3 * b + 2
    } else {
        3 * b + 1
    };
    [3 * a, 3 * a + 1, 3 * a + 2, dof_b]
}

impl EnergyAssembly {
    /// Prepares the assembly for a mesh with these node coordinates and element node lists.
    pub fn new<'a>(nodes: &[[f64; 2]], elements: impl Iterator<Item = &'a [usize]>) -> Self {
        let n = 3 * nodes.len();
        let pinned = pinned_dofs(nodes);
        let mut free = vec![0; n];
        let mut next = 0;
        for (i, f) in free.iter_mut().enumerate() {
            if pinned.contains(&i) {
                *f = usize::MAX;
            } else {
                *f = next;
                next += 1;
            }
        }
        // node adjacency (including the node itself), sorted
        let mut adjacency: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
        for el in elements {
            for &a in el {
                adjacency[a].extend_from_slice(el);
            }
        }
        for list in &mut adjacency {
            list.sort_unstable();
            list.dedup();
        }
        // column fc = free(3a + i) holds the free rows ≥ fc among the neighbours' dofs; the
        // free numbering is increasing in the global dof, so the rows come out sorted
        let mut col_ptr = Vec::with_capacity(next + 1);
        let mut row_idx = Vec::new();
        col_ptr.push(0);
        for (g, &fc) in free.iter().enumerate() {
            if fc == usize::MAX {
                continue;
            }
            for &m in &adjacency[g / 3] {
                for b in 0..3 {
                    let fr = free[3 * m + b];
                    if fr != usize::MAX && fr >= fc {
                        row_idx.push(fr);
                    }
                }
            }
            col_ptr.push(row_idx.len());
        }
        let values = vec![0.0; row_idx.len()];
        EnergyAssembly {
            free,
            n_free: next,
            col_ptr,
            row_idx,
            values,
        }
    }

    /// Adds an element matrix over the global dofs `dofs`, given by its upper triangle
    /// `ke[i][j]`, j ≥ i (element-local indices).
    pub fn add_upper(&mut self, dofs: &[usize], ke: &[[f64; MAX_DOFS]; MAX_DOFS]) {
        for (i, &gi) in dofs.iter().enumerate() {
            let fi = self.free[gi];
            if fi == usize::MAX {
                continue;
            }
            for (j, &gj) in dofs.iter().enumerate().skip(i) {
                let fj = self.free[gj];
                if fj == usize::MAX {
                    continue;
                }
                // lower triangle of the global matrix: row ≥ column
                let (r, c) = if fi >= fj { (fi, fj) } else { (fj, fi) };
                let col = &self.row_idx[self.col_ptr[c]..self.col_ptr[c + 1]];
                if let Ok(k) = col.binary_search(&r) {
                    self.values[self.col_ptr[c] + k] += ke[i][j];
                }
            }
        }
    }

    /// Factors the pinned system; `psi` and `h_psi` are the rigid modes and their H-products.
    pub fn factor(
        self,
        psi: DMatrix<f64>,
        h_psi: DMatrix<f64>,
    ) -> Result<WarpingSolver, WarpingError> {
        let pattern = SymbolicSparseColMat::new_checked(
            self.n_free,
            self.n_free,
            self.col_ptr,
            None,
            self.row_idx,
        );
        let e = SparseColMat::<usize, f64>::new(pattern, self.values);
        // The supernodal factorization is 3× faster than the simplicial one that faer's
        // automatic choice takes for small sections (measured: 192 Q8, 1.3 vs 3.6 ms), and as
        // fast for large ones.
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(e.symbolic(), Side::Lower, SymmetricOrdering::Amd, params)
                .map_err(|e| WarpingError(format!("symbolic factorization failed: {e:?}")))?;
        let mut factor = vec![0.0; symbolic.len_val()];
        let mut scratch = MemBuffer::new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        );
        symbolic
            .factorize_numeric_llt(
                &mut factor,
                e.as_ref(),
                Side::Lower,
                Default::default(),
                Par::Seq,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(|e| {
                WarpingError(format!(
                    "the section energy matrix is not positive definite once the rigid modes \
                     are removed ({e:?}); check for materials with zero shear stiffness or \
                     elements joined at a single node"
                ))
            })?;
        let gram = psi.transpose() * &h_psi;
        let gram = Matrix4::from_fn(|i, j| gram[(i, j)]);
        let gram_inv = gram
            .try_inverse()
            .ok_or_else(|| WarpingError("the rigid-mode Gram matrix is singular".into()))?;
        Ok(WarpingSolver {
            free: self.free,
            n_free: self.n_free,
            symbolic,
            factor,
            psi,
            h_psi,
            gram_inv,
        })
    }
}

impl WarpingSolver {
    /// Solves E V = F under the constraints Ψᵀ H V = 0 (F: dofs × k).
    pub fn solve(&self, f: &DMatrix<f64>) -> DMatrix<f64> {
        let k = f.ncols();
        let gi = nalgebra::DMatrix::from_fn(4, 4, |i, j| self.gram_inv[(i, j)]);
        let f = f - &self.h_psi * (&gi * (self.psi.transpose() * f));
        let mut rhs = Mat::<f64>::zeros(self.n_free, k);
        for (g, &fr) in self.free.iter().enumerate() {
            if fr != usize::MAX {
                for j in 0..k {
                    rhs[(fr, j)] = f[(g, j)];
                }
            }
        }
        let mut scratch = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(k, Par::Seq));
        LltRef::<'_, usize, f64>::new(&self.symbolic, &self.factor).solve_in_place_with_conj(
            Conj::No,
            rhs.as_mut(),
            Par::Seq,
            MemStack::new(&mut scratch),
        );
        let mut v = DMatrix::zeros(f.nrows(), k);
        for (g, &fr) in self.free.iter().enumerate() {
            if fr != usize::MAX {
                for j in 0..k {
                    v[(g, j)] = rhs[(fr, j)];
                }
            }
        }
        let correction = &self.psi * (&gi * (self.h_psi.transpose() * &v));
        v - correction
    }
}
