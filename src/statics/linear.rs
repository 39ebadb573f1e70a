//! Linear solves of the tangent ([`LinearSolver`]).
//!
//! `K` is factored by faer's sparse LU with partial pivoting. The symbolic factorization
//! (fill-reducing column ordering and elimination structure) is kept and reused as long as
//! the sparsity pattern (column pointers and row indices) of `K` is unchanged, so a model
//! that assembles the same pattern every time pays the symbolic analysis once per solver.
//! A factorization whose solution is not finite is reported as a singular tangent.

use super::{all_finite, Failure};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::SparseColMat;
use faer::Mat;

/// The sparsity pattern of the last factored matrix and its symbolic LU.
struct CachedPattern {
    nrows: usize,
    col_ptr: Vec<usize>,
    col_nnz: Option<Vec<usize>>,
    row_idx: Vec<usize>,
    symbolic: SymbolicLu<usize>,
}

impl CachedPattern {
    fn matches(&self, k: &SparseColMat<usize, f64>) -> bool {
        let s = k.symbolic();
        self.nrows == k.nrows()
            && self.col_ptr == s.col_ptr()
            && self.col_nnz.as_deref() == s.col_nnz()
            && self.row_idx == s.row_idx()
    }
}

/// Sparse LU solver of the tangent, reusing the symbolic factorization while the sparsity
/// pattern is unchanged.
#[derive(Default)]
pub struct LinearSolver {
    cached: Option<CachedPattern>,
    symbolic_factorizations: usize,
}

impl LinearSolver {
    /// A solver with no cached pattern.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of symbolic analyses performed (one per distinct consecutive pattern).
    pub fn symbolic_factorizations(&self) -> usize {
        self.symbolic_factorizations
    }

    /// Factors a square `K`.
    pub fn factor(&mut self, k: &SparseColMat<usize, f64>) -> Result<Factorization, Failure> {
        if k.nrows() != k.ncols() {
            return Err(Failure::Dimension(format!(
                "tangent is {} × {}",
                k.nrows(),
                k.ncols()
            )));
        }
        let symbolic = self.symbolic_for(k)?;
        let lu = Lu::try_new_with_symbolic(symbolic, k.as_ref())
            .map_err(|e| Failure::SingularTangent(format!("LU factorization: {e}")))?;
        Ok(Factorization { lu, n: k.nrows() })
    }

    fn symbolic_for(&mut self, k: &SparseColMat<usize, f64>) -> Result<SymbolicLu<usize>, Failure> {
        if let Some(cached) = self.cached.as_ref().filter(|c| c.matches(k)) {
            return Ok(cached.symbolic.clone());
        }
        let s = k.symbolic();
        let symbolic = SymbolicLu::try_new(s)
            .map_err(|e| Failure::SingularTangent(format!("symbolic LU: {e:?}")))?;
        self.cached = Some(CachedPattern {
            nrows: k.nrows(),
            col_ptr: s.col_ptr().to_vec(),
            col_nnz: s.col_nnz().map(<[usize]>::to_vec),
            row_idx: s.row_idx().to_vec(),
            symbolic: symbolic.clone(),
        });
        self.symbolic_factorizations += 1;
        Ok(symbolic)
    }
}

/// A factored tangent.
pub struct Factorization {
    lu: Lu<usize, f64>,
    n: usize,
}

impl Factorization {
    /// Solves `K y = b` for each column `b` of `rhs` (`n × m`, column-major slices).
    fn solve_columns(&self, rhs: &[&[f64]]) -> Result<Vec<Vec<f64>>, Failure> {
        if rhs.iter().any(|b| b.len() != self.n) {
            return Err(Failure::Dimension(format!(
                "right-hand side length differs from {}",
                self.n
            )));
        }
        let mut m = Mat::<f64>::from_fn(self.n, rhs.len(), |i, j| rhs[j][i]);
        self.lu.solve_in_place(m.as_mut());
        let out: Vec<Vec<f64>> = (0..rhs.len())
            .map(|j| (0..self.n).map(|i| m[(i, j)]).collect())
            .collect();
        if out.iter().all(|y| all_finite(y)) {
            Ok(out)
        } else {
            Err(Failure::SingularTangent("non-finite solution".into()))
        }
    }

    /// Solves `K y = b`.
    pub fn solve(&self, b: &[f64]) -> Result<Vec<f64>, Failure> {
        let mut out = self.solve_columns(&[b])?;
        Ok(out.swap_remove(0))
    }

    /// Solves `K y₁ = b₁`, `K y₂ = b₂` together.
    pub fn solve_pair(&self, b1: &[f64], b2: &[f64]) -> Result<(Vec<f64>, Vec<f64>), Failure> {
        let mut out = self.solve_columns(&[b1, b2])?;
        let y2 = out.swap_remove(1);
        let y1 = out.swap_remove(0);
        Ok((y1, y2))
    }
}
#[cfg(test)]
mod tests {
    use super::*;
    use crate::statics::test_problems::matrix;
    use crate::statics::*;

    #[test]
    fn symbolic_factorization_is_reused_for_an_unchanged_pattern() {
        let mut solver = LinearSolver::new();
        for scale in [1.0, 2.0, -3.0] {
            let k = matrix(
                2,
                &[
                    (0, 0, 2.0 * scale),
                    (0, 1, 1.0),
                    (1, 0, -1.0),
                    (1, 1, scale),
                ],
            )
            .expect("valid matrix");
            let y = solver
                .factor(&k)
                .and_then(|lu| lu.solve(&[1.0, 0.0]))
                .expect("regular");
            let r0 = 2.0 * scale * y[0] + y[1] - 1.0;
            let r1 = -y[0] + scale * y[1];
            assert!(r0.abs() < 1e-14 && r1.abs() < 1e-14);
        }
        assert_eq!(solver.symbolic_factorizations(), 1);
        let diagonal = matrix(2, &[(0, 0, 1.0), (1, 1, 1.0)]).expect("valid matrix");
        assert!(solver.factor(&diagonal).is_ok());
        assert_eq!(solver.symbolic_factorizations(), 2);
        let singular = matrix(2, &[(0, 0, 1.0), (1, 1, 0.0)]).expect("valid matrix");
        let result = solver
            .factor(&singular)
            .and_then(|lu| lu.solve(&[1.0, 1.0]));
        assert!(matches!(result, Err(Failure::SingularTangent(_))));
    }
}
